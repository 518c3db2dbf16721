// Compiled by Layering.GeometryViewRefusesAnUpwardInclude through geometry's include view alone
// (build/layers/geometry/): it must not compile, because daemon/ is above geometry/.
#include "daemon/daemon.hpp"

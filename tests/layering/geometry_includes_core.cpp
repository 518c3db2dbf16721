// Compiled by Layering.GeometryViewSeesTheLayersBelow through geometry's include view alone
// (build/layers/geometry/): it must compile, because core/ is below geometry/.
#include "core/input_error.hpp"

int main() {
  return zipfab::InputError("probe").what()[0] == 'p' ? 0 : 1;
}

// The tests' design kinds: each is a folder under tests/kinds/ and one line here.
#include "tests/kinds/test_kinds.hpp"

#include "geometry/design_kind_registry.hpp"
#include "tests/kinds/boxes/boxes_kind.hpp"

namespace zipfab::test {

void add_test_design_kinds() {
  geometry::DesignKindRegistry::installed().add(std::make_unique<BoxesKind>());
}

}  // namespace zipfab::test

// The built-in design kinds. A new kind is its folder under geometry/ and one line here.
#include "geometry/design_kind_registry.hpp"
#include "geometry/structcurve/structcurve_kind.hpp"
#include "geometry/wire_scaffold/wire_scaffold_kind.hpp"

namespace zipfab::geometry {

void add_builtin_design_kinds(DesignKindRegistry& registry) {
  registry.add(std::make_unique<structcurve::StructCurveKind>());
  registry.add(std::make_unique<wire_scaffold::WireScaffoldKind>());
}

}  // namespace zipfab::geometry

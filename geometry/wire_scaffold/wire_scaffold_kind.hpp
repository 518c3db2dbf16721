// WireScaffoldKind: `kind: wire_scaffold`: a mesh made into a load-bearing scaffold of straight
// metal rods joined by printed connectors (Shape Structuralizer, Chidambaram, Zhang et al., CHI
// 2019): frame analysis, refinement until no node is above yield, connector plates and a cut list.
#pragma once

#include "geometry/design_kind.hpp"

namespace zipfab::geometry::wire_scaffold {

class WireScaffoldKind : public DesignKind {
 public:
  std::string name() const override { return "wire_scaffold"; }
  std::string description() const override;
  // The printer and the print material; no fabric mesh (connectors embed nothing).
  ProfileNeeds profile_needs() const override { return {true, true, false}; }
  std::vector<std::string> body_keys() const override;
  std::vector<std::string> set_keys() const override;
  std::unique_ptr<DesignBody> parse(const DesignReader& reader,
                                    const DesignHeader& header) const override;
  // Prints: the connector plates (or the clearance coupon), without a pause. Artifacts: the cut
  // list, the FEA report, the assembly steps, the scaffold drawing, the rod labels, the layout and
  // one STL per connector.
  DesignBuild build(const DesignFile& design, const profiles::Settings& settings,
                    const profiles::ProfileLoader& loader) const override;
};

}  // namespace zipfab::geometry::wire_scaffold

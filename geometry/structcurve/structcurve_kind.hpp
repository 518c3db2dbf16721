// StructCurveKind: `kind: structcurve`: an interlocking tooth chain on a fabric mesh along a
// spline (Sun, Balkcom, Whiting, UIST 2024), built into plates that pause for the mesh.
#pragma once

#include "geometry/design_kind.hpp"

namespace zipfab::geometry::structcurve {

class StructCurveKind : public DesignKind {
 public:
  std::string name() const override { return "structcurve"; }
  std::string description() const override;
  ProfileNeeds profile_needs() const override { return {true, true, true}; }
  std::vector<std::string> body_keys() const override;
  std::vector<std::string> set_keys() const override;
  std::unique_ptr<DesignBody> parse(const DesignReader& reader,
                                    const DesignHeader& header) const override;
  // Prints: one per plate, the teeth with the mesh rules and one mesh pause. Artifacts: the
  // assembled shape (assembled.stl) and the plates' layout (layout.svg).
  DesignBuild build(const DesignFile& design, const profiles::Settings& settings,
                    const profiles::ProfileLoader& loader) const override;
};

}  // namespace zipfab::geometry::structcurve

// BoxesKind: `kind: boxes`, a design kind the tests register (tests/kinds/test_kinds.cpp) to show
// that a kind is its folder and one registration line: boxes packed onto plates and printed
// (one artifact: the cut list boxes.csv), or their footprints on cut sheets (DXF, SVG), a cut
// list and assembly steps, with nothing to print.
#pragma once

#include "geometry/design_kind.hpp"

namespace zipfab::test {

class BoxesKind : public geometry::DesignKind {
 public:
  std::string name() const override { return "boxes"; }
  std::string description() const override { return "test kind: a box per line"; }
  geometry::ProfileNeeds profile_needs() const override { return {true, true, false}; }
  std::vector<std::string> body_keys() const override { return {"boxes", "output"}; }
  std::vector<std::string> set_keys() const override { return {"output"}; }
  std::unique_ptr<geometry::DesignBody> parse(const geometry::DesignReader& reader,
                                              const geometry::DesignHeader& header) const override;
  geometry::DesignBuild build(const geometry::DesignFile& design,
                              const profiles::Settings& settings,
                              const profiles::ProfileLoader& loader) const override;
};

}  // namespace zipfab::test

// BoxesDesign: the body of a test-only design kind, `kind: boxes`: a box per line of its YAML
// (`boxes:` [width, depth, height] in mm), printed on plates or cut from sheets (`output:`).
#pragma once

#include <string>
#include <vector>

#include "geometry/design_kind.hpp"
#include "geometry/design_reader.hpp"

namespace zipfab::test {

struct BoxSize {
  double width = 0, depth = 0, height = 0;  // mm
};

struct BoxesDesign : geometry::DesignBody {
  std::string source;
  std::vector<BoxSize> boxes;
  std::string output = "print";  // print: plates of boxes; laser: their footprints cut from sheets

  static BoxesDesign parse(const geometry::DesignReader& reader);
  bool apply_set(const std::string& key, const std::string& value) override;
  void validate() const override;
};

}  // namespace zipfab::test

#include "tests/kinds/boxes/boxes_design.hpp"

#include <fmt/format.h>

namespace zipfab::test {

BoxesDesign BoxesDesign::parse(const geometry::DesignReader& reader) {
  BoxesDesign design;
  design.source = reader.source();
  auto list = reader.required("boxes");
  if (!list.IsSequence() || list.size() == 0)
    reader.fail(list, "boxes", "expected a list of [width, depth, height] in mm, one per line");
  for (std::size_t k = 0; k < list.size(); ++k) {
    const auto box = list[k];
    const std::string key = fmt::format("boxes[{}]", k);
    if (!box.IsSequence() || box.size() != 3)
      reader.fail(box, key, "expected [width, depth, height] in mm");
    BoxSize size{reader.real(box[0], key), reader.real(box[1], key), reader.real(box[2], key)};
    if (size.width <= 0 || size.depth <= 0 || size.height <= 0)
      reader.fail(box, key, "sizes must be positive");
    design.boxes.push_back(size);
  }
  if (auto node = reader.root()["output"]) design.output = reader.text(node, "output");
  design.validate();
  return design;
}

bool BoxesDesign::apply_set(const std::string& key, const std::string& value) {
  if (key != "output") return false;
  output = value;
  return true;
}

void BoxesDesign::validate() const {
  if (output != "print" && output != "laser")
    throw geometry::DesignError(
        fmt::format("{}: output: '{}' is neither print nor laser", source, output));
}

}  // namespace zipfab::test

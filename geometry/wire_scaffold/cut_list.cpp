// CutList: the rods' rows, lengths to a tenth of a millimetre less than a saw's kerf matters.
#include "geometry/wire_scaffold/cut_list.hpp"

#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

std::vector<double> CutList::cut_lengths_mm(const FrameModel& model,
                                            const std::vector<ConnectorSpec>& specs,
                                            const std::string& where) {
  std::vector<double> lengths;
  lengths.reserve(model.rods.size());
  for (std::size_t rod = 0; rod < model.rods.size(); ++rod)
    lengths.push_back(cut_length_mm(model, specs, rod, where));
  return lengths;
}

CsvTable CutList::of(const FrameModel& model, const std::vector<ConnectorSpec>& specs,
                     const std::string& where) {
  CsvTable table(
      {"rod", "node_a", "node_b", "centre_to_centre_mm", "cut_mm", "diameter_mm", "bends"});
  const std::vector<double> cut_mm = cut_lengths_mm(model, specs, where);
  for (std::size_t rod = 0; rod < model.rods.size(); ++rod) {
    const auto [a, b] = model.rods[rod];
    const double centre_mm = norm(model.nodes_mm[static_cast<std::size_t>(b)] -
                                  model.nodes_mm[static_cast<std::size_t>(a)]);
    table.add_row({std::to_string(rod), std::to_string(a), std::to_string(b),
                   CsvTable::number(centre_mm, 2), CsvTable::number(cut_mm[rod], 2),
                   CsvTable::number(model.section.diameter_mm, 3), "0"});
  }
  return table;
}

}  // namespace zipfab::geometry::wire_scaffold

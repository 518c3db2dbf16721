// CutList: cutlist.csv of a wire scaffold: one row per rod, what to cut it to and where it goes.
#pragma once

#include <string>
#include <vector>

#include "geometry/artifacts/csv_table.hpp"
#include "geometry/wire_scaffold/connector_spec.hpp"
#include "geometry/wire_scaffold/frame_model.hpp"

namespace zipfab::geometry::wire_scaffold {

class CutList {
 public:
  // Columns: rod, node_a, node_b, centre_to_centre_mm, cut_mm (the centre distance less both
  // connectors' stop radii, cut_length_mm), diameter_mm, bends (0: the paper's rods are straight).
  static CsvTable of(const FrameModel& model, const std::vector<ConnectorSpec>& specs,
                     const std::string& where);
  // The cut lengths alone, per rod (assembly.md names them).
  static std::vector<double> cut_lengths_mm(const FrameModel& model,
                                            const std::vector<ConnectorSpec>& specs,
                                            const std::string& where);
};

}  // namespace zipfab::geometry::wire_scaffold

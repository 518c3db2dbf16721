// FeaReport: fea-report.json of a wire scaffold: the final scaffold in full (nodes, rods,
// supports with their conditions, loads, the rod's section and material), its solution
// (displacements, reactions, nodal stresses, the maxima) and every refinement step with its
// candidates and scores, so that anyone can re-solve it with another frame solver and compare
// (tests/geometry/wire_scaffold/resolve_frame.py does, with numpy).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "geometry/wire_scaffold/frame_model.hpp"
#include "geometry/wire_scaffold/frame_solver.hpp"
#include "geometry/wire_scaffold/refinement_loop.hpp"

namespace zipfab::geometry::wire_scaffold {

class FeaReport {
 public:
  static constexpr int format_version = 1;

  // The whole report: the refined scaffold, its solution and the refinement history.
  static nlohmann::json of(const RefinementReport& report, double yield_MPa);
  // The scaffold alone ("scaffold" of the report), and a solution alone ("solution").
  static nlohmann::json scaffold_json(const FrameModel& model, double yield_MPa);
  static nlohmann::json solution_json(const FrameModel& model, const FrameSolution& solution);

  // The scaffold read back from a report (InputError naming `where` and the key at fault).
  static FrameModel scaffold_of(const nlohmann::json& report, const std::string& where);
};

}  // namespace zipfab::geometry::wire_scaffold

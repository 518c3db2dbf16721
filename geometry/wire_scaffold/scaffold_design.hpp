// ScaffoldDesign: the body of a `kind: wire_scaffold` design file (spec 001 §6): the input mesh,
// the rods, how the scaffold is made, the assembly rules, ground and loads, the refinement and
// the connectors; parsed with every value located ("file:line: key: why").
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/design_kind.hpp"
#include "geometry/triangle_mesh.hpp"
#include "geometry/wire_scaffold/frame_model.hpp"
#include "geometry/wire_scaffold/refinement_loop.hpp"
#include "geometry/wire_scaffold/scaffold_builder.hpp"
#include "geometry/wire_scaffold/scaffold_rules.hpp"

namespace zipfab::geometry {
class DesignReader;
}

namespace zipfab::geometry::wire_scaffold {

enum class ScaffoldMode { simplified, sections, explicit_graph };  // auto | sections | explicit

// Nodes named in the file: a list of indices, or a selection by height ("z_min", "z_max").
struct NodeSelection {
  std::string select;       // "z_min", "z_max" or "" (then `nodes`)
  double tolerance_mm = 1;  // a node within this of the extreme height is selected
  std::vector<int> nodes;
  std::vector<std::string> node_keys;  // "file:line: analysis.loads[0].nodes[1]", per node
  std::string where;                   // "file:line: analysis.ground"
};

struct LoadSpec {
  NodeSelection on;
  std::optional<double> total_N;  // shared equally by the selected nodes
  std::optional<double> each_N;   // on every selected node
  Vec3 direction{0, 0, -1};       // unit
};

struct ScaffoldDesign : DesignBody {
  std::string source;
  std::string mesh_file;  // input.mesh, relative to the header's base_dir ("" in explicit)
  double mesh_scale = 1;  // input.scale times input.units in mm
  int mesh_line = 0;      // for messages about the mesh
  double rod_diameter_mm = 0;
  std::string rod_material = "steel";  // profiles/rods/NAME.yaml or a file
  ScaffoldMode mode = ScaffoldMode::simplified;
  std::size_t target_vertices = 8;
  std::vector<SectionPlane> sections;
  Vec3 reference_x{1, 0, 0};
  std::vector<Vec3> nodes_mm;  // explicit
  std::vector<std::pair<int, int>> edges;
  ScaffoldRules rules;
  NodeSelection ground;
  Support ground_support = Support::pinned;
  std::vector<LoadSpec> loads;
  int max_iterations = 20;
  RankBy rank = RankBy::average_stress;  // refine.rank
  std::vector<NamedRefinement> named;    // refine.apply, before the automatic steps
  double fit_clearance_mm = 0.15;
  bool emboss = true;
  bool coupon = false;  // also print the clearance coupon (0–0.30 mm in 0.05 mm steps)

  static constexpr double min_rod_diameter_mm = 3.175;  // the paper's range (spec 001 §4)
  static constexpr double max_rod_diameter_mm = 15.84;

  static ScaffoldDesign parse(const DesignReader& reader);
  // --set rods.diameter_mm, rods.material, scaffold.target_vertices, refine.max_iters,
  // refine.rank, connectors.fit_clearance_mm or connectors.coupon; false for other keys.
  bool apply_set(const std::string& key, const std::string& value) override;
  void validate() const override;
};

// The supports and loads of a built scaffold graph from the design's selections. Throws
// zipfab::InputError at the located key for a node that does not exist, a selection that picks no
// node, and a load on a supported node (it would go straight into the ground).
void apply_supports_and_loads(const ScaffoldDesign& design, FrameModel& model);

}  // namespace zipfab::geometry::wire_scaffold

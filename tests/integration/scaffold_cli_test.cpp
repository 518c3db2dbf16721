// `zipfab design` on wire_scaffold designs as a user runs it: the examples end below yield and
// keep the assembly rules, their files agree with each other (the cut list with the connectors'
// stops, the plates' G-code with their parts), and bad designs exit 2 with one located line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "geometry/cgal/mesh_solid.hpp"
#include "geometry/stl_reader.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/gcode_stats.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"
#include "tests/integration/cli_runner.hpp"

using namespace zipfab::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path source_dir = ZIPFAB_SOURCE_DIR;

struct Vec {
  double x, y, z;
};
Vec vec(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}
Vec minus(Vec a, Vec b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
double length(Vec a) {
  return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
}

// Spec 001 acceptance 1 and 2 on the final scaffold as the report gives it.
void expect_rules(const json& scaffold, const std::string& name) {
  std::vector<Vec> nodes;
  for (const auto& n : scaffold["nodes_mm"]) nodes.push_back(vec(n));
  std::map<int, std::vector<Vec>> directions;
  for (const auto& rod : scaffold["rods"]) {
    const int a = rod[0].get<int>(), b = rod[1].get<int>();
    const Vec d = minus(nodes[b], nodes[a]);
    EXPECT_GE(length(d), 30 - 1e-9) << name << " rod " << a << "–" << b;
    directions[a].push_back(d);
    directions[b].push_back(minus(nodes[a], nodes[b]));
  }
  for (std::size_t a = 0; a < nodes.size(); ++a)
    for (std::size_t b = a + 1; b < nodes.size(); ++b)
      EXPECT_GE(length(minus(nodes[b], nodes[a])), 30 - 1e-9)
          << name << " nodes " << a << ", " << b;
  for (const auto& [node, ds] : directions)
    for (std::size_t i = 0; i < ds.size(); ++i)
      for (std::size_t j = i + 1; j < ds.size(); ++j) {
        const double c = (ds[i].x * ds[j].x + ds[i].y * ds[j].y + ds[i].z * ds[j].z) /
                         (length(ds[i]) * length(ds[j]));
        EXPECT_GE(std::acos(std::clamp(c, -1.0, 1.0)) * 180 / std::numbers::pi, 35 - 1e-9)
            << name << " node " << node;
      }
}

// Each plate: its G-code extrudes only inside its STL's box (and the bed), without a pause.
void expect_plate_matches_its_parts(const fs::path& dir, const json& plate, double bed_x,
                                    double bed_y) {
  const auto mesh =
      zipfab::geometry::StlReader::read((dir / plate["stl"].get<std::string>()).string());
  const auto box = mesh.bounding_box();
  EXPECT_GE(box.min_x, 0);
  EXPECT_GE(box.min_y, 0);
  EXPECT_LE(box.max_x, bed_x);
  EXPECT_LE(box.max_y, bed_y);
  std::ifstream in(dir / plate["gcode"].get<std::string>());
  zipfab::printer::GcodeReader reader;
  std::size_t extrusions = 0;
  double top = 0;
  reader.read(in, [&](const zipfab::printer::GcodeMove& move) {
    if (move.kind != zipfab::printer::MoveKind::extrusion) return;
    ++extrusions;
    for (const auto& p : {move.from, move.to}) {
      EXPECT_GE(p.x, box.min_x - 0.5);
      EXPECT_LE(p.x, box.max_x + 0.5);
      EXPECT_GE(p.y, box.min_y - 0.5);
      EXPECT_LE(p.y, box.max_y + 0.5);
    }
    top = std::max(top, move.to.z);
  });
  EXPECT_GT(extrusions, 1000u);
  EXPECT_NEAR(top, box.max_z, 0.31);  // the last layer prints the top
  std::ifstream again(dir / plate["gcode"].get<std::string>());
  EXPECT_TRUE(zipfab::printer::compute_gcode_stats(again).host_lines.empty());  // no pause
}

TEST(ScaffoldCli, CubeEndsBelowYieldAndItsFilesAgree) {
  const auto dir = fresh_dir("scaffold-cube") / "out";
  const auto result = run_zipfab("design " + (source_dir / "examples/scaffold-cube.yaml").string() +
                                 " -o " + dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const json report = json::parse(read_text(dir / "fea-report.json"));
  const json& scaffold = report["scaffold"];
  EXPECT_LE(report["solution"]["max_stress_MPa"].get<double>(), 250);
  EXPECT_EQ(scaffold["rod"]["yield_MPa"], 250);
  EXPECT_EQ(report["refinement"]["stop"], "below yield");
  expect_rules(scaffold, "cube");

  // The cut list: one row per rod, cut = centre distance − both stop radii (± 0.1 mm).
  const json manifest = json::parse(read_text(dir / "design.manifest.json"));
  std::map<int, double> stop;
  for (const auto& c : manifest["connectors"]) stop[c["node"]] = c["stop_radius_mm"];
  const auto rows = zipfab::geometry::wire_scaffold::test::csv_rows(read_text(dir / "cutlist.csv"));
  ASSERT_EQ(rows.size(), scaffold["rods"].size() + 1);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"rod", "node_a", "node_b", "centre_to_centre_mm",
                                               "cut_mm", "diameter_mm", "bends"}));
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const int a = std::stoi(rows[r][1]), b = std::stoi(rows[r][2]);
    const double centre = length(minus(vec(scaffold["nodes_mm"][b]), vec(scaffold["nodes_mm"][a])));
    EXPECT_NEAR(std::stod(rows[r][3]), centre, 0.01);
    EXPECT_NEAR(std::stod(rows[r][4]), centre - stop[a] - stop[b], 0.1);
    EXPECT_GT(std::stod(rows[r][4]), 0);
    EXPECT_EQ(rows[r][5], "3.175");
    EXPECT_EQ(rows[r][6], "0");
  }

  // Every node's connector: watertight, alone in its STL, and on exactly one plate.
  std::multiset<int> placed;
  for (const auto& plate : manifest["plates"]) {
    for (const auto& node : plate["connectors"]) placed.insert(node.get<int>());
    expect_plate_matches_its_parts(dir, plate, 250, 210);
  }
  ASSERT_EQ(placed.size(), 8u);
  for (int node = 0; node < 8; ++node) {
    EXPECT_EQ(placed.count(node), 1u) << node;
    const auto stl = dir / ("connector-" + std::to_string(node) + ".stl");
    const auto solid =
        zipfab::geometry::MeshSolid::inspect(zipfab::geometry::StlReader::read(stl.string()));
    EXPECT_TRUE(solid.bounds_volume) << stl;
  }
  for (const char* file : {"assembly.md", "scaffold.svg", "labels.svg", "layout.svg"})
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  EXPECT_NE(result.out.find("below yield"), std::string::npos) << result.out;
}

TEST(ScaffoldCli, StoolFromSectionsKeepsTheRulesBelowYield) {
  const auto dir = fresh_dir("scaffold-stool") / "out";
  const auto result =
      run_zipfab("design --no-gcode " + (source_dir / "examples/scaffold-stool.yaml").string() +
                 " -o " + dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const json report = json::parse(read_text(dir / "fea-report.json"));
  expect_rules(report["scaffold"], "stool");
  EXPECT_EQ(report["scaffold"]["nodes_mm"].size(), 12u);  // three rings of four
  EXPECT_LE(report["solution"]["max_stress_MPa"].get<double>(), 276);
  // The seat's four nodes share 785 N down and 39 N sideways.
  double down = 0, side = 0;
  for (const auto& load : report["scaffold"]["loads"]) {
    side += load["force_N"][0].get<double>();
    down += load["force_N"][2].get<double>();
  }
  EXPECT_NEAR(down, -785, 1e-9);
  EXPECT_NEAR(side, 39, 1e-9);
  EXPECT_TRUE(report.contains("buckling"));
  for (const auto& rod : report["buckling"]["rods"]) EXPECT_LT(rod["ratio"].get<double>(), 1);
}

TEST(ScaffoldCli, BadDesignsExitTwoWithOneLocatedLineAndWriteNothing) {
  const auto dir = fresh_dir("scaffold-bad");
  const std::string tetra = read_text(source_dir / "tests/daemon_e2e/data/scaffold-tetra.yaml");
  const std::string cube = read_text(source_dir / "examples/scaffold-cube.yaml");
  auto replaced = [](std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  struct Case {
    std::string name, text, expected;
  };
  const std::vector<Case> cases = {
      {"few-supports", replaced(tetra, "{select: z_min, bc: pinned}", "{nodes: [0], bc: pinned}"),
       "few-supports.yaml:13: analysis.ground: the scaffold is a mechanism: node"},
      {"no-node", replaced(tetra, "nodes: top, total_N: 20", "nodes: [9], total_N: 20"),
       "no-node.yaml:14: analysis.loads[0].nodes[0]: node 9 does not exist (the scaffold has 4 "
       "nodes, 0–3)"},
      {"diameter", replaced(tetra, "diameter_mm: 3.175", "diameter_mm: 20"),
       "diameter.yaml:6: rods.diameter_mm: 20 mm is outside the rods' range 3.175 … 15.84 mm"},
      {"small-mesh",
       replaced(replaced(cube, "scale: 1.0", "scale: 0.15"), "parts/cube-150.stl",
                (source_dir / "examples/parts/cube-150.stl").string()),
       "small-mesh.yaml:7: input.mesh: "},
      {"no-mesh", replaced(cube, "parts/cube-150.stl", "parts/nothing.stl"),
       "no-mesh.yaml:7: input.mesh: "},
  };
  for (const auto& c : cases) {
    const fs::path design = dir / (c.name + ".yaml");
    std::ofstream(design) << c.text;
    const fs::path out = dir / (c.name + "-out");
    const auto result = run_zipfab("design " + design.string() + " -o " + out.string());
    EXPECT_EQ(result.exit_code, 2) << c.name << ": " << result.err;
    EXPECT_NE(result.err.find(c.expected), std::string::npos) << c.name << ": " << result.err;
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  // The mesh case says why: at the fewest nodes a rod is still under 30 mm.
  const auto small = run_zipfab("design --check " + (dir / "small-mesh.yaml").string());
  EXPECT_NE(small.err.find("cannot keep the 30 mm minimum"), std::string::npos) << small.err;
}

TEST(ScaffoldCli, TheCouponReplacesTheConnectors) {
  const auto dir = fresh_dir("scaffold-coupon") / "out";
  const auto result = run_zipfab("design " + (source_dir / "examples/scaffold-cube.yaml").string() +
                                 " --set connectors.coupon=true -o " + dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const json manifest = json::parse(read_text(dir / "design.manifest.json"));
  ASSERT_EQ(manifest["plates"].size(), 1u);
  EXPECT_EQ(manifest["plates"][0]["coupon"], true);
  EXPECT_TRUE(manifest["plates"][0]["connectors"].empty());
  EXPECT_EQ(manifest["coupon"]["clearances_mm"].size(), 7u);
  EXPECT_FALSE(fs::exists(dir / "connector-0.stl"));
  expect_plate_matches_its_parts(dir, manifest["plates"][0], 250, 210);
}

}  // namespace

// ScaffoldDesign: the body of a wire_scaffold design file, parsed with every error located, the
// supports and loads it names on a built graph, and --set.
#include "geometry/wire_scaffold/scaffold_design.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "geometry/design_file.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using test::error_message;

const std::string kRods = "rods: {diameter_mm: 3.175, material: steel}\n";

// A tetrahedron given outright, with its rods and its analysis block.
std::string tetra(const std::string& rods = kRods,
                  const std::string& analysis =
                      "analysis:\n"
                      "  ground: {select: z_min, bc: pinned}\n"
                      "  loads: [{nodes: top, total_N: 20, dir: [0, 0, -1]}]\n") {
  return "zipfab: 1\n"
         "kind: wire_scaffold\n"
         "name: tetra\n"
         "printer: prusa-mk4\n"
         "material: pla\n" +
         rods +
         "scaffold:\n"
         "  mode: explicit\n"
         "  explicit:\n"
         "    nodes: [[0, 0, 0], [80, 0, 0], [40, 69.282, 0], [40, 23.094, 65.320]]\n"
         "    edges: [[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]]\n" +
         analysis;
}

const ScaffoldDesign& body(const DesignFile& file) {
  return file.body<ScaffoldDesign>();
}

std::string parse_error(const std::string& text) {
  return error_message([&] { DesignFile::parse(text, "bad.yaml"); });
}

TEST(ScaffoldDesign, ReadsAnExplicitTetrahedronWithItsDefaults) {
  const DesignFile file = DesignFile::parse(tetra(), "tetra.yaml");
  const ScaffoldDesign& d = body(file);
  EXPECT_EQ(d.mode, ScaffoldMode::explicit_graph);
  ASSERT_EQ(d.nodes_mm.size(), 4u);
  EXPECT_DOUBLE_EQ(d.nodes_mm[3].z, 65.320);
  ASSERT_EQ(d.edges.size(), 6u);
  EXPECT_EQ(d.edges[5], (std::pair<int, int>{2, 3}));
  EXPECT_DOUBLE_EQ(d.rod_diameter_mm, 3.175);
  EXPECT_EQ(d.rod_material, "steel");
  EXPECT_DOUBLE_EQ(d.rules.min_rod_mm, 30);
  EXPECT_DOUBLE_EQ(d.rules.min_angle_deg, 35);
  EXPECT_EQ(d.ground.select, "z_min");
  EXPECT_EQ(d.ground_support, Support::pinned);
  ASSERT_EQ(d.loads.size(), 1u);
  EXPECT_EQ(d.loads[0].on.select, "z_max");  // "top"
  EXPECT_DOUBLE_EQ(*d.loads[0].total_N, 20);
  EXPECT_EQ(d.max_iterations, 20);
  EXPECT_EQ(d.rank, RankBy::average_stress);
  EXPECT_DOUBLE_EQ(d.fit_clearance_mm, 0.15);
  EXPECT_TRUE(d.emboss);
  EXPECT_FALSE(d.coupon);
  EXPECT_TRUE(d.named.empty());
  const DesignFile named = DesignFile::parse(
      tetra() + "refine:\n  apply:\n    - {type: 2, triangle: [3, 0, 1]}\n", "tetra.yaml");
  ASSERT_EQ(body(named).named.size(), 1u);
  EXPECT_EQ(body(named).named[0].type, 2);
  EXPECT_EQ(body(named).named[0].k, 1);
  EXPECT_EQ(body(named).named[0].where, "tetra.yaml:17: refine.apply[0]");
}

TEST(ScaffoldDesign, SharesATotalLoadAndPinsTheLowestNodes) {
  const DesignFile file = DesignFile::parse(tetra("rods: {diameter_mm: 3.175}\n",
                                                  "analysis:\n"
                                                  "  ground: {select: z_min, bc: fixed}\n"
                                                  "  loads:\n"
                                                  "    - {nodes: [3], each_N: 5, dir: [3, 0, 4]}\n"
                                                  "    - {nodes: z_max, total_N: 20}\n"),
                                            "tetra.yaml");
  FrameModel model;
  model.nodes_mm = body(file).nodes_mm;
  apply_supports_and_loads(body(file), model);
  ASSERT_EQ(model.supports.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(model.supports[k].first, k);
    EXPECT_EQ(model.supports[k].second, Support::fixed);
  }
  ASSERT_EQ(model.loads.size(), 2u);
  EXPECT_EQ(model.loads[0].node, 3);
  EXPECT_DOUBLE_EQ(model.loads[0].force_N.x, 3);  // 5 N along (3, 0, 4)/5
  EXPECT_DOUBLE_EQ(model.loads[0].force_N.z, 4);
  EXPECT_DOUBLE_EQ(model.loads[1].force_N.z, -20);  // one top node takes the whole total
}

TEST(ScaffoldDesign, ARodDiameterOutOfRangeNamesItsLine) {
  const std::string message = parse_error(tetra("rods: {diameter_mm: 2.0, material: steel}\n"));
  EXPECT_NE(message.find("bad.yaml:6: rods.diameter_mm: 2 mm is outside the rods' range 3.175 … "
                         "15.84 mm"),
            std::string::npos)
      << message;
  EXPECT_NE(parse_error(tetra("rods: {diameter_mm: 16}\n")).find("bad.yaml:6: rods.diameter_mm"),
            std::string::npos);
  EXPECT_NO_THROW(DesignFile::parse(tetra("rods: {diameter_mm: 15.84}\n"), "ok.yaml"));
}

TEST(ScaffoldDesign, BadKeysAndValuesAreLocated) {
  struct Case {
    std::string text, expected;
  };
  const std::string loads = "  loads: [{nodes: top, total_N: 20}]\n";
  const std::vector<Case> cases = {
      {tetra("rods: {diameter_mm: 3.175, colour: red}\n"), "bad.yaml:6: rods.colour"},
      {tetra("rods: {}\n"), "rods.diameter_mm: missing"},
      {tetra(kRods, "analysis:\n  ground: {select: middle}\n" + loads),
       "bad.yaml:13: analysis.ground.select: unknown selection 'middle'"},
      {tetra(kRods, "analysis:\n  ground: {select: z_min, bc: glued}\n" + loads),
       "analysis.ground.bc: unknown 'glued' (pinned, fixed)"},
      {tetra(kRods, "analysis:\n  ground: {nodes: [0, 1.5]}\n" + loads),
       "bad.yaml:13: analysis.ground.nodes[1]: 1.5 is not a whole number"},
      {tetra(kRods, "analysis:\n  ground: {select: z_min}\n  loads: [{nodes: top}]\n"),
       "bad.yaml:14: analysis.loads[0]: give exactly one of total_N"},
      {tetra(kRods, "analysis:\n  ground: {select: z_min}\n  loads: [{nodes: top, total_N: -3}]\n"),
       "analysis.loads[0].total_N: a load must be positive"},
      {tetra(kRods,
             "analysis:\n  ground: {select: z_min}\n  loads: [{nodes: top, each_N: 1, "
             "dir: [0, 0, 0]}]\n"),
       "analysis.loads[0].dir: a direction must not be zero"},
      {tetra(kRods, "analysis:\n  ground: {select: z_min}\n"), "analysis.loads"},
      {tetra() + "refine: {pick: 2}\n", "refine.pick: only 'top'"},
      {tetra() + "refine: {rank: cheapest}\n",
       "refine.rank: unknown 'cheapest' (average_stress, max_stress)"},
      {tetra() + "connectors: {fit_clearance_mm: 1.5}\n", "connectors.fit_clearance_mm"},
      {tetra() + "refine: {apply: [{type: 4, triangle: [3, 0, 1]}]}\n",
       "bad.yaml:15: refine.apply[0].type: 4 is not a whole number in 1 … 3"},
      {tetra() + "refine: {apply: [{type: 1, triangle: [3, 0]}]}\n",
       "refine.apply[0].triangle: expected [i, j, k]"},
      {tetra() + "constraints: {min_angle_deg: 200}\n", "constraints"},
  };
  for (const auto& c : cases)
    EXPECT_NE(parse_error(c.text).find(c.expected), std::string::npos)
        << c.expected << "\n got: " << parse_error(c.text);
}

TEST(ScaffoldDesign, TheModesNeedTheirOwnKeys) {
  const std::string head =
      "zipfab: 1\nkind: wire_scaffold\nname: m\nprinter: prusa-mk4\nmaterial: pla\n"
      "rods: {diameter_mm: 3.175}\n"
      "analysis: {ground: {select: z_min}, loads: [{nodes: top, total_N: 1}]}\n";
  EXPECT_NE(parse_error(head + "scaffold: {mode: auto}\n").find("input: missing (required)"),
            std::string::npos);
  EXPECT_NE(parse_error(head + "scaffold: {mode: hull}\n")
                .find("bad.yaml:8: scaffold.mode: "
                      "unknown mode 'hull'"),
            std::string::npos);
  EXPECT_NE(parse_error(head + "input: {mesh: m.stl}\nscaffold:\n  mode: sections\n  sections:\n"
                               "    - {point: [0, 0, 0], normal: [0, 0, 1]}\n")
                .find("at least two planes"),
            std::string::npos);
  EXPECT_NE(parse_error(head + "input: {mesh: m.stl}\nscaffold:\n  mode: sections\n  sections:\n"
                               "    - {point: [0, 0, 0], normal: [0, 0, 1], N: 2}\n"
                               "    - {point: [0, 0, 9], normal: [0, 0, 1]}\n")
                .find("bad.yaml:12: scaffold.sections[0].N: 2 is not a whole number in 3 … 64"),
            std::string::npos);
  EXPECT_NE(parse_error(head + "input: {mesh: m.stl, units: furlong}\nscaffold: {mode: auto}\n")
                .find("input.units: unknown unit 'furlong'"),
            std::string::npos);
  EXPECT_NE(parse_error(head + "scaffold: {mode: explicit, explicit: {nodes: [[0, 0, 0]], edges: "
                               "[[0, 1]]}}\n")
                .find("scaffold.explicit.edges[0]: 1 is not a whole number in 0 … 0"),
            std::string::npos);
  const DesignFile file = DesignFile::parse(
      head +
          "input: {mesh: parts/m.stl, units: cm, scale: 2}\nscaffold: {mode: auto, auto: "
          "{target_vertices: 12}}\n",
      "ok.yaml");
  EXPECT_DOUBLE_EQ(body(file).mesh_scale, 20);
  EXPECT_EQ(body(file).mesh_file, "parts/m.stl");
  EXPECT_EQ(body(file).target_vertices, 12u);
}

TEST(ScaffoldDesign, SupportsAndLoadsOnNodesThatDoNotExistAreLocated) {
  const DesignFile file = DesignFile::parse(tetra(kRods,
                                                  "analysis:\n"
                                                  "  ground: {nodes: [0, 1, 2]}\n"
                                                  "  loads: [{nodes: [3, 12], total_N: 20}]\n"),
                                            "tetra.yaml");
  FrameModel model;
  model.nodes_mm = body(file).nodes_mm;
  const std::string message = error_message([&] { apply_supports_and_loads(body(file), model); });
  EXPECT_EQ(message,
            "tetra.yaml:14: analysis.loads[0].nodes[1]: node 12 does not exist (the scaffold has "
            "4 nodes, 0–3)");

  const DesignFile grounded = DesignFile::parse(
      tetra(kRods, "analysis:\n  ground: {nodes: [0, 1, 2]}\n  loads: [{nodes: [2], each_N: 1}]\n"),
      "tetra.yaml");
  FrameModel other;
  other.nodes_mm = body(grounded).nodes_mm;
  EXPECT_NE(error_message([&] {
              apply_supports_and_loads(body(grounded), other);
            }).find("node 2 is on the ground"),
            std::string::npos);
}

TEST(ScaffoldDesign, SetChangesTheBodyAndIsChecked) {
  DesignFile file = DesignFile::parse(tetra(), "tetra.yaml");
  file.apply_set("rods.diameter_mm=8");
  file.apply_set("refine.rank=max_stress");
  file.apply_set("connectors.coupon=true");
  file.apply_set("refine.max_iters=3");
  EXPECT_DOUBLE_EQ(body(file).rod_diameter_mm, 8);
  EXPECT_EQ(body(file).rank, RankBy::max_stress);
  EXPECT_TRUE(body(file).coupon);
  EXPECT_EQ(body(file).max_iterations, 3);
  EXPECT_NE(error_message([&] { file.apply_set("rods.diameter_mm=20"); }).find("15.84"),
            std::string::npos);
  EXPECT_NE(error_message([&] {
              file.apply_set("scaffold.target_vertices=3.5");
            }).find("--set scaffold.target_vertices"),
            std::string::npos);
}

TEST(ScaffoldDesign, RelativeMeshesAreFoundBesideTheDesignFile) {
  const auto dir = std::filesystem::temp_directory_path() / "zipfab-scaffold-design";
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "t.yaml") << tetra(); }
  const DesignFile file = DesignFile::load((dir / "t.yaml").string());
  EXPECT_EQ(file.header().base_dir, std::filesystem::absolute(dir));
  DesignFile moved = DesignFile::load((dir / "t.yaml").string());
  moved.set_base_dir("/srv/designs");
  EXPECT_EQ(moved.header().base_dir, "/srv/designs");
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold

// `zipfab slice` as a user runs it: files, exit codes, and the G-code read back millimetre by
// millimetre.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "printer/gcode_reader.hpp"
#include "printer/gcode_stats.hpp"
#include "tests/integration/cli_runner.hpp"

using namespace zipfab::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path source_dir = ZIPFAB_SOURCE_DIR;
const std::string box_stl = (source_dir / "examples/parts/box-20x10x3.stl").string();

struct SliceOutput {
  CliResult result;
  fs::path gcode;
  json manifest;
  zipfab::printer::GcodeStats stats;
};

SliceOutput slice(const std::string& name, const std::string& stl, const std::string& arguments) {
  SliceOutput output;
  auto dir = fresh_dir(name);
  output.result = run_zipfab("slice " + stl + " " + arguments + " -o " + dir.string());
  auto stem = fs::path(stl).stem().string();
  output.gcode = dir / (stem + ".gcode");
  if (output.result.exit_code != 0 || !fs::exists(output.gcode)) return output;
  output.manifest = json::parse(read_text(dir / (stem + ".manifest.json")));
  std::ifstream in(output.gcode);
  output.stats = zipfab::printer::compute_gcode_stats(in);
  return output;
}

double feature_e_per_mm(const zipfab::printer::LayerStats& layer, const std::string& feature) {
  auto it = layer.features.find(feature);
  return it == layer.features.end() ? 0 : it->second.e_per_mm();
}

// Mean E per mm of a feature over the layers in [first, last] that have it.
double mean_e_per_mm(const zipfab::printer::GcodeStats& stats, int first, int last,
                     const std::string& feature) {
  double filament = 0, path = 0;
  for (int index = first; index <= last; ++index) {
    const auto* layer = stats.layer(index);
    if (layer == nullptr) continue;
    auto it = layer->features.find(feature);
    if (it == layer->features.end()) continue;
    filament += it->second.filament_mm;
    path += it->second.path_mm;
  }
  return path > 0 ? filament / path : 0;
}

void write_ascii_stl(const fs::path& path,
                     const std::vector<std::array<std::array<double, 3>, 3>>& triangles) {
  std::ofstream out(path);
  out << "solid test\n";
  for (const auto& triangle : triangles) {
    out << " facet normal 0 0 0\n  outer loop\n";
    for (const auto& vertex : triangle)
      out << "   vertex " << vertex[0] << " " << vertex[1] << " " << vertex[2] << "\n";
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid test\n";
}

std::vector<std::array<std::array<double, 3>, 3>> box_triangles(double sx, double sy, double sz) {
  std::array<std::array<double, 3>, 8> v{{{0, 0, 0},
                                          {sx, 0, 0},
                                          {sx, sy, 0},
                                          {0, sy, 0},
                                          {0, 0, sz},
                                          {sx, 0, sz},
                                          {sx, sy, sz},
                                          {0, sy, sz}}};
  int faces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                      {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::vector<std::array<std::array<double, 3>, 3>> triangles;
  for (auto& face : faces) triangles.push_back({v[face[0]], v[face[1]], v[face[2]]});
  return triangles;
}

}  // namespace

TEST(SliceCli, PlainBoxLayersAndZ) {
  auto out = slice("plain-box", box_stl, "--printer generic-marlin --material pla");
  ASSERT_EQ(out.result.exit_code, 0) << out.result.err;
  ASSERT_EQ(out.manifest["layers"].size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_NEAR(out.manifest["layers"][i]["z"].get<double>(), 0.3 * (i + 1), 1e-9) << i;
    EXPECT_EQ(out.manifest["layers"][i]["region"], "plain");
  }
  EXPECT_TRUE(out.manifest["pauses"].empty());
  ASSERT_EQ(out.stats.layer_count(), 10);
  for (int i = 0; i < 10; ++i) {
    const auto* layer = out.stats.layer(i);
    ASSERT_NE(layer, nullptr);
    EXPECT_NEAR(*layer->z, 0.3 * (i + 1), 1e-9);
    EXPECT_GT(layer->filament_mm(), 0) << "layer " << i << " prints";
  }
  EXPECT_TRUE(out.stats.host_lines.empty());
  EXPECT_NEAR(out.manifest["filament_mm"].get<double>(), out.stats.filament_mm, 1e-3);
  // The summary names the layers and the filament.
  EXPECT_NE(out.result.out.find("10 layers"), std::string::npos) << out.result.out;
}

TEST(SliceCli, MeshBoxPausesAndBonds) {
  auto out = slice("mesh-box", box_stl,
                   "--printer generic-marlin --material pla --mesh fiberglass-screen-0.3");
  ASSERT_EQ(out.result.exit_code, 0) << out.result.err;
  const auto& layers = out.manifest["layers"];
  ASSERT_EQ(layers.size(), 10u);
  const char* regions[] = {"lower", "lower", "lower", "placeholder", "upper",
                           "upper", "upper", "upper", "upper",       "upper"};
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(layers[i]["region"], regions[i]) << i;
    EXPECT_NEAR(layers[i]["z"].get<double>(), 0.3 * (i + 1), 1e-9) << i;
  }
  EXPECT_NEAR(layers[4]["z"].get<double>(), 1.5, 1e-9);  // top of lower 0.9 + mesh 0.3 + layer 0.3
  ASSERT_EQ(out.manifest["pauses"].size(), 1u);
  EXPECT_EQ(out.manifest["pauses"][0]["after_layer"], 2);
  EXPECT_NEAR(out.manifest["pauses"][0]["z"].get<double>(), 0.9, 1e-9);
  EXPECT_NEAR(out.manifest["bonding_flow"].get<double>(), 2.2, 1e-9);

  // The pause: after the last extrusion of layer 2, before layer 3 begins.
  ASSERT_EQ(out.stats.host_lines.size(), 1u);
  EXPECT_EQ(out.stats.host_lines[0].text, "pause mesh layer=2 z=0.900");
  std::size_t last_layer2_extrusion = 0, layer3_line = 0;
  {
    std::ifstream in(out.gcode);
    zipfab::printer::GcodeReader reader;
    std::string line;
    while (std::getline(in, line)) {
      const auto* move = reader.read_line(line);
      if (move && move->layer == 2 && move->kind == zipfab::printer::MoveKind::extrusion)
        last_layer2_extrusion = move->line;
      if (reader.layer_started() && reader.layer() == 3) layer3_line = reader.line_number();
      if (move && move->layer == 3)
        ADD_FAILURE() << "the nozzle moves in the placeholder at line " << move->line;
    }
  }
  EXPECT_GT(out.stats.host_lines[0].line, last_layer2_extrusion);
  EXPECT_LT(out.stats.host_lines[0].line, layer3_line);

  // No extrusion in the placeholder.
  const auto* placeholder = out.stats.layer(3);
  ASSERT_NE(placeholder, nullptr);
  EXPECT_EQ(placeholder->filament_mm(), 0);
  EXPECT_EQ(placeholder->region, "placeholder");

  // The bonding layer: inner wall and skin at 2.2x the E per mm of the other upper layers, outer
  // wall 1.0x.
  const auto* bond = out.stats.layer(4);
  ASSERT_NE(bond, nullptr);
  for (const char* feature : {"inner_wall", "skin"}) {
    double reference = mean_e_per_mm(out.stats, 5, 9, feature);
    ASSERT_GT(reference, 0) << feature;
    EXPECT_NEAR(feature_e_per_mm(*bond, feature) / reference, 2.2, 0.022) << feature;
  }
  EXPECT_NEAR(feature_e_per_mm(*bond, "outer_wall") / mean_e_per_mm(out.stats, 5, 9, "outer_wall"),
              1.0, 0.01);
  // The lower layers are standard.
  EXPECT_NEAR(
      mean_e_per_mm(out.stats, 0, 2, "inner_wall") / mean_e_per_mm(out.stats, 5, 9, "inner_wall"),
      1.0, 0.01);
  EXPECT_NE(out.result.out.find("pause after layer 2 at Z 0.900"), std::string::npos)
      << out.result.out;
  EXPECT_NE(out.result.out.find("bonding flow 220 %"), std::string::npos) << out.result.out;
}

TEST(SliceCli, BondingLayerInfillAtBondFlow) {
  // Without bottom skin in the upper part, the bonding layer has sparse infill too.
  auto out = slice(
      "mesh-box-infill", box_stl,
      "--printer generic-marlin --material pla --mesh fiberglass-screen-0.3 --set bottom_layers=0 "
      "--set top_layers=0");
  ASSERT_EQ(out.result.exit_code, 0) << out.result.err;
  const auto* bond = out.stats.layer(4);
  ASSERT_NE(bond, nullptr);
  double reference = mean_e_per_mm(out.stats, 5, 9, "infill");
  ASSERT_GT(reference, 0);
  EXPECT_NEAR(feature_e_per_mm(*bond, "infill") / reference, 2.2, 0.022);
}

TEST(SliceCli, RelativeEPrinterBondsToo) {
  auto out = slice("mesh-box-mk4", box_stl,
                   "--printer prusa-mk4 --material pla --mesh fiberglass-screen-0.3");
  ASSERT_EQ(out.result.exit_code, 0) << out.result.err;
  const auto* bond = out.stats.layer(4);
  ASSERT_NE(bond, nullptr);
  EXPECT_NEAR(feature_e_per_mm(*bond, "skin") / mean_e_per_mm(out.stats, 5, 9, "skin"), 2.2, 0.022);
  EXPECT_NEAR(feature_e_per_mm(*bond, "outer_wall") / mean_e_per_mm(out.stats, 5, 9, "outer_wall"),
              1.0, 0.01);
}

TEST(SliceCli, EveryMoveStaysOnTheBed) {
  for (const char* printer : {"generic-marlin", "prusa-mk4", "creality-ender3"}) {
    auto out = slice(
        std::string("bed-") + printer, (source_dir / "examples/parts/tooth-arc-12.stl").string(),
        std::string("--printer ") + printer + " --material pla --mesh fiberglass-screen-0.3");
    ASSERT_EQ(out.result.exit_code, 0) << out.result.err;
    double width = std::stod(out.manifest["settings"]["bed_width"].get<std::string>());
    double depth = std::stod(out.manifest["settings"]["bed_depth"].get<std::string>());
    std::ifstream in(out.gcode);
    zipfab::printer::GcodeReader reader;
    std::size_t moves = 0;
    reader.read(in, [&](const zipfab::printer::GcodeMove& move) {
      ++moves;
      EXPECT_TRUE(move.to.x >= 0 && move.to.x <= width && move.to.y >= 0 && move.to.y <= depth)
          << printer << " line " << move.line << " goes to " << move.to.x << " " << move.to.y;
    });
    EXPECT_GT(moves, 100u);
  }
}

TEST(SliceCli, SolidBoxExtrudesItsVolume) {
  auto out = slice("solid-box", box_stl,
                   "--printer generic-marlin --material pla --set infill_density=100");
  ASSERT_EQ(out.result.exit_code, 0) << out.result.err;
  const double filament_area = M_PI * 1.75 * 1.75 / 4;
  const double volume = out.stats.filament_mm * filament_area;
  EXPECT_NEAR(volume / (20.0 * 10.0 * 3.0), 1.0, 0.05) << volume << " mm³ extruded";
}

TEST(SliceCli, PrintrunGcoderAgrees) {
  for (const char* printer : {"generic-marlin", "prusa-mk4"}) {
    for (const char* mesh : {"", "--mesh fiberglass-screen-0.3"}) {
      auto out = slice(std::string("gcoder-") + printer + (*mesh ? "-mesh" : ""),
                       (source_dir / "examples/parts/tooth-arc-12.stl").string(),
                       std::string("--printer ") + printer + " --material pla " + mesh);
      ASSERT_EQ(out.result.exit_code, 0) << out.result.err;
      auto check = run_shell("/usr/bin/python3 " +
                             (source_dir / "tests/integration/gcoder_check.py").string() + " " +
                             out.gcode.string());
      ASSERT_EQ(check.exit_code, 0) << check.err;
      auto gcoder = json::parse(check.out);
      // gcoder counts the layers that extrude; the placeholder extrudes nothing.
      int printed_layers = 0;
      for (const auto& layer : out.manifest["layers"])
        printed_layers += layer["region"] != "placeholder";
      EXPECT_EQ(gcoder["layers"].get<int>(), printed_layers) << printer << " " << mesh;
      EXPECT_NEAR(gcoder["filament_mm"].get<double>() / out.manifest["filament_mm"].get<double>(),
                  1.0, 0.01)
          << printer << " " << mesh;
    }
  }
}

namespace {
// A bad input: exit code 2, one line on stderr that contains `expected`, and no output at all.
void expect_rejected(const std::string& name, const std::string& stl, const std::string& arguments,
                     const std::string& expected) {
  auto dir = fs::temp_directory_path() / "zipfab-it" / ("bad-" + name);
  fs::remove_all(dir);
  auto result = run_zipfab("slice " + stl + " " + arguments + " -o " + dir.string());
  EXPECT_EQ(result.exit_code, 2) << name << ": " << result.err;
  EXPECT_NE(result.err.find(expected), std::string::npos) << name << ": " << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1)
      << name << ": " << result.err;
  EXPECT_FALSE(fs::exists(dir)) << name << ": output left behind";
}
}  // namespace

TEST(SliceCli, BadInputIsRejectedWithoutOutput) {
  auto dir = fresh_dir("bad-inputs");
  const std::string profiles = "--printer generic-marlin --material pla";

  auto open = box_triangles(20, 10, 3);
  open.pop_back();
  write_ascii_stl(dir / "open.stl", open);
  expect_rejected("open", (dir / "open.stl").string(), profiles, "open");

  auto flipped = box_triangles(20, 10, 3);
  for (auto& triangle : flipped) std::swap(triangle[1], triangle[2]);
  write_ascii_stl(dir / "inside-out.stl", flipped);
  // The repair turns an inside-out part out (tests/integration/mesh_repair_cli_test.cpp);
  // --strict refuses it as before.
  expect_rejected("inside-out", (dir / "inside-out.stl").string(), profiles + " --strict",
                  "inside-out");

  auto doubled = box_triangles(20, 10, 3);
  doubled.push_back(doubled[0]);
  doubled.push_back({doubled[0][0], doubled[0][2], {10, -5, 0}});
  write_ascii_stl(dir / "non-manifold.stl", doubled);
  expect_rejected("non-manifold", (dir / "non-manifold.stl").string(), profiles, "non-manifold");

  auto degenerate = box_triangles(20, 10, 3);
  degenerate.push_back({{{1, 1, 0}, {2, 2, 0}, {3, 3, 0}}});
  write_ascii_stl(dir / "degenerate.stl", degenerate);
  expect_rejected("degenerate", (dir / "degenerate.stl").string(), profiles + " --strict",
                  "degenerate");

  write_ascii_stl(dir / "empty.stl", {});
  expect_rejected("empty", (dir / "empty.stl").string(), profiles, "empty");

  write_ascii_stl(dir / "huge.stl", box_triangles(300, 10, 3));
  expect_rejected("too-large", (dir / "huge.stl").string(), profiles, "larger than the bed");

  std::ofstream(dir / "text.stl") << "this is not an STL file\n";
  expect_rejected("not-stl", (dir / "text.stl").string(), profiles, "text.stl");

  expect_rejected("missing", (dir / "missing.stl").string(), profiles, "missing.stl");
  expect_rejected("unknown-key", box_stl, profiles + " --set wal_count=3",
                  "unknown key `wal_count`");
  expect_rejected("bad-value", box_stl, profiles + " --set layer_height=2",
                  "layer_height: 2 is out of range");
  expect_rejected("bad-printer", box_stl, "--printer prusa-mk9 --material pla",
                  "unknown printer profile `prusa-mk9`");
  expect_rejected("bad-mesh", box_stl, profiles + " --mesh chicken-wire",
                  "unknown mesh profile `chicken-wire`");
  // Too thin for three lower layers, the placeholder and an upper layer.
  write_ascii_stl(dir / "thin.stl", box_triangles(20, 10, 0.9));
  expect_rejected("too-thin", (dir / "thin.stl").string(),
                  profiles + " --mesh fiberglass-screen-0.3", "thin.stl");
}

TEST(SliceCli, SettingsCommandPrintsTheTable) {
  auto result = run_zipfab("settings");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.out.find("mesh_bond_factor"), std::string::npos);
  auto markdown = run_zipfab("settings --markdown");
  EXPECT_EQ(markdown.out, read_text(source_dir / "docs/profiles.md"));
}

TEST(SliceCli, RetractsOnlyWhenTravelLeavesThePart) {
  // Travel inside one island stays over the part and is not retracted; between the 12 teeth
  // of the arc it is, at most once per tooth and layer.
  auto box = slice("retract-box", box_stl, "--printer generic-marlin --material pla");
  ASSERT_EQ(box.result.exit_code, 0) << box.result.err;
  EXPECT_EQ(box.stats.retractions, 0u);
  auto arc = slice("retract-arc", (source_dir / "examples/parts/tooth-arc-12.stl").string(),
                   "--printer generic-marlin --material pla");
  ASSERT_EQ(arc.result.exit_code, 0) << arc.result.err;
  EXPECT_GE(arc.stats.retractions, 11u * 10u);
  EXPECT_LE(arc.stats.retractions, 12u * 10u);
}

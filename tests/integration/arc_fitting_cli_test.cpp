// Arc fitting as `zipfab slice` and `zipfab design` write it (issue 17), checked on the G-code
// read back: PrusaSlicer's cone and cylinder need at most half of CuraEngine's lines with arcs;
// every arc, cut into the segments Marlin plans, stays within the deviation of the path it
// replaced; the filament stays; the table leg's bonding layer is 220 % with arcs on and off.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "printer/gcode_stats.hpp"
#include "tests/integration/cli_runner.hpp"
#include "tests/integration/sliced_walls.hpp"

using namespace zipfab::test;
namespace fs = std::filesystem;

namespace {

const fs::path shapes = "/usr/share/PrusaSlicer/shapes";  // Debian's prusa-slicer
const fs::path source_dir = ZIPFAB_SOURCE_DIR;
constexpr double deviation_mm = 0.025;  // the default path_deviation_mm
constexpr double written_mm = 0.001;    // the G-code's 3 decimals

SlicedWalls slice_shape(const std::string& shape, const std::string& name,
                        const std::string& settings) {
  const fs::path dir = fresh_dir("arcs-" + name);
  const auto result =
      run_zipfab("slice " + (shapes / (shape + ".stl")).string() +
                 " --printer generic-marlin --material pla " + settings + " -o " + dir.string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return read_walls(dir / (shape + ".gcode"));
}

TEST(ArcFittingCli, TheConeAndCylinderNeedAtMostHalfOfCuraEnginesLines) {
  ASSERT_TRUE(fs::exists(shapes / "cone.stl")) << "tools/setup installs prusa-slicer";
  // CuraEngine's extrusion moves with the matched settings of ../shared/anchors/, as bench/slice
  // measures them (cura-engine 5.0 of Debian 12).
  const std::pair<const char*, std::size_t> cura[] = {{"cone", 12934}, {"cylinder", 22683}};
  for (const auto& [shape, cura_moves] : cura) {
    const SlicedWalls arcs =
        slice_shape(shape, std::string(shape) + "-on", "--set arc_fitting=true");
    const SlicedWalls lines = slice_shape(shape, std::string(shape) + "-off", "");
    EXPECT_GT(arcs.arcs, 100U) << shape;
    EXPECT_LE(arcs.extrusions * 2, cura_moves) << shape << ": " << arcs.extrusions;
    EXPECT_LT(arcs.extrusions * 3, lines.extrusions) << shape;
    // An arc is a little longer than its chords; the filament follows the arc.
    EXPECT_NEAR(arcs.filament_mm / lines.filament_mm, 1.0, 0.001) << shape;
  }
}

TEST(ArcFittingCli, ArcsAsMarlinCutsThemStayWithinTheDeviation) {
  ASSERT_TRUE(fs::exists(shapes / "cone.stl"));
  const SlicedWalls arcs = slice_shape("cone", "cone-fit", "--set arc_fitting=true");
  const SlicedWalls lines = slice_shape("cone", "cone-lines", "");
  const SlicedWalls full = slice_shape("cone", "cone-full", "--set path_resolution_mm=0");
  ASSERT_EQ(arcs.walls.size(), lines.walls.size());
  // Against the simplified path the arcs replaced, both ways.
  EXPECT_LE(farthest_wall_point(arcs, lines), deviation_mm + written_mm);
  EXPECT_LE(farthest_wall_point(lines, arcs), deviation_mm + written_mm);
  // Against the unsimplified walls: simplification and arcs each keep the deviation, and
  // together stay within it here too (an arc follows the curve its chords cut).
  const double arcs_from_full = farthest_wall_point(arcs, full);
  const double full_from_arcs = farthest_wall_point(full, arcs);
  EXPECT_LE(arcs_from_full, deviation_mm + written_mm);
  EXPECT_LE(full_from_arcs, deviation_mm + written_mm);
  EXPECT_NEAR(arcs.filament_mm / full.filament_mm, 1.0, 0.005);
}

TEST(ArcFittingCli, PrintrunsGcoderReadsTheArcs) {
  ASSERT_TRUE(fs::exists(shapes / "cone.stl"));
  const fs::path dir = fresh_dir("arcs-gcoder");
  auto result = run_zipfab("slice " + (shapes / "cone.stl").string() +
                           " --printer generic-marlin --material pla --set arc_fitting=true -o " +
                           dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto check =
      run_shell("/usr/bin/python3 " + (source_dir / "tests/integration/gcoder_check.py").string() +
                " " + (dir / "cone.gcode").string());
  ASSERT_EQ(check.exit_code, 0) << check.err;
  const auto gcoder = nlohmann::json::parse(check.out);
  const auto manifest = nlohmann::json::parse(read_text(dir / "cone.manifest.json"));
  EXPECT_EQ(gcoder["layers"].get<int>(), manifest["layer_count"].get<int>());
  EXPECT_NEAR(gcoder["filament_mm"].get<double>() / manifest["filament_mm"].get<double>(), 1.0,
              1e-4);
  // gcoder boxes an arc by its ends; ours also takes the arc's own extremes, so holds gcoder's.
  const auto& box = manifest["bounding_box"];
  EXPECT_GE(gcoder["xmin"].get<double>(), box["min"][0].get<double>() - written_mm);
  EXPECT_GE(gcoder["ymin"].get<double>(), box["min"][1].get<double>() - written_mm);
  EXPECT_LE(gcoder["xmax"].get<double>(), box["max"][0].get<double>() + written_mm);
  EXPECT_LE(gcoder["ymax"].get<double>(), box["max"][1].get<double>() + written_mm);
}

// E per mm of each feature of the bonding layer against the same feature's in the layer above it
// (the same outline: further up the table leg's skin turns into narrower gap fill).
std::map<std::string, double> bonding_ratios(const fs::path& gcode) {
  std::ifstream in(gcode);
  const auto stats = zipfab::printer::compute_gcode_stats(in);
  EXPECT_EQ(stats.host_lines.size(), 1U);
  if (stats.host_lines.empty()) return {};
  const std::string& text = stats.host_lines[0].text;  // "pause mesh layer=<n> z=<z>"
  const int pause_layer = std::stoi(text.substr(text.find("layer=") + 6));
  int bonding = -1;
  for (int i = pause_layer + 1; i < stats.layer_count() && bonding < 0; ++i)
    if (const auto* layer = stats.layer(i); layer && layer->filament_mm() > 0) bonding = i;
  std::map<std::string, double> ratios;
  const auto* bond = stats.layer(bonding);
  const auto* above = stats.layer(bonding + 1);
  if (bond == nullptr || above == nullptr) return ratios;
  for (const auto& [feature, figures] : bond->features) {
    const auto it = above->features.find(feature);
    if (it != above->features.end() && it->second.path_mm > 0)
      ratios[feature] = figures.e_per_mm() / it->second.e_per_mm();
  }
  return ratios;
}

TEST(ArcFittingCli, TheTableLegBondsAt220PercentWithArcsOnAndOff) {
  for (const bool on : {false, true}) {
    const fs::path dir = fresh_dir(on ? "arcs-leg-on" : "arcs-leg-off") / "out";
    const auto result =
        run_zipfab("design " + (source_dir / "examples/table-leg.yaml").string() +
                   " --set arc_fitting=" + (on ? "true" : "false") + " -o " + dir.string());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const fs::path gcode = dir / "plate-1.gcode";
    std::size_t arcs = 0;
    {
      std::ifstream in(gcode);
      std::string line;
      while (std::getline(in, line)) arcs += line.rfind("G2 ", 0) == 0 || line.rfind("G3 ", 0) == 0;
    }
    EXPECT_EQ(arcs > 0, on) << arcs;
    const auto ratios = bonding_ratios(gcode);
    ASSERT_FALSE(ratios.empty());
    for (const auto& [feature, ratio] : ratios) {
      SCOPED_TRACE((on ? "arcs on, " : "arcs off, ") + feature);
      EXPECT_NEAR(ratio, feature == "outer_wall" ? 1.0 : 2.2,
                  feature == "outer_wall" ? 0.01 : 0.022);
    }
  }
}

TEST(ArcFittingCli, EmbedBondsThroughArcsAt220Percent) {
  // Another print with arcs given a mesh afterwards: the bonding layer's arcs carry the flow.
  ASSERT_TRUE(fs::exists(shapes / "cone.stl"));
  const fs::path dir = fresh_dir("arcs-embed");
  auto result = run_zipfab("slice " + (shapes / "cone.stl").string() +
                           " --printer generic-marlin --material pla --set arc_fitting=true -o " +
                           dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  result = run_zipfab("embed " + (dir / "cone.gcode").string() +
                      " --mesh fiberglass-screen-0.3 --after-layer 10 --insert-gap -o " +
                      (dir / "embedded.gcode").string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  std::size_t bonding_arcs = 0;
  {
    std::ifstream in(dir / "embedded.gcode");
    zipfab::printer::GcodeReader reader;
    reader.read(in, [&](const zipfab::printer::GcodeMove& move) {
      bonding_arcs +=
          move.arc && move.layer == 11 && move.kind == zipfab::printer::MoveKind::extrusion;
    });
  }
  EXPECT_GT(bonding_arcs, 0U);
  const auto ratios = bonding_ratios(dir / "embedded.gcode");
  ASSERT_EQ(ratios.size(), 3U);
  for (const auto& [feature, ratio] : ratios) {
    SCOPED_TRACE(feature);
    EXPECT_NEAR(ratio, feature == "outer_wall" ? 1.0 : 2.2, feature == "outer_wall" ? 0.01 : 0.022);
  }
}

}  // namespace

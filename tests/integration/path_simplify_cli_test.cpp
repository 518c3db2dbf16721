// Toolpath simplification as `zipfab slice` writes it, checked on the G-code read back:
// PrusaSlicer's own cone (the part of issue 17 with 0.24 mm wall segments) sliced with and without
// it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "tests/integration/cli_runner.hpp"
#include "tests/integration/sliced_walls.hpp"

using namespace zipfab::test;
namespace fs = std::filesystem;

namespace {

const fs::path cone_stl = "/usr/share/PrusaSlicer/shapes/cone.stl";  // Debian's prusa-slicer
constexpr double deviation_mm = 0.025;                               // the default
// The G-code's 3 decimals move a point by up to 0.0007 mm.
constexpr double written_mm = 0.001;

using Sliced = SlicedWalls;

Sliced slice_cone(const std::string& name, const std::string& settings) {
  const fs::path dir = fresh_dir(name);
  const auto result =
      run_zipfab("slice " + cone_stl.string() + " --printer generic-marlin --material pla " +
                 settings + " -o " + dir.string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return read_walls(dir / "cone.gcode");
}

TEST(PathSimplifyCli, ConeWallsStayWithinTheDeviationWithAQuarterOfTheLines) {
  ASSERT_TRUE(fs::exists(cone_stl)) << "tools/setup installs prusa-slicer, whose shapes these are";
  const Sliced simplified = slice_cone("simplify-on", "");
  const Sliced full = slice_cone("simplify-off", "--set path_resolution_mm=0");
  ASSERT_EQ(simplified.walls.size(), full.walls.size());
  // 30,371 extrusion moves unsimplified, 7,170 simplified when this was written.
  EXPECT_LT(simplified.extrusions * 4, full.extrusions)
      << simplified.extrusions << " vs " << full.extrusions;
  EXPECT_LE(farthest_wall_point(simplified, full), deviation_mm + written_mm);
  EXPECT_LE(farthest_wall_point(full, simplified), deviation_mm + written_mm);
  EXPECT_NEAR(simplified.filament_mm / full.filament_mm, 1.0, 0.005)
      << simplified.filament_mm << " vs " << full.filament_mm;
}

TEST(PathSimplifyCli, ADeviationOfZeroWritesTheUnsimplifiedPrint) {
  ASSERT_TRUE(fs::exists(cone_stl));
  const Sliced off = slice_cone("deviation-off", "--set path_deviation_mm=0");
  const Sliced full = slice_cone("resolution-off", "--set path_resolution_mm=0");
  EXPECT_EQ(off.extrusions, full.extrusions);
  EXPECT_DOUBLE_EQ(off.filament_mm, full.filament_mm);
}

}  // namespace

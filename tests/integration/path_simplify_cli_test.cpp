// Toolpath simplification as `zipfab slice` writes it, checked on the G-code read back:
// PrusaSlicer's own cone (the part of issue 17 with 0.24 mm wall segments) sliced with and without
// it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "printer/gcode_reader.hpp"
#include "tests/integration/cli_runner.hpp"

using namespace zipfab::test;
namespace fs = std::filesystem;

namespace {

const fs::path cone_stl = "/usr/share/PrusaSlicer/shapes/cone.stl";  // Debian's prusa-slicer
constexpr double deviation_mm = 0.025;                               // the default
// The G-code's 3 decimals move a point by up to 0.0007 mm.
constexpr double written_mm = 0.001;

struct Segment {
  zipfab::printer::GcodePoint from, to;
};

struct Sliced {
  std::map<std::pair<int, std::string>, std::vector<Segment>> walls;  // by layer and feature
  std::size_t extrusions = 0;
  double filament_mm = 0;
};

Sliced slice_cone(const std::string& name, const std::string& settings) {
  const fs::path dir = fresh_dir(name);
  const auto result =
      run_zipfab("slice " + cone_stl.string() + " --printer generic-marlin --material pla " +
                 settings + " -o " + dir.string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  Sliced sliced;
  std::ifstream in(dir / "cone.gcode");
  zipfab::printer::GcodeReader reader;
  reader.read(in, [&](const zipfab::printer::GcodeMove& move) {
    if (move.kind != zipfab::printer::MoveKind::extrusion) return;
    ++sliced.extrusions;
    sliced.filament_mm += move.delta_e;
    const std::string feature(move.feature);
    if (feature == "outer_wall" || feature == "inner_wall")
      sliced.walls[{move.layer, feature}].push_back({move.from, move.to});
  });
  return sliced;
}

double distance_to(const zipfab::printer::GcodePoint& p, const Segment& s) {
  const double dx = s.to.x - s.from.x, dy = s.to.y - s.from.y, l2 = dx * dx + dy * dy;
  const double t =
      l2 > 0 ? std::clamp(((p.x - s.from.x) * dx + (p.y - s.from.y) * dy) / l2, 0.0, 1.0) : 0;
  return std::hypot(p.x - s.from.x - t * dx, p.y - s.from.y - t * dy);
}

// The largest distance from a point of `from`'s walls (ends and midpoints of each move) to the
// nearest move of `to`'s walls of the same layer and feature.
double farthest_wall_point(const Sliced& from, const Sliced& to) {
  double worst = 0;
  for (const auto& [key, segments] : from.walls) {
    const auto other = to.walls.find(key);
    if (other == to.walls.end()) return 1e300;  // a wall that the other print lacks
    for (const auto& s : segments) {
      const zipfab::printer::GcodePoint mid{(s.from.x + s.to.x) / 2, (s.from.y + s.to.y) / 2,
                                            s.to.z};
      for (const auto& p : {s.from, mid, s.to}) {
        double nearest = 1e300;
        for (const auto& o : other->second) nearest = std::min(nearest, distance_to(p, o));
        worst = std::max(worst, nearest);
      }
    }
  }
  return worst;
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

// `zipfab design` as a user runs it: the files it writes, --check, and bad designs.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "printer/gcode_stats.hpp"
#include "tests/integration/cli_runner.hpp"

using namespace zipfab::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
const fs::path source_dir = ZIPFAB_SOURCE_DIR;
}

TEST(DesignCli, TableLegBecomesPlatesThatPauseForTheMesh) {
  auto dir = fresh_dir("design-table-leg") / "out";
  auto result = run_zipfab("design " + (source_dir / "examples/table-leg.yaml").string() + " -o " +
                           dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  for (const char* name : {"assembled.stl", "layout.svg", "design.manifest.json"})
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  auto manifest = json::parse(read_text(dir / "design.manifest.json"));
  ASSERT_TRUE(manifest.contains("plates"));
  const std::size_t plates = manifest["plates"].size();
  ASSERT_GE(plates, 1u);
  for (std::size_t n = 1; n <= plates; ++n) {
    const auto stem = "plate-" + std::to_string(n);
    ASSERT_TRUE(fs::exists(dir / (stem + ".stl"))) << stem;
    ASSERT_TRUE(fs::exists(dir / (stem + ".gcode"))) << stem;
    auto plate = json::parse(read_text(dir / (stem + ".manifest.json")));
    // One plate is one print with one mesh pause, and the bonding layer at 220 %.
    ASSERT_EQ(plate["pauses"].size(), 1u) << stem;
    EXPECT_NEAR(plate["bonding_flow"].get<double>(), 2.2, 1e-9) << stem;
    std::ifstream in(dir / (stem + ".gcode"));
    auto stats = zipfab::printer::compute_gcode_stats(in);
    ASSERT_EQ(stats.host_lines.size(), 1u) << stem;
    EXPECT_EQ(stats.host_lines[0].text.rfind("pause mesh layer=", 0), 0u)
        << stats.host_lines[0].text;
    EXPECT_GT(stats.filament_mm, 0) << stem;
  }
}

TEST(DesignCli, CheckWritesNothing) {
  auto dir = fresh_dir("design-check") / "out";
  auto result = run_zipfab("design --check " + (source_dir / "examples/spine.yaml").string() +
                           " -o " + dir.string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(result.out.empty());
}

TEST(DesignCli, BadDesignsExitTwoWithTheKeyAndNoOutput) {
  auto dir = fresh_dir("design-bad");
  struct Case {
    std::string name, text, expected;
  };
  const std::string head = "zipfab: 1\nkind: structcurve\nname: bad\n";
  const std::string profiles = "printer: prusa-mk4\nmaterial: pla\nmesh: fiberglass-screen-0.3\n";
  std::vector<Case> cases = {
      {"points",
       head +
           "spline:\n  control_points: [[0,0,0],[10,0,0],[20,0,0]]\n  theta_deg: [0, 0, 0]\n"
           "template: revolute-a\ntolerance: 0.8\n" +
           profiles,
       "control_points"},
      {"tolerance",
       head +
           "spline:\n  control_points: [[0,0,0],[30,0,0],[60,0,0],[90,0,0]]\n"
           "  theta_deg: [0, 0, 0, 0]\ntemplate: revolute-a\ntolerance: 3\n" +
           profiles,
       "tolerance"},
      {"template",
       head +
           "spline:\n  control_points: [[0,0,0],[30,0,0],[60,0,0],[90,0,0]]\n"
           "  theta_deg: [0, 0, 0, 0]\ntemplate: revolute-z\ntolerance: 0.8\n" +
           profiles,
       "revolute-z"},
  };
  // A bend tighter than the template allows: the template and its sizes, each after its name.
  cases.push_back({"curvature",
                   head +
                       "spline:\n  control_points: [[0,0,0],[20,0,0],[40,0,20],[40,0,160]]\n"
                       "  theta_deg: [0, 0, 0, 0]\ntemplate: revolute-a\n"
                       "tooth: {pitch: 10, width: 24, height: 6}\ntolerance: 0.8\n" +
                       profiles,
                   "(revolute-a: pitch 10 mm, width 24 mm, height 6 mm, tolerance 0.8 mm); teeth "
                   "would penetrate"});
  for (const auto& c : cases) {
    auto file = dir / (c.name + ".yaml");
    std::ofstream(file) << c.text;
    auto out = dir / ("out-" + c.name);
    auto result = run_zipfab("design " + file.string() + " -o " + out.string());
    EXPECT_EQ(result.exit_code, 2) << c.name << ": " << result.err;
    EXPECT_NE(result.err.find(c.expected), std::string::npos) << c.name << ": " << result.err;
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1)
        << c.name << ": " << result.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
}

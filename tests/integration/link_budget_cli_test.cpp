// The link budget (issue 17) as `zipfab slice` and `zipfab design` write it: no layer of any
// example or of PrusaSlicer's shapes needs more than 60 % of a 115200-baud link carrying one
// line at a time, and each layer's count of commands is what the G-code holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/integration/cli_runner.hpp"

using namespace zipfab::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path source_dir = ZIPFAB_SOURCE_DIR;
const fs::path shapes_dir = "/usr/share/PrusaSlicer/shapes";  // Debian's prusa-slicer

// Commands per ";LAYER:" section of a G-code file, counted from the text alone.
std::vector<std::size_t> commands_per_layer(const fs::path& gcode) {
  std::vector<std::size_t> out;
  std::ifstream in(gcode);
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with(";LAYER:"))
      out.push_back(0);
    else if (!out.empty() && !line.empty() && line[0] != ';' && line[0] != '@')
      ++out.back();
  }
  return out;
}

// Checks one manifest and its G-code; returns the busiest layer's share.
double check_manifest(const fs::path& manifest_path, double baud = 115200) {
  const json manifest = json::parse(read_text(manifest_path));
  const auto gcode = manifest_path.parent_path() / manifest.at("gcode_file").get<std::string>();
  const auto counted = commands_per_layer(gcode);
  const auto& layers = manifest.at("layers");
  EXPECT_EQ(layers.size(), counted.size()) << manifest_path;
  // The last layer's section also holds the end G-code, which is no layer's.
  for (std::size_t i = 0; i + 1 < std::min(layers.size(), counted.size()); ++i)
    EXPECT_EQ(layers[i].at("commands").get<std::size_t>(), counted[i])
        << manifest_path << " layer " << i;
  const auto& budget = manifest.at("link_budget");
  EXPECT_EQ(budget.at("baud").get<double>(), baud);
  double busiest = 0;
  for (const auto& layer : layers)
    if (layer.at("time_s").get<double>() > 0.01)
      busiest = std::max(busiest, layer.at("lines_per_s").get<double>());
  EXPECT_NEAR(budget.at("lines_per_s").get<double>(), busiest, 0.1) << manifest_path;
  return budget.at("share").get<double>();
}

TEST(LinkBudgetCli, NoShapeNeedsMoreThanSixtyPercentOfAPingPongLink) {
  ASSERT_TRUE(fs::exists(shapes_dir)) << "tools/setup installs prusa-slicer";
  int shapes = 0;
  for (const auto& entry : fs::directory_iterator(shapes_dir)) {
    if (entry.path().extension() != ".stl") continue;
    const auto dir = fresh_dir("link-budget-" + entry.path().stem().string());
    const auto result = run_zipfab("slice " + entry.path().string() +
                                   " --printer generic-marlin --material pla -o " + dir.string());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    EXPECT_EQ(result.err, "") << entry.path();  // no link warning
    EXPECT_NE(result.out.find("  link: the busiest layer"), std::string::npos);
    const double share = check_manifest(dir / (entry.path().stem().string() + ".manifest.json"));
    EXPECT_LE(share, 0.6) << entry.path();
    ++shapes;
  }
  EXPECT_EQ(shapes, 13);
}

TEST(LinkBudgetCli, NoExamplePlateNeedsMoreThanSixtyPercent) {
  for (const char* example : {"boat-arch", "spine", "table-leg", "twist"}) {
    const auto dir = fresh_dir(std::string("link-budget-") + example) / "out";
    const auto result = run_zipfab(
        "design -q " + (source_dir / "examples" / (std::string(example) + ".yaml")).string() +
        " -o " + dir.string());
    ASSERT_EQ(result.exit_code, 0) << example << ": " << result.err;
    int plates = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (!name.starts_with("plate-") || !name.ends_with(".manifest.json")) continue;
      EXPECT_LE(check_manifest(entry.path()), 0.6) << entry.path();
      ++plates;
    }
    EXPECT_GT(plates, 0) << example;
  }
}

TEST(LinkBudgetCli, ASlowLinkGetsOneWarningAndTheSliceStillSucceeds) {
  // The cone's walls at 9600 baud with the link slow-down off: far more lines than it carries.
  const auto dir = fresh_dir("link-budget-9600");
  const auto result = run_zipfab("slice " + (shapes_dir / "cone.stl").string() +
                                 " --printer generic-marlin --material pla --set serial_baud=9600"
                                 " --set link_line_rate_percent=0 -o " +
                                 dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(result.err.rfind("warning: ", 0), 0u) << result.err;
  EXPECT_NE(result.err.find("than 9600 baud carries one line at a time"), std::string::npos);
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1);
  const json manifest = json::parse(read_text(dir / "cone.manifest.json"));
  EXPECT_GT(manifest.at("link_budget").at("share").get<double>(), 1.0);
  // With the slow-down on, the same link is kept within 60 %.
  const auto kept = run_zipfab(
      "slice " + (shapes_dir / "cone.stl").string() +
      " --printer generic-marlin --material pla --set serial_baud=9600 -o " + dir.string());
  ASSERT_EQ(kept.exit_code, 0) << kept.err;
  EXPECT_EQ(kept.err, "");
  EXPECT_LE(check_manifest(dir / "cone.manifest.json", 9600), 0.6);
}

}  // namespace

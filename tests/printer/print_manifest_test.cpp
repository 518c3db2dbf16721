#include <gtest/gtest.h>

#include "printer/print_hash.hpp"
#include "printer/print_manifest.hpp"
#include "tests/printer/printer_test_support.hpp"

namespace zipfab::printer {
namespace {

TEST(PrintManifest, HoldsLayersPausesFilamentAndSettings) {
  auto settings = test::plain_settings();
  settings.set_from_text("layer_height", "0.3", "printer.yaml:4");
  const auto stack = test::mesh_stack(2.2);
  GcodeSummary summary;
  const std::string gcode = test::write(settings, stack, &summary);
  const std::string hash = Sha256::hex("solid part\n");
  const auto manifest = PrintManifest::make(stack, settings, summary, hash, "part.gcode");

  EXPECT_EQ(manifest["generator"], "zipfab");
  EXPECT_EQ(manifest["gcode_file"], "part.gcode");
  EXPECT_EQ(manifest["input_sha256"], hash);
  EXPECT_EQ(manifest["layer_count"], 7);
  ASSERT_EQ(manifest["layers"].size(), 7u);
  EXPECT_EQ(manifest["layers"][3]["region"], "placeholder");
  EXPECT_EQ(manifest["layers"][4]["z"], 1.5);
  EXPECT_EQ(manifest["layers"][4]["height"], 0.3);
  EXPECT_EQ(manifest["layers"][4]["index"], 4);
  ASSERT_EQ(manifest["pauses"].size(), 1u);
  EXPECT_EQ(manifest["pauses"][0]["after_layer"], 2);
  EXPECT_EQ(manifest["pauses"][0]["z"], 0.9);
  EXPECT_EQ(manifest["pauses"][0]["reason"], "mesh");
  EXPECT_EQ(manifest["pauses"][0]["mode"], "host");
  const auto lines = test::lines_of(gcode);
  const std::size_t pause_line = manifest["pauses"][0]["line"];
  EXPECT_EQ(lines.at(pause_line - 1), "@pause mesh layer=2 z=0.900");
  EXPECT_EQ(manifest["bonding_flow"], 2.2);
  EXPECT_NEAR(manifest["filament_mm"].get<double>(), summary.filament_mm, 1e-5);
  EXPECT_NEAR(manifest["filament_g"].get<double>(), summary.filament_g, 1e-3);
  EXPECT_NEAR(manifest["estimated_time_s"].get<double>(), summary.estimated_time_s, 0.05);
  EXPECT_EQ(manifest["bounding_box"]["min"], (std::vector<double>{50, 50, 0.3}));
  EXPECT_EQ(manifest["bounding_box"]["max"], (std::vector<double>{70, 60, 2.1}));
  EXPECT_EQ(manifest["gcode_lines"], lines.size());
  // Every setting, as its profile text.
  EXPECT_EQ(manifest["settings"].size(), settings.entries().size());
  for (const auto& [key, entry] : settings.entries())
    EXPECT_EQ(manifest["settings"][key], profiles::Settings::value_text(entry)) << key;
  EXPECT_EQ(manifest["settings"]["start_gcode"], "G28");
  EXPECT_EQ(manifest["settings"]["relative_e"], "false");
}

TEST(PrintManifest, FileName) {
  EXPECT_EQ(PrintManifest::file_name("box"), "box.manifest.json");
}

}  // namespace
}  // namespace zipfab::printer

// MeshEmbedder's layer choices and every refusal of a file it cannot embed into; the shipped
// mesh profile's options; the streamed file and the report.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "printer/firmware_pause.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/mesh_embedder.hpp"
#include "profiles/profile_loader.hpp"
#include "tests/printer/embed_test_support.hpp"

namespace zipfab::printer {
namespace {

using namespace test;

TEST(EmbedEmbedder, LayerChoices) {
  EXPECT_EQ(error_of(zipfab_relative, options_after(7, true)),
            "layer 7 is past the end: the file's layers are 0–2");
  EXPECT_EQ(error_of(zipfab_relative, options_after(-1, true)),
            "layer -1 is not in the file: its layers are 0–2");
  EXPECT_EQ(error_of(zipfab_relative, options_after(2, true)),
            "layer 2 (Z 0.9) is the last printed layer: nothing is printed above the mesh");
  EmbedOptions at = options_after(0, true);
  at.after_layer.reset();
  at.at_z = 0.45;
  EXPECT_EQ(error_of(zipfab_relative, at),
            "no printed layer ends at Z 0.45: the nearest are layer 0 (Z 0.3) and layer 1 (Z 0.6)");
  at.at_z = 5;
  EXPECT_EQ(error_of(zipfab_relative, at), "Z 5 is past the end: the top layer 2 ends at Z 0.9");
  at.at_z = 0.6004;  // within the 3 decimals slicers write
  EXPECT_EQ(embed(zipfab_relative, at).report.pause_layer, 1);
  EmbedOptions none = options_after(0, true);
  none.after_layer.reset();
  EXPECT_EQ(error_of(zipfab_relative, none),
            "choose the layer the mesh is laid on: --after-layer N or --at-z Z");
}

TEST(EmbedEmbedder, LayerLeftOutBySlicerIsExplained) {
  std::string text = cura_absolute;
  text.replace(text.find(";LAYER:2"), 8, ";LAYER:3");
  EXPECT_EQ(error_of(text, options_after(2, true)),
            "layer 2 is not in the file (the slicer left it out because it prints nothing): "
            "choose the last printed layer below the mesh");
}

TEST(EmbedEmbedder, BadInput) {
  EXPECT_EQ(error_of("", options_after(0, true)), "not G-code: no G-code commands found");
  EXPECT_EQ(error_of("; just a comment\n", options_after(0, true)),
            "not G-code: no G-code commands found");
  EXPECT_EQ(error_of("M104 S200\nG28\nG1 X10 Y10\n", options_after(0, true)),
            "no recognisable layers: no ;LAYER: or ;LAYER_CHANGE comments with extrusion in "
            "them, and no extrusion moves");
  std::string binary = "solid\n";
  binary += std::string("\x01\x00\x02", 3);
  EXPECT_EQ(error_of(binary, options_after(0, true)), "line 2: not G-code text (binary data)");
  std::istringstream in(std::string("G28\nG1 X1\0\n", 11));
  try {
    MeshEmbedder::read_lines(in);
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(), "line 2: not G-code text (binary data)");
  }
  EXPECT_EQ(error_of("G20\n", options_after(0, true)),
            "line 1: inch units (G20) are not supported");
}

TEST(EmbedEmbedder, AlreadyAMeshPrintIsRefused) {
  std::string text = zipfab_relative;
  text.replace(text.find(";LAYER:1\n"), 9, "@pause mesh layer=0 z=0.300\n;LAYER:1\n");
  EXPECT_EQ(error_of(text, options_after(0, true)),
            "line 18: the file already has a mesh pause (slice it without a mesh, then embed)");
}

TEST(EmbedEmbedder, OtherPausesAreWarnedAbout) {
  std::string text = cura_absolute;
  text.replace(text.find("M140 S0\n"), 8, "M600\nM140 S0\n");
  const auto result = embed(text, options_after(0, true));
  ASSERT_EQ(result.report.warnings.size(), 1U);
  EXPECT_EQ(result.report.warnings[0],
            "line 26: the file already pauses here (M600); that pause "
            "stays");
}

TEST(EmbedEmbedder, SequentialPrintingIsRefused) {
  std::string text = cura_absolute;
  text.replace(text.find(";LAYER:2"), 8, ";LAYER:0");
  EXPECT_EQ(error_of(text, options_after(0, true)),
            "line 23: layer 0 comes after layer 1: objects printed one after another "
            "(sequential printing) cannot share a mesh");
}

TEST(EmbedEmbedder, SequentialPrintingWithoutLayerNumbersIsRefused) {
  // PrusaSlicer's "complete objects": the second object starts again at the first layer's Z.
  std::string text = prusa_gap;
  text += ";LAYER_CHANGE\n;Z:0.3\n;HEIGHT:0.3\nG1 Z.3 F9000\nG1 X20 Y20 E.5\n";
  EXPECT_EQ(error_of(text, options_after(0, true)),
            "line 35: layer 4 (Z 0.3) is below layer 3 (Z 1.5): objects printed one after another "
            "(sequential printing) cannot share a mesh");
}

TEST(EmbedEmbedder, LiftAboveMaxHeightIsRefused) {
  auto options = options_after(0, true);
  options.max_height = 0.8;
  EXPECT_EQ(error_of(zipfab_relative, options),
            "line 20: lifting Z 0.6 by the mesh thickness gives 0.9, above the printer's "
            "max_height 0.8");
}

TEST(EmbedEmbedder, OptionsFromTheShippedMeshProfile) {
  auto settings = profiles::Settings::defaults();
  const profiles::ProfileLoader loader;
  profiles::ProfileLoader::apply_file(settings, loader.resolve("mesh", "polyester-tulle-0.15"),
                                      profiles::SettingGroup::mesh);
  const auto options = EmbedOptions::from_settings(settings);
  EXPECT_DOUBLE_EQ(options.mesh_thickness, settings.get(profiles::key::mesh_thickness));
  EXPECT_DOUBLE_EQ(options.mesh_thickness, 0.15);
  EXPECT_DOUBLE_EQ(options.mesh_bond_factor, settings.get(profiles::key::mesh_bond_factor));
  EXPECT_EQ(options.pause.mode, PauseMode::host);
  const auto result = MeshEmbedder([&] {
                        auto o = options;
                        o.after_layer = 0;
                        o.insert_gap = true;
                        return o;
                      }())
                          .embed(lines_of(zipfab_relative));
  EXPECT_NEAR(result.report.bonding_flow, (1 + 0.15 / 0.3) * options.mesh_bond_factor, 1e-12);
}

TEST(EmbedEmbedder, StreamedFileGivesTheSameOutputAndReport) {
  for (const std::string* text : {&zipfab_relative, &cura_absolute, &prusa_gap}) {
    auto options = options_after(1, text == &prusa_gap ? false : true);
    if (text != &prusa_gap) options.after_layer = 0;
    const auto in_memory = embed(*text, options);
    std::istringstream in(*text);
    std::ostringstream out;
    const auto report = MeshEmbedder(options).embed(in, out);
    EXPECT_EQ(out.str(), joined(in_memory.lines));
    EXPECT_EQ(report.to_json(), in_memory.report.to_json());
  }
}

TEST(EmbedEmbedder, ReportJsonCarriesTheFigures) {
  const auto result = embed(cura_absolute, options_after(0, true));
  const auto json = result.report.to_json();
  EXPECT_EQ(json["source"]["slicer"], "Cura");
  EXPECT_EQ(json["pause"]["layer"], 0);
  EXPECT_EQ(json["pause"]["after_line"], 11);
  EXPECT_EQ(json["bonding"]["layer"], 1);
  EXPECT_DOUBLE_EQ(json["bonding"]["flow"].get<double>(), 2.2);
  EXPECT_DOUBLE_EQ(json["e_added_mm"].get<double>(), 1.8);
  EXPECT_EQ(json["bonding"]["features"]["FILL"]["moves"], 2);
  EXPECT_EQ(json["bonding"]["features"]["WALL-OUTER"]["scaled"], false);
  EXPECT_EQ(json["rebase_after_line"], 21);
}

}  // namespace
}  // namespace zipfab::printer

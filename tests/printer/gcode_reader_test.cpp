#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "printer/gcode_reader.hpp"
#include "printer/gcode_stats.hpp"

namespace zipfab::printer {
namespace {

std::vector<GcodeMove> moves_of(GcodeReader& reader, const std::string& text) {
  std::vector<GcodeMove> moves;
  std::istringstream in(text);
  reader.read(in, [&](const GcodeMove& move) { moves.push_back(move); });
  return moves;
}

TEST(GcodeReader, ClassifiesMoves) {
  GcodeReader reader;
  auto moves = moves_of(reader,
                        "G90\nM82\nG92 E0\n"
                        "G0 X10 Y10 F9000\n"       // travel
                        "G1 X20 Y10 E0.5 F1500\n"  // extrusion
                        "G1 E0 F2100\n"            // retraction (absolute E: 0.5 -> 0)
                        "G1 Z1\n"                  // travel (Z only)
                        "G1 E0.5\n"                // unretraction
                        "G1 X22 E0.3\n"            // wipe
                        "G10\nG11\n"               // firmware retraction
                        "G1 F1200\n");             // feed only: not a move
  ASSERT_EQ(moves.size(), 8u);
  EXPECT_EQ(moves[0].kind, MoveKind::travel);
  EXPECT_DOUBLE_EQ(moves[0].length, std::hypot(10.0, 10.0));
  EXPECT_EQ(moves[1].kind, MoveKind::extrusion);
  EXPECT_DOUBLE_EQ(moves[1].delta_e, 0.5);
  EXPECT_DOUBLE_EQ(moves[1].feed_mm_min, 1500);
  EXPECT_EQ(moves[1].line, 5u);
  EXPECT_EQ(moves[2].kind, MoveKind::retraction);
  EXPECT_DOUBLE_EQ(moves[2].delta_e, -0.5);
  EXPECT_EQ(moves[3].kind, MoveKind::travel);
  EXPECT_DOUBLE_EQ(moves[3].to.z, 1);
  EXPECT_EQ(moves[4].kind, MoveKind::unretraction);
  EXPECT_EQ(moves[5].kind, MoveKind::wipe);
  EXPECT_EQ(moves[6].kind, MoveKind::retraction);
  EXPECT_TRUE(moves[6].firmware_retraction);
  EXPECT_EQ(moves[7].kind, MoveKind::unretraction);
  EXPECT_DOUBLE_EQ(reader.feed_mm_min(), 1200);
}

TEST(GcodeReader, ModesAndG92) {
  GcodeReader reader;
  auto moves = moves_of(reader,
                        "G92 X5 Y5 Z0 E10\n"
                        "M83\nG1 X6 E0.1\nG1 X7 E0.1\n"
                        "M82\nG1 X8 E10.3\n"
                        "G91\nG1 X1 Y1 E0.05\nG90\n"  // G91 makes E relative too
                        "G92 E0\nG1 X10 E0.2\n"
                        "G92\n");  // no axes: everything zero
  ASSERT_EQ(moves.size(), 5u);
  EXPECT_DOUBLE_EQ(moves[0].from.x, 5);
  EXPECT_NEAR(moves[0].delta_e, 0.1, 1e-12);
  EXPECT_NEAR(moves[1].delta_e, 0.1, 1e-12);
  EXPECT_NEAR(moves[2].delta_e, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(moves[3].to.x, 9);
  EXPECT_DOUBLE_EQ(moves[3].to.y, 6);
  EXPECT_NEAR(moves[3].delta_e, 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(moves[4].from.x, 9);
  EXPECT_NEAR(moves[4].delta_e, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(reader.position().x, 0);
  EXPECT_DOUBLE_EQ(reader.e(), 0);
}

TEST(GcodeReader, ArcsCountTheirLength) {
  GcodeReader reader;
  auto moves = moves_of(reader,
                        "G0 X10 Y0\nG3 X0 Y10 I-10 J0 E1\n"  // quarter circle, counter-clockwise
                        "G0 X10 Y0\nG2 X0 Y10 I-10 J0 E1\n"  // three quarters, clockwise
                        "G0 X10 Y0\nG3 X0 Y10 R10 E1\n"      // quarter by radius
                        "G0 X10 Y0\nG2 X10 Y0 I-10 J0\n");   // full circle
  ASSERT_EQ(moves.size(), 8u);
  EXPECT_TRUE(moves[1].arc);
  EXPECT_NEAR(moves[1].length, 5 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(moves[3].length, 15 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(moves[5].length, 5 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(moves[7].length, 20 * std::numbers::pi, 1e-9);
  EXPECT_EQ(moves[1].kind, MoveKind::extrusion);
}

TEST(GcodeReader, LineNumbersChecksumsCaseAndPackedWords) {
  GcodeReader reader;
  auto moves = moves_of(reader, "N12 G1 X5 Y3 E0.2*71\ng1 x6y4e0.3\nG01 X7 Y5 E+0.4 ; note\n");
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_DOUBLE_EQ(moves[0].to.x, 5);
  EXPECT_DOUBLE_EQ(moves[1].to.y, 4);
  EXPECT_DOUBLE_EQ(moves[1].delta_e, 0.1);
  EXPECT_NEAR(moves[2].delta_e, 0.1, 1e-12);
  EXPECT_EQ(reader.command().name, "G1");
  EXPECT_EQ(reader.comment(), "note");
}

TEST(GcodeReader, CommandsWithTextAndKlipperCommands) {
  GcodeReader reader;
  reader.read_line("M117 X marks the spot");
  EXPECT_EQ(reader.command().name, "M117");
  EXPECT_EQ(reader.command().rest, "X marks the spot");
  EXPECT_FALSE(reader.command().has('X'));
  reader.read_line("SET_PRINT_STATS_INFO CURRENT_LAYER=3");
  EXPECT_EQ(reader.command().name, "SET_PRINT_STATS_INFO");
  EXPECT_EQ(reader.command().rest, "CURRENT_LAYER=3");
  reader.read_line("M104 S215 T0");
  EXPECT_DOUBLE_EQ(reader.command().get('S'), 215);
  EXPECT_DOUBLE_EQ(reader.command().get('T'), 0);
  reader.read_line("G28 X");
  EXPECT_TRUE(reader.command().has('X'));
}

TEST(GcodeReader, MalformedMoveNamesTheLine) {
  GcodeReader reader;
  reader.read_line("G1 X1");
  try {
    reader.read_line("G1 Xabc Y2");
    FAIL() << "no error";
  } catch (const GcodeError& error) {
    EXPECT_EQ(error.line(), 2u);
    EXPECT_NE(std::string(error.what()).find("line 2"), std::string::npos);
  }
}

TEST(GcodeCommand, ParseIsTheOneTokenizerAndNeverThrows) {
  auto c = GcodeCommand::parse("N12 g01x5.5Y-3 e.2 F1800*71 ; comment");
  EXPECT_EQ(c.name, "G1");
  EXPECT_DOUBLE_EQ(c.get('X'), 5.5);
  EXPECT_DOUBLE_EQ(c.get('Y'), -3);
  EXPECT_DOUBLE_EQ(c.get('E'), 0.2);
  EXPECT_DOUBLE_EQ(c.get('F'), 1800);
  EXPECT_FALSE(c.malformed());
  // A bare letter is a flag: there (G28 X), 0, but not a value (M104 S sets nothing).
  c = GcodeCommand::parse("M104 S T0");
  EXPECT_TRUE(c.has('S'));
  EXPECT_FALSE(c.has_value('S'));
  EXPECT_TRUE(c.has_value('T'));
  // A malformed number in a move: skipped, and said, where GcodeReader throws.
  c = GcodeCommand::parse("G1 X5 Yfoo E1");
  EXPECT_TRUE(c.malformed());
  EXPECT_DOUBLE_EQ(c.get('X'), 5);
  EXPECT_DOUBLE_EQ(c.get('E'), 1);
  EXPECT_FALSE(c.has('Y'));
  EXPECT_EQ(GcodeCommand::parse("SET_IDLE_TIMEOUT TIMEOUT=600").name, "SET_IDLE_TIMEOUT");
  EXPECT_EQ(GcodeCommand::parse("M117 G1 X5 done").rest, "G1 X5 done");
  EXPECT_EQ(GcodeCommand::parse("; only a comment").name, "");
  EXPECT_EQ(GcodeCommand::parse("@pause mesh layer=2").name, "");
  EXPECT_EQ(GcodeCommand::parse("").name, "");
}

TEST(GcodeReader, HostLinesAreRecordedNotExecuted) {
  GcodeReader reader;
  moves_of(reader, ";LAYER:0\nG1 X1 Y1 E1\n;LAYER:1\n@pause mesh layer=1 z=0.600\nG1 X2 Y2 E2\n");
  ASSERT_EQ(reader.host_lines().size(), 1u);
  EXPECT_EQ(reader.host_lines()[0].line, 4u);
  EXPECT_EQ(reader.host_lines()[0].text, "pause mesh layer=1 z=0.600");
  EXPECT_EQ(reader.host_lines()[0].layer, 1);
  EXPECT_EQ(reader.command_count(), 2u);
}

// A hand-written snippet in the style of CuraEngine 5.
const char* cura_snippet =
    ";FLAVOR:Marlin\n"
    ";Generated with Cura_SteamEngine 5.0.0\n"
    "M140 S60\n"
    "M190 S60\n"
    "M109 S200\n"
    "M82 ;absolute extrusion mode\n"
    "G28 ;Home\n"
    "G92 E0\n"
    "G1 Z2.0 F3000\n"
    "G1 X0.1 Y20 Z0.3 F5000.0\n"
    "G1 X0.1 Y200.0 Z0.3 F1500.0 E15\n"
    "G92 E0\n"
    "G1 F2700 E-5\n"
    ";LAYER_COUNT:2\n"
    ";LAYER:0\n"
    "M107\n"
    "G0 F6000 X10 Y10 Z0.3\n"
    ";TYPE:WALL-OUTER\n"
    "G1 F2700 E0\n"
    "G1 F1200 X20 Y10 E0.49890\n"
    "G1 X20 Y20 E0.99780\n"
    ";TYPE:FILL\n"
    "G1 X10 Y20 E1.49670\n"
    "G1 F2700 E-3.50330\n"
    "G0 F6000 X30 Y30\n"
    "G1 F2700 E1.49670\n"
    ";LAYER:1\n"
    "M106 S255\n"
    "G0 X10 Y10 Z0.6\n"
    ";TYPE:WALL-OUTER\n"
    "G1 F1200 X20 Y10 E1.99560\n"
    "M107\n";

TEST(GcodeStats, CuraSnippet) {
  std::istringstream in(cura_snippet);
  const auto stats = compute_gcode_stats(in);
  EXPECT_EQ(stats.layer_count(), 2);
  ASSERT_EQ(stats.layers.size(), 3u);  // the start (prime line) and two layers
  const auto& start = stats.layers[0];
  EXPECT_EQ(start.index, -1);
  EXPECT_DOUBLE_EQ(start.features.at("unknown").filament_mm, 15);
  EXPECT_DOUBLE_EQ(start.features.at("unknown").path_mm, 180);
  EXPECT_EQ(start.retractions, 1u);
  const auto* layer0 = stats.layer(0);
  ASSERT_NE(layer0, nullptr);
  EXPECT_DOUBLE_EQ(*layer0->z, 0.3);  // no ;Z: from Cura: the first extrusion's Z
  EXPECT_NEAR(layer0->features.at("WALL-OUTER").filament_mm, 0.9978, 1e-12);
  EXPECT_DOUBLE_EQ(layer0->features.at("WALL-OUTER").path_mm, 20);
  EXPECT_NEAR(layer0->features.at("WALL-OUTER").e_per_mm(), 0.04989, 1e-12);
  EXPECT_NEAR(layer0->features.at("FILL").filament_mm, 0.4989, 1e-12);
  EXPECT_EQ(layer0->retractions, 1u);
  EXPECT_NEAR(layer0->travel_mm, std::hypot(9.9, 190.0) + std::hypot(20.0, 10.0), 1e-9);
  const auto* layer1 = stats.layer(1);
  ASSERT_NE(layer1, nullptr);
  EXPECT_DOUBLE_EQ(*layer1->z, 0.6);
  EXPECT_NEAR(stats.filament_mm, 15 + 0.9978 + 0.4989 + 0.4989, 1e-9);
  EXPECT_NEAR(stats.features.at("WALL-OUTER").filament_mm, 0.9978 + 0.4989, 1e-9);
  EXPECT_EQ(stats.retractions, 2u);
}

// A hand-written snippet in the style of PrusaSlicer 2.5 (relative E, wipe on retraction).
const char* prusa_snippet =
    "; generated by PrusaSlicer 2.5.0\n"
    "G21 ; set units to millimeters\n"
    "G90 ; use absolute coordinates\n"
    "M83 ; use relative distances for extrusion\n"
    "G28 W\n"
    "G92 E0\n"
    ";LAYER_CHANGE\n"
    ";Z:0.2\n"
    ";HEIGHT:0.2\n"
    "G92 E0.0\n"
    "G1 E-.8 F2100\n"
    "G1 Z.2 F720\n"
    "G1 X10 Y10 F9000\n"
    "G1 E.8 F2100\n"
    ";TYPE:External perimeter\n"
    ";WIDTH:0.45\n"
    "G1 F1200\n"
    "G1 X20 Y10 E.4\n"
    "G1 X20 Y20 E.4\n"
    ";TYPE:Solid infill\n"
    "G1 X10 Y20 E.5\n"
    ";WIPE_START\n"
    "G1 X12 Y20 E-.3 F8640\n"
    ";WIPE_END\n"
    "G1 E-.5 F2100\n"
    "G1 X30 Y30 F9000\n"
    "G1 E.8 F2100\n"
    ";LAYER_CHANGE\n"
    ";Z:0.4\n"
    ";HEIGHT:0.2\n"
    "G1 Z.4 F720\n"
    "G1 X10 Y10 F9000\n"
    ";TYPE:External perimeter\n"
    "G1 X20 Y10 E.4\n"
    "M107\n";

TEST(GcodeStats, PrusaSlicerSnippet) {
  std::istringstream in(prusa_snippet);
  const auto stats = compute_gcode_stats(in);
  EXPECT_EQ(stats.layer_count(), 2);
  const auto* layer0 = stats.layer(0);
  ASSERT_NE(layer0, nullptr);
  EXPECT_DOUBLE_EQ(*layer0->z, 0.2);
  EXPECT_DOUBLE_EQ(layer0->features.at("External perimeter").filament_mm, 0.8);
  EXPECT_DOUBLE_EQ(layer0->features.at("External perimeter").path_mm, 20);
  EXPECT_DOUBLE_EQ(layer0->features.at("Solid infill").filament_mm, 0.5);
  EXPECT_EQ(layer0->retractions, 2u);  // the first, and the wipe with its retraction
  EXPECT_NEAR(layer0->travel_mm, 0.2 + std::hypot(10.0, 10.0) + 2 + std::hypot(18.0, 10.0), 1e-9);
  const auto* layer1 = stats.layer(1);
  ASSERT_NE(layer1, nullptr);
  EXPECT_DOUBLE_EQ(*layer1->z, 0.4);
  EXPECT_DOUBLE_EQ(layer1->features.at("External perimeter").e_per_mm(), 0.04);
  EXPECT_NEAR(stats.filament_mm, 1.7, 1e-12);
}

TEST(GcodeStats, JsonShape) {
  std::istringstream in(
      std::string(";LAYER:0\n;Z:0.3\n;REGION:lower\n;TYPE:skin\nG1 X0 Y0 F600\n"
                  "G1 X10 Y0 E0.5\n@pause mesh layer=0 z=0.300\n;LAYER:1\n;Z:0.6\n"
                  ";REGION:placeholder\n"));
  const auto json = compute_gcode_stats(in).to_json();
  EXPECT_EQ(json["layer_count"], 2);
  EXPECT_EQ(json["layers"][0]["z"], 0.3);
  EXPECT_EQ(json["layers"][0]["region"], "lower");
  EXPECT_EQ(json["layers"][0]["features"]["skin"]["filament_mm"], 0.5);
  EXPECT_EQ(json["layers"][0]["features"]["skin"]["path_mm"], 10);
  EXPECT_EQ(json["layers"][0]["features"]["skin"]["e_per_mm"], 0.05);
  EXPECT_EQ(json["layers"][1]["z"], 0.6);
  EXPECT_EQ(json["layers"][1]["region"], "placeholder");
  EXPECT_TRUE(json["layers"][1]["features"].empty());
  EXPECT_EQ(json["host_commands"][0]["line"], 7);
  EXPECT_EQ(json["host_commands"][0]["text"], "pause mesh layer=0 z=0.300");
  EXPECT_EQ(json["totals"]["filament_mm"], 0.5);
  EXPECT_EQ(json["bounding_box"]["max"][0], 10);
}

TEST(GcodeStats, BinaryInputIsAnError) {
  std::istringstream in(
      std::string("G1 X1\n\x7f"
                  "ELF\0\0\1",
                  12));
  EXPECT_THROW(compute_gcode_stats(in), GcodeError);
}

}  // namespace
}  // namespace zipfab::printer

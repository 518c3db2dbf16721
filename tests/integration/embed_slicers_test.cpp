// `zipfab embed` on real PrusaSlicer and CuraEngine output (both E modes), read back through
// GcodeReader and GcodeStats: the pause, the bonding flow, every other layer untouched, the gap.
#include <gtest/gtest.h>

#include <fstream>

#include "printer/gcode_reader.hpp"
#include "tests/integration/embed_test_support.hpp"

using namespace zipfab::test;
namespace fs = std::filesystem;

namespace {

// fiberglass-screen-0.3: 0.3 mm thick, bond factor 1.10; the anchors print 0.3 mm layers.
constexpr double thickness = 0.3;
constexpr double bonding_flow = (1 + thickness / 0.3) * 1.10;

class EmbedSlicers : public ::testing::TestWithParam<SliceCase> {};

std::size_t count_lines_starting(const fs::path& file, const std::string& prefix) {
  std::ifstream in(file);
  std::string line;
  std::size_t count = 0;
  while (std::getline(in, line))
    if (line.starts_with(prefix)) ++count;
  return count;
}

// The first extrusion move of a layer, as GcodeReader numbers layers.
std::size_t first_extrusion_line(const fs::path& gcode, int layer) {
  std::ifstream in(gcode);
  zipfab::printer::GcodeReader reader;
  std::string line;
  while (std::getline(in, line)) {
    const auto* move = reader.read_line(line);
    if (move != nullptr && move->kind == zipfab::printer::MoveKind::extrusion &&
        move->layer == layer)
      return move->line;
  }
  return 0;
}

TEST_P(EmbedSlicers, InsertedGapOnAPlainPart) {
  ZIPFAB_REQUIRE_REFERENCE_SLICERS();
  const SliceCase c = GetParam();
  const auto dir = fresh_dir("embed-insert-" + case_name(c));
  const auto source = slice_with(c, embed_data_dir() / "box-20x10x3.stl", dir, "box");
  const auto run = run_embed(source, dir / "box-mesh.gcode",
                             "--mesh fiberglass-screen-0.3 --after-layer 2 --insert-gap");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const auto& report = run.report;
  EXPECT_EQ(report["source"]["slicer"],
            c.slicer == RefSlicer::prusaslicer ? "PrusaSlicer" : "Cura");
  EXPECT_EQ(report["source"]["relative_e"], c.relative_e);
  EXPECT_EQ(report["source"]["z_move_before_marker"], c.slicer == RefSlicer::cura);
  EXPECT_EQ(report["pause"]["layer"], 2);
  EXPECT_DOUBLE_EQ(report["pause"]["z"].get<double>(), 0.9);
  EXPECT_EQ(report["bonding"]["layer"], 3);
  EXPECT_DOUBLE_EQ(report["bonding"]["z"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(report["bonding"]["layer_height"].get<double>(), 0.3);
  EXPECT_NEAR(report["bonding"]["flow"].get<double>(), bonding_flow, 1e-4);
  EXPECT_EQ(report["gap"]["inserted"], true);
  EXPECT_TRUE(report["warnings"].empty()) << report["warnings"].dump();
  // Absolute E: re-based with G92 after the bonding layer's last E move.
  EXPECT_EQ(report.contains("rebase_after_line"), !c.relative_e);

  const auto in = stats_of(source);
  const auto out = stats_of(run.output);
  expect_embedded(in, out, report["e_added_mm"].get<double>(),
                  {2, 3, bonding_flow, thickness, kept_types(c.slicer)});
  expect_pause_after(run.output, 2, 3, 0.9, true);
}

TEST_P(EmbedSlicers, GapInTheModel) {
  ZIPFAB_REQUIRE_REFERENCE_SLICERS();
  const SliceCase c = GetParam();
  const auto dir = fresh_dir("embed-gap-" + case_name(c));
  const auto source = slice_with(c, embed_data_dir() / "gap-box-20x10x3.stl", dir, "gap-box");
  const auto run =
      run_embed(source, dir / "gap-box-mesh.gcode", "--mesh fiberglass-screen-0.3 --at-z 0.9");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const auto& report = run.report;
  // Both slicers leave the empty layer out: Cura skips ;LAYER:3, PrusaSlicer's next
  // ;LAYER_CHANGE is at Z 1.5 (with ;HEIGHT:0.6).
  const int bonding_layer = c.slicer == RefSlicer::cura ? 4 : 3;
  EXPECT_EQ(report["pause"]["layer"], 2);
  EXPECT_EQ(report["bonding"]["layer"], bonding_layer);
  EXPECT_DOUBLE_EQ(report["bonding"]["z"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(report["bonding"]["layer_height"].get<double>(), 0.3);
  EXPECT_NEAR(report["bonding"]["flow"].get<double>(), bonding_flow, 1e-4);
  EXPECT_EQ(report["gap"]["inserted"], false);
  EXPECT_DOUBLE_EQ(report["gap"]["mm"].get<double>(), 0.3);
  EXPECT_EQ(report["gap"]["z_lifted_lines"], 0);
  if (c.slicer == RefSlicer::prusaslicer) {
    // PrusaSlicer prints the layer above the gap as a bridge: said so in the report.
    ASSERT_EQ(report["warnings"].size(), 1U) << report["warnings"].dump();
    EXPECT_NE(report["warnings"][0].get<std::string>().find("is printed as a bridge"),
              std::string::npos);
    EXPECT_EQ(report["bonding"]["features"]["Overhang perimeter"]["scaled"], false);
    EXPECT_EQ(report["bonding"]["features"]["Bridge infill"]["scaled"], true);
  } else {
    EXPECT_TRUE(report["warnings"].empty()) << report["warnings"].dump();
  }

  const auto in = stats_of(source);
  const auto out = stats_of(run.output);
  expect_embedded(in, out, report["e_added_mm"].get<double>(),
                  {2, bonding_layer, bonding_flow, 0, kept_types(c.slicer)});
  expect_pause_after(run.output, 2, bonding_layer, 0.9, true);
}

TEST_P(EmbedSlicers, PlainPartWithoutInsertGapIsRefused) {
  ZIPFAB_REQUIRE_REFERENCE_SLICERS();
  const SliceCase c = GetParam();
  const auto dir = fresh_dir("embed-refuse-" + case_name(c));
  const auto source = slice_with(c, embed_data_dir() / "box-20x10x3.stl", dir, "box");
  const auto output = dir / "box-mesh.gcode";
  const auto run = run_embed(source, output, "--mesh fiberglass-screen-0.3 --after-layer 2");
  EXPECT_EQ(run.result.exit_code, 2);
  EXPECT_TRUE(run.result.out.empty()) << run.result.out;
  const std::string expected = "zipfab: " + source.string() + ": layer 3 (line " +
                               std::to_string(first_extrusion_line(source, 3)) +
                               ", Z 1.2) extrudes in the mesh's space above layer 2 (Z 0.9–1.2): "
                               "the model has no 0.3 mm gap there; use --insert-gap to make one, "
                               "or choose the layer below the gap\n";
  EXPECT_EQ(run.result.err, expected);
  EXPECT_FALSE(fs::exists(output));
}

TEST_P(EmbedSlicers, LayerPastTheEndIsRefused) {
  ZIPFAB_REQUIRE_REFERENCE_SLICERS();
  const SliceCase c = GetParam();
  const auto dir = fresh_dir("embed-past-" + case_name(c));
  const auto source = slice_with(c, embed_data_dir() / "box-20x10x3.stl", dir, "box");
  const auto output = dir / "box-mesh.gcode";
  const auto run =
      run_embed(source, output, "--mesh fiberglass-screen-0.3 --after-layer 10 --insert-gap");
  EXPECT_EQ(run.result.exit_code, 2);
  EXPECT_EQ(run.result.err, "zipfab: " + source.string() +
                                ": layer 10 is past the end: the file's layers are 0–9\n");
  EXPECT_FALSE(fs::exists(output));
  const auto last = run_embed(source, output, "--mesh fiberglass-screen-0.3 --at-z 3 --insert-gap");
  EXPECT_EQ(last.result.exit_code, 2);
  EXPECT_EQ(last.result.err, "zipfab: " + source.string() +
                                 ": layer 9 (Z 3) is the last printed layer: nothing is printed "
                                 "above the mesh\n");
  EXPECT_FALSE(fs::exists(output));
}

INSTANTIATE_TEST_SUITE_P(BothEModes, EmbedSlicers,
                         ::testing::Values(SliceCase{RefSlicer::prusaslicer, false, false},
                                           SliceCase{RefSlicer::prusaslicer, true, false},
                                           SliceCase{RefSlicer::cura, false, false},
                                           SliceCase{RefSlicer::cura, true, false}),
                         [](const auto& test_info) { return case_name(test_info.param); });

// Printing from the printer's own storage: the full firmware sequence, with G10/G11 retraction.
TEST_P(EmbedSlicers, FirmwarePauseSequence) {
  ZIPFAB_REQUIRE_REFERENCE_SLICERS();
  SliceCase c = GetParam();
  c.firmware_retraction = c.relative_e;  // G10/G11 in the relative files, E moves in the others
  const auto dir = fresh_dir("embed-m600-" + case_name(c));
  const auto source = slice_with(c, embed_data_dir() / "box-20x10x3.stl", dir, "box");
  const auto run = run_embed(source, dir / "box-mesh.gcode",
                             "--mesh fiberglass-screen-0.3 --after-layer 4 --insert-gap "
                             "--printer generic-marlin --pause-mode m600");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  EXPECT_EQ(run.report["source"]["firmware_retraction"], c.firmware_retraction);
  EXPECT_EQ(run.report["pause"]["mode"], "m600");
  EXPECT_EQ(count_lines_starting(run.output, "M600"), 1U);
  EXPECT_EQ(count_lines_starting(run.output, "G10"), count_lines_starting(source, "G10"));
  EXPECT_EQ(count_lines_starting(run.output, "G11"), count_lines_starting(source, "G11"));
  const auto in = stats_of(source);
  const auto out = stats_of(run.output);
  expect_embedded(in, out, run.report["e_added_mm"].get<double>(),
                  {4, 5, bonding_flow, thickness, kept_types(c.slicer)});
  expect_pause_after(run.output, 4, 5, 1.5, false);
}

}  // namespace

// zipfab's own G-code, sliced without a mesh, then embedded.
TEST(EmbedZipfabSource, SlicedWithoutMeshThenEmbedded) {
  const auto dir = fresh_dir("embed-zipfab-source");
  const auto slice = run_zipfab("slice " + (embed_data_dir() / "box-20x10x3.stl").string() +
                                " --printer generic-marlin --material pla -q -o " + dir.string());
  ASSERT_EQ(slice.exit_code, 0) << slice.err;
  const auto source = dir / "box-20x10x3.gcode";
  const auto run = run_embed(source, dir / "box-mesh.gcode",
                             "--mesh fiberglass-screen-0.3 --after-layer 2 --insert-gap");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  EXPECT_EQ(run.report["source"]["slicer"], "zipfab");
  const auto in = stats_of(source);
  const auto out = stats_of(run.output);
  const double height = run.report["bonding"]["layer_height"].get<double>();
  const double flow = (1 + thickness / height) * 1.10;
  EXPECT_NEAR(run.report["bonding"]["flow"].get<double>(), flow, 1e-4);
  expect_embedded(in, out, run.report["e_added_mm"].get<double>(),
                  {2, 3, flow, thickness, {"outer_wall"}});
  expect_pause_after(run.output, 2, 3, *in.layer(2)->z, true);
}

// SlicerPause: the M601 of PrusaSlicer's "Add pause print" and a custom ";ZIPFAB_MESH" found at
// the layer they stand in, and taken out of the file without touching another line.
#include "printer/slicer_pause.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace zipfab::printer {
namespace {

// Three layers of 0.3 mm as PrusaSlicer writes them, with `pause` at the start of the third.
std::string three_layers(const std::string& pause) {
  std::string out = "M601\n;LAYER_CHANGE\n;Z:0.3\nG1 Z0.3\nG1 X10 Y0 E1\n";
  out += ";LAYER_CHANGE\n;Z:0.6\nG1 Z0.6\nG1 X0 Y0 E2\n";
  out += ";LAYER_CHANGE\n;Z:0.9\nG1 Z0.9 F9000\n" + pause + "G1 X10 Y0 E3\n";
  return out;
}

TEST(SlicerPause, FindsTheFirstPauseAfterPrintingAndTheLayerBelowIt) {
  for (const std::string pause : {";PAUSE_PRINT\nM117 Lay the mesh\nM601\n", "; ZIPFAB_MESH\n",
                                  ";ZIPFAB_MESH lay the screen\n", "N12 M601*80\n"}) {
    SCOPED_TRACE(pause);
    std::istringstream in(three_layers(pause));
    const auto mark = SlicerPause::find(in);
    ASSERT_TRUE(mark);
    EXPECT_DOUBLE_EQ(mark->layer_z_mm, 0.6);
    EXPECT_EQ(mark->what, pause.find("M601") != std::string::npos ? "M601" : ";ZIPFAB_MESH");
    // The M601 before the first layer is not it.
    EXPECT_GT(mark->line, 12u);
  }
  std::istringstream none(three_layers("M600\n"));
  EXPECT_FALSE(SlicerPause::find(none));
}

TEST(SlicerPause, StripsOnlyThatLineAndKeepsLineEnds) {
  const std::string text = three_layers("M117 Lay\r\nM601\r\n");
  std::istringstream scan(text);
  const auto mark = SlicerPause::find(scan);
  ASSERT_TRUE(mark);
  std::istringstream in(text);
  std::ostringstream out;
  SlicerPause::strip(in, out, *mark);
  std::string expected = text;
  expected.replace(expected.find("M601\r"), 5, "; M601 ; zipfab's mesh pause replaces it\r");
  EXPECT_EQ(out.str(), expected);
  EXPECT_EQ(out.str().substr(0, 5), "M601\n") << "the pause before printing stays";
}

}  // namespace
}  // namespace zipfab::printer

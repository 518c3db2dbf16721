// scaffold.svg: three views of every rod and connector, rods coloured by stress against yield.
#include "geometry/wire_scaffold/scaffold_svg.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "geometry/wire_scaffold/refinement_loop.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using namespace test;

TEST(ScaffoldSvg, StressColoursRunFromBlueToRedAndPastYieldIsDark) {
  EXPECT_EQ(ScaffoldSvg::stress_colour(0), "#2850c8");
  EXPECT_EQ(ScaffoldSvg::stress_colour(1), "#d21e1e");
  EXPECT_EQ(ScaffoldSvg::stress_colour(0.5), "#5abe5a");
  EXPECT_EQ(ScaffoldSvg::stress_colour(1.01), "#5a0010");
  EXPECT_EQ(ScaffoldSvg::stress_colour(-3), "#2850c8");
}

TEST(ScaffoldSvg, ThreeViewsOfEveryRodConnectorSupportAndLoad) {
  const FrameModel model = cube(150, {0, 0, -400});
  const FrameSolution solution = FrameSolver::solve(model, "cube.yaml");
  const std::string svg = ScaffoldSvg::render("cube", model, solution, 250);
  EXPECT_EQ(occurrences(svg, "<title>rod "), 3 * model.rods.size());
  EXPECT_EQ(occurrences(svg, "<circle "), 3 * model.nodes_mm.size());
  EXPECT_EQ(occurrences(svg, " l-7,12 h14 z"), 3 * model.supports.size());  // the support triangles
  // Downward loads: seen in the front and side views, end-on from the top.
  EXPECT_EQ(occurrences(svg, "marker-end=\"url(#arrow)\""), 2 * model.loads.size());
  EXPECT_NE(svg.find("8 connectors, 18 rods of 3.175 mm"), std::string::npos);
  EXPECT_EQ(svg.rfind("</svg>\n"), svg.size() - 7);
  // Each rod's colour is its own stress's.
  for (std::size_t r = 0; r < model.rods.size(); ++r)
    EXPECT_NE(svg.find("stroke=\"" + ScaffoldSvg::stress_colour(solution.rod_stress_MPa[r] / 250) +
                       "\" stroke-width=\"3\" stroke-linecap=\"round\"><title>rod " +
                       std::to_string(r) + ":"),
              std::string::npos)
        << "rod " << r;
  // For a look: build/tests/scaffold-cube.svg.
  std::ofstream(std::filesystem::path(ZIPFAB_BINARY_DIR) / "tests" / "scaffold-cube.svg") << svg;
}

TEST(ScaffoldSvg, AnOverstressedRodIsDrawnDarkRed) {
  const FrameModel model = square_portal(300, 30);
  const FrameSolution solution = FrameSolver::solve(model, "portal.yaml");
  const std::string svg = ScaffoldSvg::render("portal", model, solution, 250);
  EXPECT_NE(svg.find("stroke=\"#5a0010\""), std::string::npos);
  std::ofstream(std::filesystem::path(ZIPFAB_BINARY_DIR) / "tests" / "scaffold-portal.svg") << svg;
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold

// cutlist.csv: one row per rod, read back as CSV; each cut is the centre distance less both
// connectors' stop radii (spec 001 §6 check 3, ± 0.1 mm), every diameter the scaffold's.
#include "geometry/wire_scaffold/cut_list.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "geometry/vec3_ops.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using namespace test;

TEST(CutList, OneRowPerRodCutToTheStops) {
  const FrameModel model = cube(150, {0, 0, -10});
  const auto specs = connector_specs(model);
  const auto rows = csv_rows(CutList::of(model, specs, "cube.yaml").render());
  ASSERT_EQ(rows.size(), model.rods.size() + 1);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"rod", "node_a", "node_b", "centre_to_centre_mm",
                                               "cut_mm", "diameter_mm", "bends"}));
  for (std::size_t rod = 0; rod < model.rods.size(); ++rod) {
    const auto& row = rows[rod + 1];
    ASSERT_EQ(row.size(), 7u);
    const auto [a, b] = model.rods[rod];
    EXPECT_EQ(row[1], std::to_string(a));
    EXPECT_EQ(row[2], std::to_string(b));
    const double centre = norm(model.nodes_mm[static_cast<std::size_t>(b)] -
                               model.nodes_mm[static_cast<std::size_t>(a)]);
    EXPECT_NEAR(std::stod(row[3]), centre, 0.005);
    const double expected = centre - specs[static_cast<std::size_t>(a)].stop_radius_mm -
                            specs[static_cast<std::size_t>(b)].stop_radius_mm;
    EXPECT_NEAR(std::stod(row[4]), expected, 0.1) << "rod " << rod;
    EXPECT_GT(std::stod(row[4]), 0);
    EXPECT_EQ(row[5], "3.175");
    EXPECT_EQ(row[6], "0");
  }
  const auto lengths = CutList::cut_lengths_mm(model, specs, "cube.yaml");
  ASSERT_EQ(lengths.size(), model.rods.size());
  EXPECT_NEAR(lengths[0], 150 - specs[0].stop_radius_mm - specs[1].stop_radius_mm, 1e-9);
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold

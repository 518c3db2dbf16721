// The assembly order: a breadth-first spanning tree from the ground, every rod once, each tree
// rod bringing one new connector, the loop-closing rods last and flagged.
#include "geometry/wire_scaffold/assembly_order.hpp"

#include <gtest/gtest.h>

#include <set>

#include "core/input_error.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using namespace test;

TEST(AssemblyOrder, EveryRodOnceTheTreeFirstEachBringingANewConnector) {
  const FrameModel model = cube(150, {0, 0, -10});
  const AssemblyOrder order = assembly_order(model, "cube.yaml");
  ASSERT_EQ(order.moves.size(), model.rods.size());
  EXPECT_EQ(order.first_node, 0);
  // A connected graph: n - 1 tree rods, m - n + 1 loops.
  EXPECT_EQ(order.loop_rods(), model.rods.size() - model.nodes_mm.size() + 1);
  std::set<int> rods, placed{order.first_node};
  bool loops_started = false;
  for (const AssemblyMove& move : order.moves) {
    EXPECT_TRUE(rods.insert(move.rod).second) << "rod " << move.rod << " twice";
    const auto [a, b] = model.rods[static_cast<std::size_t>(move.rod)];
    EXPECT_TRUE((a == move.from_node && b == move.to_node) ||
                (b == move.from_node && a == move.to_node));
    EXPECT_TRUE(placed.contains(move.from_node)) << "rod " << move.rod;
    if (move.closes_loop) {
      loops_started = true;
      EXPECT_TRUE(placed.contains(move.to_node)) << "rod " << move.rod;
    } else {
      EXPECT_FALSE(loops_started) << "a tree rod after a loop rod";
      EXPECT_TRUE(placed.insert(move.to_node).second) << "connector " << move.to_node;
    }
  }
  EXPECT_EQ(placed.size(), model.nodes_mm.size());
  // The base first: the ground connectors (0..3) come before any above them.
  for (std::size_t m = 0; m < 3; ++m) EXPECT_LT(order.moves[m].to_node, 4) << "move " << m;
}

TEST(AssemblyOrder, LoopRodsGoLowestFirst) {
  const AssemblyOrder order = assembly_order(cube(150, {0, 0, -10}), "cube.yaml");
  int last_depth = -1;
  for (const AssemblyMove& move : order.moves) {
    if (!move.closes_loop) continue;
    EXPECT_GE(move.depth, last_depth);
    last_depth = move.depth;
  }
}

TEST(AssemblyOrder, AScaffoldInPiecesOrWithoutGroundIsRefused) {
  FrameModel pieces = cube(150, {0, 0, -10});
  pieces.nodes_mm.push_back({500, 0, 0});
  pieces.nodes_mm.push_back({600, 0, 0});
  pieces.rods.push_back({8, 9});
  try {
    assembly_order(pieces, "cube.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(),
                 "cube.yaml: node 8 is not connected to the ground (node 0) by any rod");
  }
  FrameModel floating = cube(150, {0, 0, -10});
  floating.supports.clear();
  EXPECT_THROW(assembly_order(floating, "cube.yaml"), InputError);
}

TEST(AssemblyOrder, StepsNameTheRodsCutLengthsAndFlagTheLoops) {
  const FrameModel model = cube(150, {0, 0, -10});
  const AssemblyOrder order = assembly_order(model, "cube.yaml");
  std::vector<double> cut_mm(model.rods.size(), 123.45);
  const std::string text = assembly_steps(order, model, cut_mm).render();
  EXPECT_EQ(occurrences(text, "**Closes a loop:**"), order.loop_rods());
  EXPECT_EQ(occurrences(text, "(cut to 123.5 mm)"), model.rods.size());
  EXPECT_NE(text.find("18 rods and 8 connectors"), std::string::npos) << text;
  EXPECT_EQ(text.rfind("# Assembly: the scaffold\n", 0), 0u) << text;
  EXPECT_EQ(occurrences(text, "!["), 0u);
  const std::string without = assembly_steps(order, model, {}).render();
  EXPECT_EQ(occurrences(without, "cut to"), 0u);
  // With the design's name and the drawing, shown once, with the first step.
  const std::string named =
      assembly_steps(order, model, cut_mm, "cube-150", "scaffold.svg").render();
  EXPECT_EQ(named.rfind("# Assembly: cube-150\n", 0), 0u) << named;
  EXPECT_EQ(occurrences(named, "](scaffold.svg)"), 1u);
  EXPECT_LT(named.find("](scaffold.svg)"), named.find("## Step 2"));
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold

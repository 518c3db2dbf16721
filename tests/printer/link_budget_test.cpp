// LinkBudget: each layer's line rate against the ping-pong link, exact figures.
#include "printer/link_budget.hpp"

#include <gtest/gtest.h>

namespace zipfab::printer {
namespace {

TEST(LinkBudget, PingPongCapacityIsTheWireTimeOfALineAndItsOkPlusTheReplyLatency) {
  // (30 + 11 + 3) bytes × 10 bits / 115200 = 3.819 ms, + 4 ms: 127.9 lines/s.
  EXPECT_NEAR(LinkBudget::ping_pong_lines_s(115200, 30, 4), 1 / (440.0 / 115200 + 0.004), 1e-9);
  EXPECT_NEAR(LinkBudget::ping_pong_lines_s(115200, 30, 0), 115200.0 / 440, 1e-9);
  EXPECT_NEAR(LinkBudget::ping_pong_lines_s(250000, 30, 0), 250000.0 / 440, 1e-9);
}

TEST(LinkBudget, TheBusiestLayerIsTheOneNeedingTheLargestShare) {
  const std::vector<LayerLoad> loads = {
      {0, 100, 3000, 10},   // 10 lines/s of 30 bytes
      {1, 600, 18000, 10},  // 60 lines/s
      {2, 400, 4000, 2},    // 200 lines/s of 10 bytes: more lines, shorter
      {3, 5, 100, 0.001},   // a Z move and nothing else: too short to count
      {4, 0, 0, 3},         // nothing sent
  };
  const LinkBudget budget(loads, 115200, 4);
  ASSERT_EQ(budget.layers().size(), 3u);
  const auto top = budget.busiest();
  ASSERT_TRUE(top);
  EXPECT_EQ(top->index, 2);
  EXPECT_DOUBLE_EQ(top->lines_per_s, 200);
  EXPECT_NEAR(top->ping_pong_lines_s, LinkBudget::ping_pong_lines_s(115200, 10, 4), 1e-9);
  // 200 of 1 / (240 / 115200 + 0.004) = 164.4 lines/s.
  EXPECT_NEAR(top->share(), 200 / LinkBudget::ping_pong_lines_s(115200, 10, 4), 1e-12);
  EXPECT_TRUE(budget.over_capacity());
}

TEST(LinkBudget, JsonAndTextNameTheLayerAndTheFigures) {
  const LinkBudget quiet({{7, 300, 9000, 10}}, 115200, 4);
  EXPECT_FALSE(quiet.over_capacity());
  EXPECT_EQ(quiet.warning(), "");
  const auto json = quiet.to_json();
  EXPECT_EQ(json.at("busiest_layer"), 7);
  EXPECT_DOUBLE_EQ(json.at("lines_per_s").get<double>(), 30);
  EXPECT_DOUBLE_EQ(json.at("ping_pong_lines_s").get<double>(), 127.9);
  EXPECT_DOUBLE_EQ(json.at("share").get<double>(), 0.235);
  EXPECT_EQ(quiet.summary_line(),
            "  link: the busiest layer, 7, needs 30 lines/s: 23 % of what 115200 baud carries one "
            "line at a time (128 lines/s with 4 ms replies)\n");
  const LinkBudget busy({{3, 2000, 60000, 10}}, 115200, 4);
  EXPECT_TRUE(busy.over_capacity());
  EXPECT_NE(busy.warning().find("1 layer(s) need more lines a second than 115200 baud"),
            std::string::npos);
  EXPECT_NE(busy.warning().find("layer 3: 200 of 128 lines/s"), std::string::npos);
  EXPECT_EQ(LinkBudget({}, 115200, 4).to_json().at("busiest_layer"), nullptr);
  EXPECT_EQ(LinkBudget({}, 115200, 4).summary_line(), "");
}

}  // namespace
}  // namespace zipfab::printer

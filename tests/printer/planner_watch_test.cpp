// PlannerWatch: the time the planner held at most one move, from the oks' P figures.
#include "printer/planner_watch.hpp"

#include <gtest/gtest.h>

namespace zipfab::printer {
namespace {

TEST(PlannerWatch, CountsTheTimeFromAShallowMoveOkToTheNextOk) {
  PlannerWatch watch;
  watch.on_ok(15, 0.0, false);   // M115 on an idle planner: 15 free is empty
  watch.on_ok(14, 1.0, true);    // a move: one planned
  watch.on_ok(13, 1.010, true);  // 10 ms with one move planned; now two
  watch.on_ok(10, 1.020, true);  // deep: not counted
  watch.on_ok(14, 1.030, true);  // drained to one again
  watch.on_ok(15, 1.034, true);  // 4 ms more; this move ended before its ok: empty
  watch.on_ok(12, 1.040, true);  // 6 ms more
  EXPECT_NEAR(watch.starved_s(), 0.010 + 0.004 + 0.006, 1e-12);
  EXPECT_EQ(watch.move_oks(), 6u);
  EXPECT_EQ(watch.starved_oks(), 3u);
  EXPECT_TRUE(watch.reported());
}

TEST(PlannerWatch, WaitsArePausesNotStarvationAndNonMovesOpenNothing) {
  PlannerWatch watch;
  watch.on_ok(15, 0.0, false);
  watch.on_ok(14, 1.0, true);
  watch.on_ok(15, 61.0, false);  // M109 took a minute: counts for max_interval_s at most
  EXPECT_DOUBLE_EQ(watch.starved_s(), PlannerWatch::max_interval_s);
  watch.on_ok(15, 62.0, false);  // a temperature query on an empty planner: nothing opened
  watch.on_ok(14, 63.0, true);
  watch.interrupt();  // a pause: the drain is on purpose
  watch.on_ok(15, 70.0, true);
  EXPECT_DOUBLE_EQ(watch.starved_s(), PlannerWatch::max_interval_s);
  EXPECT_EQ(watch.starved_oks(), 3u);
}

TEST(PlannerWatch, NoReportsNoFigures) {
  const PlannerWatch watch;
  EXPECT_FALSE(watch.reported());
  EXPECT_EQ(watch.starved_s(), 0);
  EXPECT_EQ(watch.move_oks(), 0u);
}

}  // namespace
}  // namespace zipfab::printer

// The planner-starved time (ADVANCED_OK's P, printer/planner_watch.hpp) on a paced link at
// time_scale 1, against the simulator's own count of the head standing still between moves:
// 1 mm segments at 30 mm/s keep the planner fed in ping-pong; at 200 mm/s (5 ms each) the link,
// 7.8 ms a line with 4 ms replies, cannot, and both counts say so.
#include <gtest/gtest.h>

#include <iostream>

#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

SimRun planner_run(const std::string& name, int feed_mm_min, int commands) {
  GcodeShape shape;
  shape.commands = commands;
  shape.layers = 2;
  shape.feed_mm_min = feed_mm_min;
  const auto gcode = make_gcode(test_dir("planner-" + name) / "part.gcode", shape);
  const auto sim = printer::sim::SimOptions::usb_board();
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.window = printer::WindowMode::ping_pong;
  return stream_to_sim(sim, settings, options, gcode);
}

TEST(StreamerPlanner, AFedPlannerIsNotStarved) {
  const auto run = planner_run("fed", 1800, 300);  // 33 ms a segment
  ASSERT_EQ(run.job.state, printer::JobState::done) << run.job.message;
  // Most of the 288 moves' oks are counted; one whose line a silence probe's ok (0.1 s here)
  // acknowledged first is not, and the sanitizer build is slow enough to send a few probes.
  EXPECT_GE(run.job.planner_move_oks, 250u);
  EXPECT_LT(run.job.planner_starved_s, 0.1);
  EXPECT_LE(run.job.planner_starved_oks, 3u);  // the first move of each layer after a Z move
  EXPECT_LT(run.stats.planner_gap_s, 0.05);
}

TEST(StreamerPlanner, SegmentsFasterThanTheLinkStarveThePlannerAndTheCountsAgree) {
  const auto run = planner_run("starved", 12000, 600);  // 5 ms a segment
  ASSERT_EQ(run.job.state, printer::JobState::done) << run.job.message;
  // About 600 lines at 7.8 ms: the planner holds one move nearly all the time.
  EXPECT_GT(run.job.planner_starved_oks, run.job.planner_move_oks / 2);
  EXPECT_GT(run.job.planner_starved_s, 2.0);
  // The head stands still about 2.8 ms of every 7.8: the streamer's figure (time with at most
  // one move planned) is the larger, and the simulator's is real.
  EXPECT_GT(run.stats.planner_gaps, 300);
  EXPECT_GT(run.stats.planner_gap_s, 0.5);
  EXPECT_GT(run.job.planner_starved_s, run.stats.planner_gap_s);
  std::cout << "starved " << run.job.planner_starved_s << " s (" << run.job.planner_starved_oks
            << " of " << run.job.planner_move_oks << " oks), the head still "
            << run.stats.planner_gap_s << " s in " << run.stats.planner_gaps << " gaps\n";
}

}  // namespace
}  // namespace zipfab::test

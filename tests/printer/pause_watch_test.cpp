// PauseWatch: what raises the attention of a parked printer, and which resumes it refuses.
#include "printer/pause_watch.hpp"

#include <gtest/gtest.h>

namespace zipfab::printer {
namespace {

PauseWatch::Expectations parked_expectations(bool stops_motors = false) {
  PauseWatch::Expectations expect;
  expect.bed_target_c = 60;
  expect.hotend_target_c = 190;
  expect.park_x = 0;
  expect.park_y = 200;
  expect.park_z = 20.9;
  expect.idle_timeout_s = 300;
  expect.idle_timeout_stops_motors = stops_motors;
  return expect;
}

TemperatureTracker reported(double bed_c, double bed_target_c, double hotend_target_c) {
  Temperatures report;
  report.heaters.push_back(HeaterReading{"T", 190, hotend_target_c});
  report.heaters.push_back(HeaterReading{"B", bed_c, bed_target_c});
  TemperatureTracker tracker;
  tracker.update(report);
  return tracker;
}

TEST(PauseWatch, HeldHeatersRaiseNothing) {
  PauseWatch watch;
  watch.begin(parked_expectations());
  EXPECT_FALSE(watch.check_temperatures(reported(59.5, 60, 190)));
  EXPECT_FALSE(watch.check_text("echo:busy: processing"));
  EXPECT_FALSE(watch.check_position(Position{0, 200, 20.9, 0}));
  EXPECT_FALSE(watch.attention());
  EXPECT_FALSE(watch.take_warning());
}

TEST(PauseWatch, ACoolingBedWithItsTargetIsAWarningOnce) {
  PauseWatch watch;
  watch.begin(parked_expectations());
  EXPECT_FALSE(watch.check_temperatures(reported(45, 60, 190)));
  auto warning = watch.take_warning();
  ASSERT_TRUE(warning);
  EXPECT_NE(warning->find("the part may come loose"), std::string::npos);
  EXPECT_FALSE(watch.check_temperatures(reported(44, 60, 190)));
  EXPECT_FALSE(watch.take_warning());
  EXPECT_FALSE(watch.attention());
}

TEST(PauseWatch, ATargetTheFirmwareDroppedNeedsAttentionAndRefusesAPlainResume) {
  PauseWatch watch;
  watch.begin(parked_expectations());
  EXPECT_TRUE(watch.check_temperatures(reported(58, 0, 0)));
  ASSERT_TRUE(watch.attention());
  const auto& attention = *watch.attention();
  EXPECT_TRUE(attention.heaters_off);
  EXPECT_FALSE(attention.position_lost);
  EXPECT_NE(attention.message.find("switched the bed and the hotend off (its idle timeout is 5 "
                                   "min 0 s)"),
            std::string::npos)
      << attention.message;
  EXPECT_NE(attention.message.find("--reheat"), std::string::npos);
  ASSERT_TRUE(attention.refusal(ResumeMode::normal));
  EXPECT_EQ(attention.refusal(ResumeMode::normal)->rfind("not resuming blindly", 0), 0u);
  EXPECT_FALSE(attention.refusal(ResumeMode::reheat));
  EXPECT_FALSE(attention.refusal(ResumeMode::rehome));
  watch.heaters_restored();
  EXPECT_FALSE(watch.attention());
}

TEST(PauseWatch, WithAnIdleTimeoutThatStopsTheMotorsOnlyARehomeResumes) {
  PauseWatch watch;
  watch.begin(parked_expectations(true));
  EXPECT_TRUE(watch.check_temperatures(reported(58, 0, 190)));
  const auto& attention = *watch.attention();
  EXPECT_TRUE(attention.heaters_off);
  EXPECT_TRUE(attention.position_lost);
  EXPECT_NE(attention.message.find("the head's position is lost"), std::string::npos);
  EXPECT_NE(attention.message.find("--rehome"), std::string::npos);
  EXPECT_TRUE(attention.refusal(ResumeMode::normal));
  EXPECT_TRUE(attention.refusal(ResumeMode::reheat));
  EXPECT_FALSE(attention.refusal(ResumeMode::rehome));
  watch.position_restored();
  ASSERT_TRUE(watch.attention());  // the heaters are still to be reheated
  watch.heaters_restored();
  EXPECT_FALSE(watch.attention());
}

TEST(PauseWatch, TheFirmwaresTimerMessagesAndAMovedHeadNeedAttention) {
  PauseWatch watch;
  watch.begin(parked_expectations());
  EXPECT_TRUE(watch.check_text("Hotend Idle Timeout"));
  EXPECT_NE(watch.attention()->message.find("it said \"Hotend Idle Timeout\""), std::string::npos);
  EXPECT_FALSE(watch.check_text("Hotend Idle Timeout"));  // raised once
  EXPECT_TRUE(watch.check_position(Position{30, 200, 20.9, 0}));
  EXPECT_TRUE(watch.attention()->position_lost);
  EXPECT_NE(watch.attention()->message.find("X30.00 Y200.00 Z20.90, not at the park position"),
            std::string::npos);
  EXPECT_FALSE(watch.check_position(Position{0.05, 200, 20.95, 0}));  // within 0.1 mm
}

TEST(PauseWatch, TheKeepAwakeComesAtLeastThreeTimesPerIdleTimeout) {
  PauseWatch watch;
  auto expect = parked_expectations();
  expect.idle_timeout_s = 6;
  watch.begin(expect);
  EXPECT_DOUBLE_EQ(watch.keepalive_interval_s(5), 2);
  expect.idle_timeout_s = 0;
  watch.begin(expect);
  EXPECT_DOUBLE_EQ(watch.keepalive_interval_s(5), 5);
}

}  // namespace
}  // namespace zipfab::printer

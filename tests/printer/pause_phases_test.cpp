// PausePhases without a link: each phase's commands, states and reports, step by step.
#include "printer/pause_phases.hpp"

#include <gtest/gtest.h>

#include "profiles/settings.hpp"

namespace zipfab::printer {
namespace {

using Phase = PausePhases::Phase;

TemperatureTracker heated(double hotend_target_c, double bed_target_c) {
  Temperatures report;
  report.heaters.push_back(HeaterReading{"T", hotend_target_c, hotend_target_c});
  report.heaters.push_back(HeaterReading{"B", bed_target_c, bed_target_c});
  TemperatureTracker tracker;
  tracker.update(report);
  return tracker;
}

// The printer as the streamer would describe it, printing at X12.345 Y67.891 Z0.6 E10.5.
struct Printer {
  MotionModes modes;
  TemperatureTracker temperatures = heated(215, 60);
  std::uint64_t last_acked_file_line = 120;
  bool file_finished = false;

  Printer() {
    modes.note_command("G90");
    modes.note_command("M82");
    modes.note_command("G1 X12.345 Y67.891 Z0.6 E10.5 F1800");
  }
  PrinterFacts facts() const {
    return PrinterFacts{modes, temperatures, last_acked_file_line, file_finished};
  }
};

class PausePhasesTest : public ::testing::Test {
 protected:
  profiles::Settings settings = profiles::Settings::defaults();
  Printer printer;
  PausePhases phases{settings, 10};

  Position park() const {
    const auto& options = phases.host_pause().options();
    return Position{options.park_x, options.park_y, phases.host_pause().park_z(0.6), 10};
  }
  // Streaming, then a mesh pause at layer 3 taken to the parked state.
  void pause_and_park() {
    phases.begin_streaming();
    phases.begin_pause(PauseReason::mesh, 3, 0.6, 118);
    phases.note_position(Position{12.35, 67.89, 0.6, 10.5});
    phases.advance(printer.facts());  // recorded: the park is sent
    phases.advance(printer.facts());  // parked
    ASSERT_TRUE(phases.paused());
  }
};

TEST_F(PausePhasesTest, AMeshPauseRecordsParksAndReportsOnce) {
  phases.begin_streaming();
  PhaseStep step = phases.begin_pause(PauseReason::mesh, 3, 0.6, 118);
  EXPECT_EQ(step.send, (std::vector<std::string>{"M400", "M114"}));
  EXPECT_EQ(step.state, JobState::pausing);
  EXPECT_EQ(step.reason, PauseReason::mesh);
  EXPECT_TRUE(phases.wants_position());

  // M114 answers with two decimals; the G-code sent knows every digit.
  phases.note_position(Position{12.35, 67.89, 0.6, 10.5});
  step = phases.advance(printer.facts());
  EXPECT_EQ(phases.phase(), Phase::parking);
  EXPECT_DOUBLE_EQ(phases.event().recorded.x, 12.345);
  EXPECT_DOUBLE_EQ(phases.event().recorded.y, 67.891);
  EXPECT_DOUBLE_EQ(phases.event().recorded.feed_mm_s, 30);
  EXPECT_DOUBLE_EQ(phases.event().reheat_c, 215);
  const auto plan =
      phases.host_pause().plan(phases.event().recorded, 215, false, phases.event().message);
  EXPECT_EQ(step.send, plan.park);
  EXPECT_FALSE(step.report_paused);

  step = phases.advance(printer.facts());
  EXPECT_TRUE(phases.paused());
  EXPECT_EQ(step.state, JobState::paused);
  EXPECT_EQ(step.state_message, phases.event().message);
  EXPECT_NE(step.state_message.find("mesh"), std::string::npos) << step.state_message;
  EXPECT_TRUE(step.report_paused);
  EXPECT_TRUE(step.watch_started);
  EXPECT_TRUE(step.send.empty());
  EXPECT_EQ(phases.event().layer, 3);
  EXPECT_EQ(phases.event().marker_file_line, 118u);
  EXPECT_EQ(phases.event().last_acked_file_line, 120u);
  EXPECT_DOUBLE_EQ(phases.watch().expectations().bed_target_c, 60);
  EXPECT_TRUE(phases.advance(printer.facts()).send.empty());  // paused waits for the operator
}

TEST_F(PausePhasesTest, APrinterThatNeverReportsItsPositionEndsTheJobAtTheThirdRequest) {
  phases.begin_streaming();
  phases.begin_pause(PauseReason::operator_request, 2, 0, 0);
  EXPECT_EQ(phases.advance(printer.facts()).send, std::vector<std::string>{"M114"});
  EXPECT_EQ(phases.advance(printer.facts()).send, std::vector<std::string>{"M114"});
  PhaseStep step = phases.advance(printer.facts());
  EXPECT_EQ(step.finish, JobState::failed);
  EXPECT_EQ(step.finish_message, "the printer does not report its position (M114)");
}

TEST_F(PausePhasesTest, AResumeChecksTheParkedHeadThenResumesTheFile) {
  pause_and_park();
  PhaseStep step = phases.resume(ResumeMode::normal);
  EXPECT_EQ(step.send, std::vector<std::string>{"M114"});
  EXPECT_EQ(step.state, JobState::resuming);
  phases.note_position(park());
  step = phases.advance(printer.facts());
  const auto plan =
      phases.host_pause().plan(phases.event().recorded, 215, false, phases.event().message);
  EXPECT_EQ(step.send, plan.resume);
  EXPECT_EQ(step.attention, "");
  EXPECT_EQ(phases.phase(), Phase::resuming);
  step = phases.advance(printer.facts());
  EXPECT_TRUE(phases.streaming());
  EXPECT_EQ(step.state, JobState::printing);
  ASSERT_TRUE(step.resumed);
  EXPECT_EQ(step.resumed->mode, ResumeMode::normal);
}

TEST_F(PausePhasesTest, AMovedHeadStaysPausedNeedingAttentionAndRefusesAPlainResume) {
  pause_and_park();
  phases.resume(ResumeMode::normal);
  Position moved = park();
  moved.x += 5;
  phases.note_position(moved);
  PhaseStep step = phases.advance(printer.facts());
  EXPECT_TRUE(phases.paused());
  EXPECT_TRUE(step.report_paused);
  ASSERT_TRUE(step.attention);
  EXPECT_FALSE(step.attention->empty());
  EXPECT_EQ(step.message, "needs attention: " + *step.attention);
  ASSERT_TRUE(phases.event().attention);
  EXPECT_TRUE(step.send.empty());  // nothing of the resume went out

  step = phases.resume(ResumeMode::normal);
  EXPECT_FALSE(step.message.empty());  // the refusal, said once
  EXPECT_TRUE(step.send.empty());
  EXPECT_FALSE(step.state);
  EXPECT_TRUE(phases.paused());
  step = phases.resume(ResumeMode::rehome);
  ASSERT_GE(step.send.size(), 2u);
  EXPECT_EQ(step.send.back(), "M114");  // rehomed, then checked again
  EXPECT_EQ(phases.phase(), Phase::resume_check);
}

TEST_F(PausePhasesTest, ARestoredPauseChecksThePrinterIsStillParked) {
  PauseEvent journalled;
  journalled.reason = PauseReason::mesh;
  journalled.recorded.x = 12.345;
  journalled.recorded.z = 0.6;
  journalled.marker_file_line = 118;
  const auto& plan = phases.restore(journalled, "fiberglass-screen-0.3");
  EXPECT_FALSE(plan.park.empty());
  EXPECT_TRUE(phases.restoring());
  EXPECT_NE(phases.event().message.find("fiberglass-screen-0.3"), std::string::npos);

  PhaseStep step = phases.begin_verify(true);
  EXPECT_EQ(step.finish, JobState::interrupted);

  step = phases.begin_verify(false);
  EXPECT_EQ(step.send, std::vector<std::string>{"M114"});
  phases.note_position(Position{1, 2, 3, 0});
  step = phases.advance(printer.facts());
  EXPECT_EQ(step.finish, JobState::interrupted);
  EXPECT_NE(step.finish_message.find("it is at X1.00 Y2.00 Z3.00"), std::string::npos)
      << step.finish_message;

  phases.begin_verify(false);
  phases.note_position(park());
  step = phases.advance(printer.facts());
  EXPECT_TRUE(phases.paused());
  EXPECT_FALSE(phases.restoring());
  EXPECT_TRUE(step.report_paused);
}

TEST_F(PausePhasesTest, ACancelRunsTheCancelSequenceOnceThenEnds) {
  EXPECT_EQ(phases.cancel().finish, JobState::cancelled);  // still connecting: nothing printed

  pause_and_park();
  PhaseStep step = phases.cancel();
  EXPECT_EQ(step.state, JobState::cancelling);
  EXPECT_EQ(step.attention, "");
  EXPECT_FALSE(phases.watch().watching());
  EXPECT_FALSE(phases.cancel().state);  // a second cancel adds nothing
  step = phases.advance(printer.facts());
  EXPECT_EQ(step.send, phases.host_pause().cancel_commands());
  EXPECT_FALSE(step.finish);
  step = phases.advance(printer.facts());
  EXPECT_EQ(step.finish, JobState::cancelled);
  EXPECT_EQ(step.finish_message, "cancelled by the operator");
}

TEST_F(PausePhasesTest, StreamingEndsWhenTheFileIsSentAndIdle) {
  phases.begin_streaming();
  EXPECT_FALSE(phases.advance(printer.facts()).finish);
  printer.file_finished = true;
  EXPECT_EQ(phases.advance(printer.facts()).finish, JobState::done);
}

}  // namespace
}  // namespace zipfab::printer

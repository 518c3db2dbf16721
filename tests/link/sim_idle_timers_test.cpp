// The simulated firmware's own idle timers, with a fake clock: when each fires, what it does,
// and what disarms or restarts it. Time scale 0.01: 100 simulated seconds are 1 real second.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "tests/link/sim_bench.hpp"

namespace zipfab::printer::sim {
namespace {

using Lines = std::vector<std::string>;

constexpr double kScale = 0.01;

bool has_line(const Lines& lines, const std::string& prefix) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& line) { return line.rfind(prefix, 0) == 0; });
}

int count_events(const Bench& bench, const std::string& name) {
  return static_cast<int>(std::count_if(bench.events.begin(), bench.events.end(),
                                        [&](const TraceEvent& e) { return e.event == name; }));
}

// Sends numbered commands one by one and lets each finish.
class Printer {
 public:
  explicit Printer(SimOptions options) : bench(options) {}
  // Sends a command and lets 2 simulated seconds pass (every move here is shorter).
  Lines send(const std::string& command) {
    sent_at = bench.t;
    Lines out = bench.send(framed(++n_, command));
    Lines more = bench.advance_to(bench.t + 2 * kScale);
    out.insert(out.end(), more.begin(), more.end());
    return out;
  }
  // The M105 answer's text after "ok".
  std::string temperatures() {
    for (const auto& line : send("M105"))
      if (line.rfind("ok T:", 0) == 0) return line;
    return {};
  }
  Bench bench;
  double sent_at = 0;  // when the last command arrived

 private:
  std::int64_t n_ = 0;
};

// `command` arms a timer: its event comes after `timeout_s` simulated seconds, not a second
// before.
void expect_fires_after(Printer& printer, const std::string& command, const std::string& event,
                        double timeout_s) {
  printer.send(command);
  const double armed = printer.sent_at;
  printer.bench.advance_to(armed + (timeout_s - 1) * kScale);
  EXPECT_EQ(count_events(printer.bench, event), 0) << command;
  printer.bench.advance_to(armed + (timeout_s + 1) * kScale);
  EXPECT_EQ(count_events(printer.bench, event), 1) << command;
}

SimOptions marlin_options() {
  SimOptions o;
  o.time_scale = kScale;
  o.heat_time_scale = 0;  // heaters jump to their targets
  o.idle_timeout_s = 300;
  o.autoreport_temp = false;
  return o;
}

// Hot, printing, then parked; returns when the last E motion (the retract) began.
double print_then_park(Printer& printer, int hotend_c) {
  printer.send("M140 S60");
  printer.send("M104 S" + std::to_string(hotend_c));
  printer.send("G1 X10 Y10 E1 F6000");
  printer.send("M400");
  printer.send("G1 E-1 F2100");
  const double retract = printer.bench.entries.back().t_s;
  printer.send("G0 X0 Y200 F9000");
  printer.send("M400");
  return retract;
}

TEST(SimIdleTimers, MarlinHotendIdleTimeoutLowersBothHeatersAfterItsTimeWithoutExtrusion) {
  Printer printer(marlin_options());
  const double parked = print_then_park(printer, 200);
  EXPECT_TRUE(printer.bench.advance_to(parked + 290 * kScale).empty());
  EXPECT_NE(printer.temperatures().find("T:200.00 /200.00 B:60.00 /60.00"), std::string::npos);
  EXPECT_TRUE(printer.bench.advance_to(parked + 299.9 * kScale).empty());
  EXPECT_EQ(count_events(printer.bench, "idle_timeout"), 0);
  auto fired = printer.bench.advance_to(parked + 301 * kScale);
  EXPECT_TRUE(has_line(fired, "Hotend Idle Timeout")) << testing::PrintToString(fired);
  EXPECT_EQ(count_events(printer.bench, "idle_timeout"), 1);
  EXPECT_NE(printer.temperatures().find("/0.00 B:25.00 /0.00"), std::string::npos);
  // The steppers were not touched.
  EXPECT_EQ(count_events(printer.bench, "steppers_off"), 0);
}

TEST(SimIdleTimers, MarlinM86S0DisarmsItAndM86SArmsItAgain) {
  Printer printer(marlin_options());
  print_then_park(printer, 200);
  printer.send("M86 S0");
  printer.bench.advance_to(printer.bench.t + 3600 * kScale);
  EXPECT_EQ(count_events(printer.bench, "idle_timeout"), 0);
  EXPECT_NE(printer.temperatures().find("T:200.00 /200.00 B:60.00 /60.00"), std::string::npos);
  expect_fires_after(printer, "M86 S300", "idle_timeout", 300);
}

TEST(SimIdleTimers, MarlinHotendIdleTimeoutOnlyRunsAboveItsTrigger) {
  Printer printer(marlin_options());
  print_then_park(printer, 170);  // PLA's standby: below HOTEND_IDLE_MIN_TRIGGER (180)
  printer.bench.advance_to(printer.bench.t + 3600 * kScale);
  EXPECT_EQ(count_events(printer.bench, "idle_timeout"), 0);
}

TEST(SimIdleTimers, KlipperIdleTimeoutTurnsHeatersAndMotorsOffUnlessADwellRestartsIt) {
  SimOptions o = marlin_options();
  o.idle_timeout_style = "klipper";
  o.idle_timeout_s = 600;
  Printer printer(o);
  print_then_park(printer, 200);
  EXPECT_TRUE(has_line(printer.send("M86 S0"), "echo:Unknown command"));  // not Klipper's
  // A dwell restarts the countdown: twelve of them over an hour keep it all on.
  for (int i = 0; i < 12; ++i) {
    printer.bench.advance_to(printer.bench.t + 300 * kScale);
    printer.send("G4 P1");
  }
  EXPECT_EQ(count_events(printer.bench, "idle_timeout"), 0);
  // M105 does not restart it.
  const double last_dwell = printer.bench.t;
  for (int i = 0; i < 7; ++i) {
    printer.bench.advance_to(printer.bench.t + 100 * kScale);
    printer.temperatures();
  }
  EXPECT_GE(printer.bench.t, last_dwell + 600 * kScale);
  EXPECT_EQ(count_events(printer.bench, "idle_timeout"), 1);
  EXPECT_EQ(count_events(printer.bench, "steppers_off"), 1);
  EXPECT_NE(printer.temperatures().find("/0.00 B:25.00 /0.00"), std::string::npos);
}

TEST(SimIdleTimers, KlipperSetIdleTimeoutAnswersAndHoldsForItsTimeout) {
  SimOptions o = marlin_options();
  o.idle_timeout_style = "klipper";
  o.idle_timeout_s = 600;
  Printer printer(o);
  print_then_park(printer, 200);
  EXPECT_TRUE(has_line(printer.send("SET_IDLE_TIMEOUT TIMEOUT=86400"),
                       "// idle_timeout: Timeout set to 86400.00 s"));
  printer.bench.advance_to(printer.bench.t + 3600 * kScale);
  EXPECT_EQ(count_events(printer.bench, "idle_timeout"), 0);
  printer.send("SET_IDLE_TIMEOUT TIMEOUT=600");
  printer.bench.advance_to(printer.sent_at + 601 * kScale);
  EXPECT_EQ(count_events(printer.bench, "idle_timeout"), 1);
  // SET_KINEMATIC_POSITION declares the position after the motors went off.
  printer.send("G28 X Y");
  printer.send("SET_KINEMATIC_POSITION Z=20.9");
  printer.send("M114");
  const TraceEntry& declared = printer.bench.entries[printer.bench.entries.size() - 2];
  EXPECT_EQ(declared.command, "SET_KINEMATIC_POSITION Z=20.9");
  EXPECT_DOUBLE_EQ(declared.z, 20.9);
  EXPECT_DOUBLE_EQ(declared.x, 0.0);
}

TEST(SimIdleTimers, StepperTimeoutIsSetByM84SAndNeverWithS0) {
  SimOptions o = marlin_options();
  o.idle_timeout_s = 0;
  o.stepper_timeout_s = 120;
  Printer printer(o);
  printer.send("G1 X10 F6000");
  printer.send("M84 S0");
  printer.bench.advance_to(printer.bench.t + 3600 * kScale);
  EXPECT_EQ(count_events(printer.bench, "steppers_off"), 0);
  expect_fires_after(printer, "M84 S60", "steppers_off", 60);
}

TEST(SimIdleTimers, M85HaltsAnInactivePrinterAndM85S0DisarmsIt) {
  SimOptions o = marlin_options();
  o.idle_timeout_s = 0;
  o.inactivity_shutdown_s = 100;
  {
    Printer printer(o);
    printer.send("G1 X10 F6000");
    printer.send("M85 S0");
    printer.bench.advance_to(printer.bench.t + 3600 * kScale);
    EXPECT_FALSE(printer.bench.fw().halted());
  }
  Printer printer(o);
  printer.send("G1 X10 F6000");
  auto lines = printer.bench.advance_to(printer.bench.t + 101 * kScale);
  EXPECT_TRUE(has_line(lines, "Error:KILL caused by too much inactive time - current command:"))
      << testing::PrintToString(lines);
  EXPECT_TRUE(has_line(lines, "Error:Printer halted. kill() called!"));
  EXPECT_TRUE(printer.bench.fw().halted());
}

TEST(SimIdleTimers, NoTimerRunsWithoutASimulatedClock) {
  SimOptions o = marlin_options();
  o.time_scale = 0;  // instant motion: no simulated time
  o.stepper_timeout_s = 1;
  Printer printer(o);
  print_then_park(printer, 200);
  printer.bench.advance_to(printer.bench.t + 1000);
  EXPECT_TRUE(printer.bench.events.size() == 1u) << "only the boot event";
}

}  // namespace
}  // namespace zipfab::printer::sim

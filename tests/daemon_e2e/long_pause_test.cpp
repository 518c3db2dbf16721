// An hour-long mesh pause through zipfabd, on simulated printers with their firmware's own idle
// timers (a Marlin-like and a Klipper-like profile): disarmed, the print resumes in place with the
// bed held and the journal shows the disarm and the restore; left armed, the timer fires and
// zipfabd refuses a blind resume, saying why.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;

constexpr double kTimeScale = 0.001;  // an hour of simulated time: 3.6 real seconds
constexpr double kHour_s = 3600;
constexpr double kBedC = 85;  // PETG's bed; its hotend standby (190 °C) is hot enough for
                              // Marlin's hotend idle timeout (180 °C)

enum class Firmware { marlin, klipper };

// One simulated printer with its firmware's timers; `set` are settings for every job. Without
// the disarming, the Marlin-like printer has no M85 (it would halt the printer, and the job
// would fail rather than wait).
std::string printer_yaml(Firmware firmware, const std::string& set = {}) {
  const bool marlin = firmware == Firmware::marlin;
  std::string timers = marlin ? "idle_timeout_s: 300, stepper_timeout_s: 120" +
                                    std::string(set.empty() ? ", inactivity_shutdown_s: 900" : "")
                              : "idle_timeout_s: 600, idle_timeout_style: klipper";
  return "  - name: sim1\n"
         "    port: sim\n"
         "    profile: " +
         std::string(marlin ? "generic-marlin" : "generic-klipper") +
         "\n"
         "    material: petg\n"
         "    window: ping-pong\n" +
         (set.empty() ? std::string() : "    set: [" + set + "]\n") +
         "    sim: {time_scale: " + std::to_string(kTimeScale) +
         ", heat_time_scale: " + std::to_string(kTimeScale) + ", " + timers + "}\n";
}

// Submits the arc with a mesh, waits for its pause and lets an hour of simulated time pass.
long long pause_for_an_hour(DaemonFixture& daemon) {
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer sim1 --mesh fiberglass-screen-0.3");
  auto job = daemon.wait_status(id, "paused");
  EXPECT_EQ(job["pause_reason"], "mesh");
  std::this_thread::sleep_for(std::chrono::duration<double>(kHour_s * kTimeScale * 1.05));
  return id;
}

std::size_t index_of(const std::vector<json>& trace, const std::string& command,
                     std::size_t from = 0) {
  for (std::size_t i = from; i < trace.size(); ++i)
    if (trace[i]["type"] == "cmd" && trace[i]["cmd"] == command) return i;
  return trace.size();
}

std::vector<json> commands_of(const std::vector<json>& trace) {
  std::vector<json> out;
  for (const auto& record : trace)
    if (record["type"] == "cmd") out.push_back(record);
  return out;
}

// The print went on where it stopped: the resume's last command left the head where the last
// file command before the pause did, with the same filament pushed; every file command ran once.
void expect_resumed_in_place(const DaemonFixture& daemon, long long id,
                             const std::vector<json>& trace, const std::string& resume_end) {
  const std::size_t m400 = index_of(trace, "M400");
  ASSERT_LT(m400, trace.size());
  const json& before = trace[m400 - 1];
  const std::size_t end = index_of(trace, resume_end, m400);
  ASSERT_LT(end, trace.size()) << resume_end;
  for (const char* axis : {"x", "y", "z", "e_total"})
    EXPECT_NEAR(trace[end][axis].get<double>(), before[axis].get<double>(), 1e-5) << axis;
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(executed_in_order(trace, commands), commands.size());
}

class DaemonLongPause : public ::testing::TestWithParam<Firmware> {};

TEST_P(DaemonLongPause, AnHourAtTheMeshPauseResumesInPlaceWithTheBedHeldAndTimersRestored) {
  const bool marlin = GetParam() == Firmware::marlin;
  DaemonFixture daemon(marlin ? "long-pause-marlin" : "long-pause-klipper",
                       printer_yaml(GetParam()));
  const long long id = pause_for_an_hour(daemon);
  auto job = daemon.call("job.get", {{"job", id}});
  EXPECT_TRUE(job["attention"].is_null()) << job.dump();
  auto resumed = daemon.cli("resume --yes");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  job = daemon.wait_status(id, "done");

  // The journal: the pause names what it disarmed, a message what the resume restored.
  const auto events = daemon.journal(id);
  const json disarm =
      marlin ? json::array({"M86 S0", "M85 S0"}) : json::array({"SET_IDLE_TIMEOUT TIMEOUT=86400"});
  const json restore =
      marlin ? json::array({"M86 S300"}) : json::array({"SET_IDLE_TIMEOUT TIMEOUT=600"});
  const std::string disarm_first = disarm[0], restore_first = restore[0];
  auto paused = std::find_if(events.begin(), events.end(),
                             [](const json& e) { return e["event"] == "paused"; });
  ASSERT_NE(paused, events.end());
  EXPECT_EQ((*paused)["timers_disarmed"], disarm);
  auto restored = std::find_if(events.begin(), events.end(), [](const json& e) {
    return e["event"] == "message" && e.contains("timers_restored");
  });
  ASSERT_NE(restored, events.end());
  EXPECT_EQ((*restored)["timers_restored"], restore);
  EXPECT_EQ(std::count_if(events.begin(), events.end(),
                          [](const json& e) { return e["event"] == "paused"; }),
            1);

  // The printer: its timers never fired, the bed held its target within bed_tolerance_c from
  // the park to the end of the resume, and the pause lasted the hour.
  const auto trace = commands_of(settled_trace(daemon.sim_trace()));
  const auto all = settled_trace(daemon.sim_trace());
  for (const char* event : {"idle_timeout", "steppers_off", "inactivity_shutdown", "killed"})
    EXPECT_EQ(trace_events(all, event), 0) << event;
  const std::size_t disarmed = index_of(trace, disarm_first);
  const std::size_t back = index_of(trace, restore_first, disarmed);
  ASSERT_LT(back, trace.size());
  EXPECT_GE((trace[back]["t_s"].get<double>() - trace[disarmed]["t_s"].get<double>()) / kTimeScale,
            kHour_s);
  double coldest = kBedC;
  for (std::size_t i = disarmed; i <= back; ++i) {
    EXPECT_EQ(trace[i]["b_target_c"].get<double>(), kBedC) << trace[i]["cmd"];
    coldest = std::min(coldest, trace[i]["b_c"].get<double>());
  }
  EXPECT_GE(coldest, kBedC - 10);
  expect_resumed_in_place(daemon, id, trace, restore_first);
}

TEST_P(DaemonLongPause, WhenTheTimerFiresTheDaemonRefusesABlindResumeAndSaysWhy) {
  const bool marlin = GetParam() == Firmware::marlin;
  // The disarming deliberately left out (with Klipper, the keep-awake dwell too).
  DaemonFixture daemon(
      marlin ? "long-pause-marlin-bare" : "long-pause-klipper-bare",
      printer_yaml(GetParam(), marlin ? "pause_disarm_gcode=, pause_restore_gcode="
                                      : "pause_disarm_gcode=, pause_restore_gcode=, "
                                        "pause_keepalive_gcode=M105"));
  const long long id = pause_for_an_hour(daemon);
  auto job = daemon.wait_job(id, [](const json& j) { return j["attention"].is_string(); });
  EXPECT_EQ(job["status"], "paused");
  const std::string attention = job["attention"];
  EXPECT_NE(attention.find(marlin ? "it said \"Hotend Idle Timeout\"" : "position is lost"),
            std::string::npos)
      << attention;

  // A plain resume is refused, naming what happened; nothing is sent.
  auto plain = daemon.cli("resume --yes");
  EXPECT_NE(plain.exit_code, 0);
  EXPECT_NE((plain.out + plain.err)
                .find(marlin ? "not resuming blindly after the heaters went off"
                             : "not resuming onto a head whose position is lost"),
            std::string::npos)
      << plain.out << plain.err;
  if (!marlin) {
    auto reheat = daemon.cli("resume --yes --reheat");
    EXPECT_NE(reheat.exit_code, 0) << reheat.out;
  }
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "paused");
  const auto events = daemon.journal(id);
  auto flagged = std::find_if(events.begin(), events.end(), [](const json& e) {
    return e.contains("attention") && e["attention"].is_string();
  });
  ASSERT_NE(flagged, events.end());
  EXPECT_EQ((*flagged)["event"], "paused");
  EXPECT_EQ((*flagged)["heaters_off"], true);
  EXPECT_EQ((*flagged)["position_lost"], !marlin);
  EXPECT_EQ(std::count_if(events.begin(), events.end(),
                          [](const json& e) { return e["event"] == "confirmed"; }),
            0);

  // The recovery the message names: reheat (and rehome), then the print goes on in place.
  auto recovered = daemon.cli(std::string("resume --yes ") + (marlin ? "--reheat" : "--rehome"));
  ASSERT_EQ(recovered.exit_code, 0) << recovered.out << recovered.err;
  daemon.wait_status(id, "done");
  const auto all = settled_trace(daemon.sim_trace());
  const auto trace = commands_of(all);
  EXPECT_EQ(trace_events(all, "idle_timeout"), 1);
  const std::size_t bed = index_of(trace, "M190 S85", index_of(trace, "M400"));
  ASSERT_LT(bed, trace.size());
  if (!marlin) {
    EXPECT_LT(index_of(trace, "G28 X Y", index_of(trace, "M400")), bed);
  }
  expect_resumed_in_place(daemon, id, trace, "M82");
}

INSTANTIATE_TEST_SUITE_P(Firmwares, DaemonLongPause,
                         ::testing::Values(Firmware::marlin, Firmware::klipper),
                         [](const auto& param_info) {
                           return param_info.param == Firmware::marlin ? std::string("MarlinLike")
                                                                       : std::string("KlipperLike");
                         });

}  // namespace
}  // namespace zipfab::test

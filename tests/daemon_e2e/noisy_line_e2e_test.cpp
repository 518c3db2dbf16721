// zipfabd on a noisy serial line (2 % corrupted lines, 0.2 % lost oks, 115200 baud paced, 4 ms
// reply latency, Marlin 2's rule that an unnumbered line runs unchecked): the auto window falls
// back to ping-pong at the first line error and journals it, a stray acknowledgement is
// journalled and pauses the print, the mesh pause comes at its layer, and every file command
// reaches the printer once, in order.
#include <gtest/gtest.h>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;

const std::string kShortBar = source_path("tests/daemon_e2e/data/short-bar.yaml").string();

// A simulated small-bed printer with window auto; `sim` is the simulator's options.
std::string auto_window_printer(const std::string& sim) {
  return "  - name: sim1\n    port: sim\n    profile: " + kSmallBed +
         "\n    material: pla\n    window: auto\n    reply_timeout_s: 0.5\n    sim: {" + sim +
         "}\n";
}

// Numbered commands ran once each: their line numbers only grow (one boot).
bool numbers_only_grow(const std::vector<json>& trace) {
  long long last = -1;
  for (const auto& record : trace) {
    if (record["type"] != "cmd" || record["n"].is_null()) continue;
    const std::string cmd = record["cmd"];
    const long long n = record["n"];
    if (cmd.rfind("M110", 0) == 0) {  // the handshake's M110 N0 starts the numbering again
      last = n;
      continue;
    }
    if (n <= last) return false;
    last = n;
  }
  return true;
}

TEST(NoisyLineEndToEnd, ADesignPrintsThroughTheNoiseWithEveryCommandOnceInOrder) {
  DaemonFixture daemon(
      "noisy-line", auto_window_printer("time_scale: 0.05, heat_time_scale: 0, advanced_ok: "
                                        "true, baud: 115200, corrupt_rate: 0.02, drop_ok_rate: "
                                        "0.002, reply_latency_ms: 4, serial_poll_ms: 2, seed: 11"));
  daemon.start();
  const long long id = submit(daemon, kShortBar + " --printer sim1");
  // The operator: confirms the mesh, the bed, and looks at the part after a stray.
  std::vector<json> pauses;
  for (int round = 0; round < 20; ++round) {
    auto job = daemon.wait_job(
        id,
        [](const json& j) {
          return j["status"] == "paused" || j["status"] == "awaiting-bed-clear" ||
                 j["status"] == "done" || j["status"] == "failed" || j["status"] == "interrupted";
        },
        std::chrono::seconds(300));
    if (job["status"] != "paused" && job["status"] != "awaiting-bed-clear") break;
    pauses.push_back(job);
    auto resumed = daemon.cli("resume " + std::to_string(id) + " --yes");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
    daemon.wait_job(id, [](const json& j) {
      return j["status"] != "paused" && j["status"] != "awaiting-bed-clear";
    });
  }
  auto job = daemon.wait_status(id, "done", std::chrono::seconds(300));
  const auto events = daemon.events(id);

  // The window went to ping-pong at the first line error, and said why.
  int windows = 0;
  for (const auto& event : events) {
    if (event["event"] != "window") continue;
    ++windows;
    EXPECT_EQ(event["window"], "ping-pong");
    EXPECT_NE(event["reason"].get<std::string>().find("Resend"), std::string::npos) << event;
  }
  EXPECT_GE(windows, 1);
  // Strays are journalled with the lines in flight; one that ran a command paused the plate.
  int strays = 0, stray_pauses = 0, mesh_pauses = 0;
  for (const auto& event : events) {
    if (event["event"] == "stray-command") {
      ++strays;
      EXPECT_TRUE(event["lines_in_flight"].is_array());
      EXPECT_EQ(event["pausing"], event["ran_command"]);
    }
    if (event["event"] == "paused" && event["reason"] == "stray-command") ++stray_pauses;
    if (event["event"] == "paused" && event["reason"] == "mesh") {
      ++mesh_pauses;
      EXPECT_EQ(event["layer"], 2);  // after layer 2, at the marker
    }
  }
  EXPECT_EQ(mesh_pauses, 1);
  EXPECT_EQ(job["link"]["stray_acks"], strays);

  // Every command of both plates reached the printer once, in order; unnumbered lines that
  // ran as commands are exactly the strays that paused.
  const auto trace = settled_trace(daemon.sim_trace());
  EXPECT_TRUE(numbers_only_grow(trace));
  std::vector<FileCommand> all;
  for (auto& command : file_commands(plate_gcode(daemon, id, 1))) all.push_back(command);
  EXPECT_EQ(executed_in_order(trace, all), all.size());
  int unnumbered_commands = 0, corrupted = trace_events(trace, "corrupted");
  for (const auto& record : trace) {
    if (record["type"] != "cmd" || !record["n"].is_null()) continue;
    const std::string cmd = record["cmd"];
    if (cmd.size() > 1 && (cmd[0] == 'G' || cmd[0] == 'M') && std::isdigit(cmd[1]))
      ++unnumbered_commands;
  }
  EXPECT_GT(corrupted, 10);
  EXPECT_LE(unnumbered_commands, stray_pauses);

  // `zipfab log` tells the operator about the switch.
  auto log = daemon.cli("log " + std::to_string(id));
  EXPECT_EQ(log.exit_code, 0) << log.err;
  EXPECT_NE(log.out.find("ping-pong window"), std::string::npos) << log.out;
}

TEST(NoisyLineEndToEnd, AStrayCommandPausesTheJobAndTheOperatorSeesIt) {
  // The hazard on cue: line 200's command runs once unnumbered before line 200.
  DaemonFixture daemon("stray-command", auto_window_printer("time_scale: 0, heat_time_scale: 0, "
                                                            "advanced_ok: true, "
                                                            "stray_tail_at_line: 200"));
  daemon.start();
  const long long id = submit(daemon, kShortBar + " --printer sim1");
  auto job = daemon.wait_status(id, "paused");
  EXPECT_EQ(job["pause_reason"], "stray-command");
  EXPECT_EQ(job["confirm"], "resume");
  EXPECT_EQ(job["link"]["stray_acks"], 1);
  EXPECT_EQ(job["link"]["stray_commands"], 1);
  // `zipfab status` says what happened and what to do.
  auto status = daemon.cli("status");
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("1 stray acknowledgement (1 ran a command)"), std::string::npos)
      << status.out;
  EXPECT_NE(status.out.find("ping-pong window"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("look at the part"), std::string::npos) << status.out;
  // The mesh is not what it waits for.
  try {
    daemon.call("job.resume", {{"job", id}, {"confirm", "mesh-placed"}});
    ADD_FAILURE() << "mesh-placed accepted for a stray-command pause";
  } catch (const daemon::RpcError& error) {
    EXPECT_EQ(error.code(), daemon::rpc_code::wrong_state);
  }
  ASSERT_EQ(daemon.cli("resume " + std::to_string(id) + " --yes").exit_code, 0);
  job = daemon.wait_status(id, "paused");
  EXPECT_EQ(job["pause_reason"], "mesh");
  ASSERT_EQ(daemon.cli("resume " + std::to_string(id) + " --yes").exit_code, 0);
  daemon.wait_status(id, "done");

  const auto events = daemon.events(id);
  std::vector<std::string> expected = {"submitted",     "preparing",  "prepared", "started",
                                       "stray-command", "window",     "paused",   "confirmed",
                                       "resumed",       "window",     "paused",   "confirmed",
                                       "resumed",       "plate-done", "done"};
  EXPECT_EQ(milestones(events), expected);
  for (const auto& event : events) {
    if (event["event"] != "stray-command") continue;
    EXPECT_EQ(event["ran_command"], true);
    EXPECT_EQ(event["pausing"], true);
    EXPECT_FALSE(event["lines_in_flight"].empty());
  }
  // The count is the journal's: it stays with the finished job.
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["link"]["stray_acks"], 1);
  const auto trace = settled_trace(daemon.sim_trace());
  EXPECT_TRUE(numbers_only_grow(trace));
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(executed_in_order(trace, commands), commands.size());
  EXPECT_EQ(trace_events(trace, "stray_tail"), 1);
}

}  // namespace
}  // namespace zipfab::test

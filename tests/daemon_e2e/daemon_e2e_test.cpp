// zipfabd end to end: the daemon, the zipfab CLI and zipfab-sim, as an operator runs them.
#include <gtest/gtest.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <set>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;

TEST(DaemonEndToEnd, TwoPlateDesignRunsToDoneWithEveryPauseAndConfirmation) {
  DaemonFixture daemon("two-plates", small_bed_printer());
  daemon.start();
  const long long id = submit(daemon, kTwoPlates + " --printer sim1");

  auto job = daemon.wait_status(id, "paused");
  EXPECT_EQ(job["pause_reason"], "mesh");
  EXPECT_EQ(job["plate"], 1);
  EXPECT_EQ(job["plates"].size(), 2u);
  // The wrong confirmation is refused and changes nothing.
  try {
    daemon.call("job.resume", {{"job", id}, {"confirm", "bed-cleared"}});
    ADD_FAILURE() << "bed-cleared accepted for a mesh pause";
  } catch (const daemon::RpcError& error) {
    EXPECT_EQ(error.code(), daemon::rpc_code::wrong_state);
    EXPECT_NE(std::string(error.what()).find("mesh-placed"), std::string::npos) << error.what();
  }
  auto resumed = daemon.cli("resume " + std::to_string(id) + " --yes");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;

  job = daemon.wait_status(id, "awaiting-bed-clear");
  EXPECT_EQ(job["plate"], 2);
  auto cleared = daemon.cli("resume --printer sim1 --yes");
  ASSERT_EQ(cleared.exit_code, 0) << cleared.out << cleared.err;

  job =
      daemon.wait_job(id, [](const json& j) { return j["status"] == "paused" && j["plate"] == 2; });
  EXPECT_EQ(job["pause_reason"], "mesh");
  ASSERT_EQ(daemon.cli("resume --yes").exit_code, 0);
  job = daemon.wait_status(id, "done");

  const auto events = daemon.events(id);
  const std::vector<std::string> expected = {
      "submitted", "preparing",  "prepared",           "started",   "paused",  "confirmed",
      "resumed",   "plate-done", "awaiting-bed-clear", "confirmed", "started", "paused",
      "confirmed", "resumed",    "plate-done",         "done"};
  EXPECT_EQ(milestones(events), expected);
  // Every event once, in order; the journal file is what the daemon serves.
  for (std::size_t i = 0; i < events.size(); ++i) EXPECT_EQ(events[i]["seq"], i + 1);
  EXPECT_EQ(daemon.journal(id), events);
  // Confirmations name their kind and the user who gave them.
  std::vector<std::string> kinds;
  for (const auto& event : events) {
    if (event["event"] != "confirmed") continue;
    kinds.push_back(event["kind"]);
    EXPECT_EQ(event["user"]["uid"], ::getuid());
    EXPECT_GE(event["wait_s"].get<double>(), 0.0);
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"mesh-placed", "bed-cleared", "mesh-placed"}));
  // Layer progress at every layer that prints, in order, for both plates.
  for (int plate : {1, 2}) {
    std::vector<int> layers;
    for (const auto& event : events)
      if (event["event"] == "layer" && event["plate"] == plate) layers.push_back(event["layer"]);
    ASSERT_FALSE(layers.empty());
    EXPECT_TRUE(std::is_sorted(layers.begin(), layers.end()));
    const auto commands = file_commands(plate_gcode(daemon, id, plate));
    std::set<int> printed;
    for (const auto& command : commands)
      if (command.layer >= 0) printed.insert(command.layer);
    EXPECT_EQ(std::set<int>(layers.begin(), layers.end()), printed) << "plate " << plate;
  }
  // Each pause sits after layer 2 of its plate, at the marker.
  for (const auto& event : events) {
    if (event["event"] != "paused") continue;
    EXPECT_EQ(event["reason"], "mesh");
    EXPECT_EQ(event["layer"], 2);
    EXPECT_GT(event["marker_line"].get<std::uint64_t>(), 0u);
  }
  // The operator's commands read the same journal.
  auto jobs = daemon.cli("jobs --all");
  EXPECT_EQ(jobs.exit_code, 0) << jobs.err;
  EXPECT_NE(jobs.out.find("done"), std::string::npos) << jobs.out;
  auto log = daemon.cli("log " + std::to_string(id));
  EXPECT_EQ(log.exit_code, 0) << log.err;
  EXPECT_NE(log.out.find("bed-cleared"), std::string::npos) << log.out;
  // Every command of both plates reached the simulated printer exactly once.
  std::uint64_t expected_commands = 0;
  for (int plate : {1, 2})
    expected_commands += file_commands(plate_gcode(daemon, id, plate)).size();
  std::uint64_t acked = 0;
  for (const auto& event : events)
    if (event["event"] == "plate-done") acked += event["commands_acked"].get<std::uint64_t>();
  EXPECT_EQ(acked, expected_commands);
}

TEST(DaemonEndToEnd, KillDuringPrintingLeavesTheJobInterruptedAtTheLastAcknowledgedLine) {
  // Slow motion so that the print is still running when the daemon is killed.
  DaemonFixture daemon("kill-printing", DaemonFixture::default_printer(0.05));
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer sim1");
  daemon.wait_job(id, [](const json& j) {
    return j["status"] == "printing" && j["progress"]["last_acked_layer"].get<int>() >= 2;
  });
  const pid_t sim = daemon.sim_pid();
  daemon.kill9();
  std::this_thread::sleep_for(std::chrono::milliseconds(600));  // the trace is flushed
  daemon.start();
  auto job = daemon.wait_status(id, "interrupted", std::chrono::seconds(10));
  EXPECT_EQ(daemon.sim_pid(), sim) << "the simulator was restarted";

  const auto events = daemon.events(id);
  const auto& last = events.back();
  ASSERT_EQ(last["event"], "interrupted");
  const auto line = last["last_acked_line"].get<std::uint64_t>();
  const int layer = last["last_acked_layer"];
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  auto at = std::find_if(commands.begin(), commands.end(),
                         [&](const FileCommand& c) { return c.line == line; });
  ASSERT_NE(at, commands.end()) << "line " << line << " is not a command";
  EXPECT_EQ(at->layer, layer);
  EXPECT_EQ(job["progress"]["last_acked_line"], line);
  // What the printer executed last is that line, or (ping-pong) the one line in flight after it.
  std::string last_cmd;
  for (const auto& record : settled_trace(daemon.sim_trace()))
    if (record["type"] == "cmd") last_cmd = record["cmd"];
  const bool same = last_cmd == at->text;
  const bool next = at + 1 != commands.end() && last_cmd == (at + 1)->text;
  EXPECT_TRUE(same || next) << "printer ran '" << last_cmd << "', journal says line " << line
                            << " '" << at->text << "'";
}

TEST(DaemonEndToEnd, KillWhilePausedForTheMeshThenRestartResumesOnTheSamePrinter) {
  DaemonFixture daemon("kill-paused");
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer sim1 --mesh fiberglass-screen-0.3");
  daemon.wait_status(id, "paused");
  const pid_t sim = daemon.sim_pid();
  daemon.kill9();
  daemon.start();
  auto job = daemon.wait_status(id, "paused", std::chrono::seconds(10));
  EXPECT_EQ(job["pause_reason"], "mesh");
  EXPECT_EQ(daemon.sim_pid(), sim);
  auto resumed = daemon.cli("resume " + std::to_string(id) + " --yes");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  job = daemon.wait_status(id, "done");

  const auto events = daemon.events(id);
  const std::vector<std::string> expected = {"submitted",  "preparing", "prepared",  "started",
                                             "paused",     "recovered", "confirmed", "resumed",
                                             "plate-done", "done"};
  EXPECT_EQ(milestones(events), expected);
  // One boot, no reset: the printer kept its position and heat; every file command ran once.
  const auto trace = settled_trace(daemon.sim_trace());
  EXPECT_EQ(trace_events(trace, "boot"), 1);
  EXPECT_EQ(trace_events(trace, "reset"), 0);
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(executed_in_order(trace, commands), commands.size());
}

TEST(DaemonEndToEnd, CancellingAPauseRecoveredAfterARestartSwitchesTheHeatersOff) {
  DaemonFixture daemon("cancel-recovered");
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer sim1 --mesh fiberglass-screen-0.3");
  daemon.wait_status(id, "paused");
  const pid_t sim = daemon.sim_pid();
  daemon.kill9();
  daemon.start();
  daemon.wait_status(id, "paused", std::chrono::seconds(10));
  // Parked at standby: the heaters are still on.
  std::size_t commands_before = 0;
  json parked;
  for (const auto& record : settled_trace(daemon.sim_trace())) {
    if (record["type"] != "cmd") continue;
    ++commands_before;
    parked = record;
  }
  ASSERT_GT(commands_before, 0U);
  EXPECT_GT(parked["t_target_c"].get<double>(), 0.0) << parked.dump();

  auto cancelled = daemon.cli("cancel " + std::to_string(id) + " --yes");
  ASSERT_EQ(cancelled.exit_code, 0) << cancelled.out << cancelled.err;
  auto job = daemon.wait_status(id, "cancelled", std::chrono::seconds(20));
  const auto message = job["message"].get<std::string>();
  EXPECT_NE(message.find("heaters off"), std::string::npos) << message;
  EXPECT_EQ(daemon.sim_pid(), sim);

  const auto events = daemon.events(id);
  const std::vector<std::string> expected = {"submitted", "preparing", "prepared",  "started",
                                             "paused",    "recovered", "requested", "cancelled"};
  EXPECT_EQ(milestones(events), expected);
  EXPECT_EQ(events.back()["user"]["uid"], ::getuid());

  // The same printer, never reset: after the restart only the position check and the cancel
  // G-code ran, nothing was extruded, and both heaters ended off.
  const auto trace = settled_trace(daemon.sim_trace());
  std::size_t seen = 0;
  double e_total_at_pause = -1;
  bool hotend_off = false, bed_off = false;
  json last;
  for (const auto& record : trace) {
    if (record["type"] != "cmd") continue;
    if (++seen == commands_before) e_total_at_pause = record["e_total"].get<double>();
    if (seen <= commands_before) continue;
    EXPECT_LE(record["e_total"].get<double>(), e_total_at_pause) << record.dump();
    const std::string cmd = record["cmd"];
    if (cmd.rfind("M104 S0", 0) == 0) hotend_off = true;
    if (cmd.rfind("M140 S0", 0) == 0) bed_off = true;
    last = record;
  }
  EXPECT_EQ(trace_events(trace, "boot"), 1);
  EXPECT_EQ(trace_events(trace, "reset"), 0);
  EXPECT_TRUE(hotend_off);
  EXPECT_TRUE(bed_off);
  ASSERT_FALSE(last.is_null());
  EXPECT_EQ(last["t_target_c"].get<double>(), 0.0) << last.dump();
  EXPECT_EQ(last["b_target_c"].get<double>(), 0.0) << last.dump();
}

TEST(DaemonEndToEnd, APrinterResetWhileTheDaemonWasDownEndsThePausedJobInterrupted) {
  DaemonFixture daemon("reset-while-down");
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer sim1 --mesh fiberglass-screen-0.3");
  daemon.wait_status(id, "paused");
  // The daemon dies and the printer loses power: the next daemon starts a fresh simulator.
  daemon.kill9();
  const pid_t old_sim = daemon.sim_pid();
  ::kill(old_sim, SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  daemon.start();
  daemon.wait_status(id, "paused", std::chrono::seconds(10));
  auto resumed = daemon.cli("resume " + std::to_string(id) + " --yes");
  EXPECT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  auto job = daemon.wait_status(id, "interrupted", std::chrono::seconds(30));
  EXPECT_NE(daemon.sim_pid(), old_sim);
  const auto message = job["message"].get<std::string>();
  EXPECT_NE(message.find("park"), std::string::npos) << message;
  // Nothing after the pause was sent to the new printer: no extrusion at all.
  for (const auto& record : settled_trace(daemon.sim_trace())) {
    if (record["type"] != "cmd") continue;
    EXPECT_EQ(record["e_total"].get<double>(), 0.0) << record.dump();
  }
}

TEST(DaemonEndToEnd, AStopWhilePrintingParksThePlateAndItResumesAfterTheRestart) {
  DaemonFixture daemon("stop-printing", DaemonFixture::default_printer(0.02));
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer sim1");
  daemon.wait_job(id, [](const json& j) {
    return j["status"] == "printing" && j["progress"]["last_acked_layer"].get<int>() >= 1;
  });
  EXPECT_EQ(daemon.stop(), 0);
  auto events = daemon.journal(id);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back()["event"], "paused");
  EXPECT_EQ(events.back()["reason"], "operator");
  daemon.start();
  auto job = daemon.wait_status(id, "paused", std::chrono::seconds(10));
  EXPECT_EQ(job["pause_reason"], "operator");
  auto resumed = daemon.cli("resume " + std::to_string(id) + " --yes");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  daemon.wait_status(id, "done");
  // Every file command reached the printer once, in order, across the restart.
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(executed_in_order(settled_trace(daemon.sim_trace()), commands), commands.size());
}

TEST(DaemonEndToEnd, AGcodeJobIsStreamedAsGivenWithItsMeshPause) {
  DaemonFixture daemon("gcode-job");
  const auto sliced = daemon.dir() / "sliced";
  auto slice = run_zipfab(
      "slice " + kArc + " --printer prusa-mk4 --material pla --mesh fiberglass-screen-0.3 -q -o " +
      sliced.string());
  ASSERT_EQ(slice.exit_code, 0) << slice.err;
  const auto gcode = sliced / "tooth-arc-12.gcode";
  daemon.start();
  const long long id = submit(daemon, gcode.string());
  auto job = daemon.wait_status(id, "paused");
  EXPECT_EQ(job["kind"], "gcode");
  EXPECT_EQ(job["pause_reason"], "mesh");
  EXPECT_EQ(read_text(plate_gcode(daemon, id, 1)), read_text(gcode));
  ASSERT_EQ(daemon.cli("resume --yes").exit_code, 0);
  job = daemon.wait_status(id, "done");
  EXPECT_EQ(job["progress"]["commands_acked"], file_commands(gcode).size());
}

TEST(DaemonEndToEnd, TenSubscribersReceiveEveryEvent) {
  DaemonFixture daemon("subscribers");
  daemon.start();
  std::vector<std::unique_ptr<daemon::ControlClient>> clients;
  for (int i = 0; i < 10; ++i) {
    clients.push_back(daemon.client());
    clients.back()->subscribe();
  }
  const long long id = submit(daemon, kArc + " --printer sim1 --mesh fiberglass-screen-0.3");
  daemon.wait_status(id, "paused");
  ASSERT_EQ(daemon.cli("resume --yes").exit_code, 0);
  daemon.wait_status(id, "done");
  const auto journal = daemon.journal(id);
  for (int i = 0; i < 10; ++i) {
    std::vector<json> received;
    while (auto note = clients[static_cast<std::size_t>(i)]->next_notification(
               std::chrono::milliseconds(received.size() < journal.size() ? 5000 : 200))) {
      if ((*note)["method"] == "notify.event") received.push_back((*note)["params"]);
      if (received.size() == journal.size()) break;
    }
    EXPECT_EQ(received, journal) << "subscriber " << i;
  }
}

TEST(DaemonEndToEnd, BadRequestsGetTheirErrorsAndTheDaemonKeepsServing) {
  DaemonFixture daemon("bad-requests");
  daemon.start();
  auto raw = daemon.client();
  auto expect_code = [&](const std::string& line, int code) {
    raw->send_raw(line + "\n");
    auto reply = raw->read_raw_line(std::chrono::seconds(5));
    ASSERT_TRUE(reply) << line;
    auto value = json::parse(*reply);
    EXPECT_EQ(value["error"]["code"], code) << line << " → " << *reply;
  };
  expect_code("{not json", -32700);
  expect_code("[1,2]", -32600);
  expect_code(R"({"jsonrpc":"2.0","id":1,"method":"printer.explode"})", -32601);
  expect_code(R"({"jsonrpc":"2.0","id":2,"method":"job.get","params":{"job":"seven"}})", -32602);
  expect_code(R"({"jsonrpc":"2.0","id":3,"method":"job.get","params":{"job":999}})", -32000);
  expect_code(R"({"jsonrpc":"2.0","id":4,"method":"job.submit","params":{"path":"relative.stl"}})",
              -32602);
  expect_code(
      R"({"jsonrpc":"2.0","id":5,"method":"job.submit","params":{"path":"/nonexistent/x.stl"}})",
      -32602);
  expect_code(R"({"jsonrpc":"2.0","id":6,"method":"job.resume","params":{"confirm":"maybe"}})",
              -32602);
  expect_code(R"({"jsonrpc":"2.0","id":7,"method":"printer.status","params":{"printer":"nope"}})",
              -32000);
  // A line over 1 MiB: an error, then the connection is closed.
  {
    auto big = daemon.client();
    big->send_raw(std::string(1 << 20, 'x') + "x\n");
    auto reply = big->read_raw_line(std::chrono::seconds(5));
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["error"]["code"], -32002);
  }
  // A client that vanishes in the middle of a request.
  {
    auto gone = daemon.client();
    gone->send_raw(R"({"jsonrpc":"2.0","id":1,"method":"job.li)");
  }
  // A design the pipeline refuses: the job fails with the reason; the daemon carries on.
  const auto bad_design = daemon.dir() / "bad.yaml";
  {
    std::ofstream out(bad_design);
    out << "zipfab: 1\nkind: structcurve\nname: bad\ntooth: {pitch: -3}\n";
  }
  const long long bad = submit(daemon, bad_design.string());
  auto failed = daemon.wait_status(bad, "failed", std::chrono::seconds(30));
  EXPECT_NE(failed["message"].get<std::string>().find("bad.yaml"), std::string::npos)
      << failed["message"];
  // Still serving: the same raw connection and a real job.
  expect_code(R"({"jsonrpc":"2.0","id":8,"method":"nothing"})", -32601);
  const long long good = submit(daemon, kArc + " --printer sim1");
  daemon.wait_status(good, "done");
}

TEST(DaemonEndToEnd, AClientOutsideTheAllowedGroupCannotConnect) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to act as another user";
  // The group: one that "nobody" is not in.
  DaemonFixture daemon("group", DaemonFixture::default_printer());
  {
    auto text = read_text(daemon.config());
    auto at = text.find("group: \"\"");
    text.replace(at, 9, "group: root");
    std::ofstream(daemon.config()) << text;
  }
  daemon.start();
  struct stat info {};
  ASSERT_EQ(::stat(daemon.socket().c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0660u);
  EXPECT_EQ(info.st_gid, 0u);
  const pid_t child = ::fork();
  if (child == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
    try {
      daemon::ControlClient client(daemon.socket());
      client.call("daemon.info");
      ::_exit(0);  // connected: wrong
    } catch (const daemon::ControlConnectionError& error) {
      ::_exit(std::string(error.what()).find("Permission denied") != std::string::npos ? 1 : 2);
    } catch (...) {
      ::_exit(4);
    }
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << "0: nobody connected; 2: another error; 3: setuid failed";
  // Root (this test) is still served.
  EXPECT_EQ(daemon.call("daemon.info")["printers"], 1);
}

}  // namespace
}  // namespace zipfab::test

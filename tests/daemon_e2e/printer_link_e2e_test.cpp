// zipfabd and the printers it cannot always reach: a USB printer missing at start, unplugged
// and plugged in again, switched off between plates, or silent mid-print.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <thread>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;

TEST(DaemonEndToEnd, AMissingUsbPrinterKeepsTheJobWaitingNamingTheSerialNumber) {
  DaemonFixture daemon("usb-missing",
                       "  - name: mk4\n"
                       "    port: usb:ZIPFAB-NO-SUCH-SERIAL\n"
                       "    profile: prusa-mk4\n"
                       "    material: pla\n");
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer mk4");
  auto job = wait_until_waiting(daemon, id);
  EXPECT_NE(job["message"].get<std::string>().find("ZIPFAB-NO-SUCH-SERIAL"), std::string::npos)
      << job["message"];
  auto status = daemon.call("printer.status", {{"printer", "mk4"}});
  EXPECT_EQ(status["state"], "offline");
  EXPECT_NE(status["link_error"].get<std::string>().find("ZIPFAB-NO-SUCH-SERIAL"),
            std::string::npos);
  auto shown = daemon.cli("status");
  EXPECT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_NE(shown.out.find("mk4  offline"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("serial number ZIPFAB-NO-SUCH-SERIAL"), std::string::npos) << shown.out;
  // Tried every second, journalled once while the reason stays the same.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  int waiting = 0;
  for (const auto& event : daemon.events(id)) waiting += event["event"] == "waiting-for-printer";
  EXPECT_EQ(waiting, 1);
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "ready");
  auto cancelled = daemon.cli("cancel " + std::to_string(id) + " --yes");
  EXPECT_EQ(cancelled.exit_code, 0) << cancelled.out << cancelled.err;
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "cancelled");
  EXPECT_EQ(daemon.call("daemon.info")["printers"], 1);  // still serving
}

// A zipfab-sim started by hand, its pty linked at `link`: a printer being plugged in.
class PluggedPrinter {
 public:
  explicit PluggedPrinter(const std::filesystem::path& link, const std::filesystem::path& trace) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int quiet = ::open("/dev/null", O_WRONLY);
      ::dup2(quiet, STDOUT_FILENO);  // it prints its pty's path
      const std::string binary =
          (std::filesystem::path(ZIPFAB_BINARY_DIR) / "tools" / "zipfab-sim").string();
      ::execl(binary.c_str(), binary.c_str(), "--link", link.c_str(), "--trace", trace.c_str(),
              "--time-scale", "0", "--heat-time-scale", "0", "--baud", "0",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~PluggedPrinter() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  PluggedPrinter(const PluggedPrinter&) = delete;
  PluggedPrinter& operator=(const PluggedPrinter&) = delete;

 private:
  pid_t pid_ = -1;
};

TEST(DaemonEndToEnd, AJobWaitsForAnUnpluggedPrinterAndStartsWhenItAppears) {
  const auto port_dir = fresh_dir("unplugged-port");
  const auto port = port_dir / "ttyMK4";
  DaemonFixture daemon("unplugged",
                       "  - name: mk4\n"
                       "    port: " +
                           port.string() +
                           "\n"
                           "    profile: prusa-mk4\n"
                           "    material: pla\n"
                           "    window: ping-pong\n");
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer mk4");
  auto job = wait_until_waiting(daemon, id);
  const auto message = job["message"].get<std::string>();
  EXPECT_NE(message.find(port.string()), std::string::npos) << message;
  EXPECT_NE(message.find("offline"), std::string::npos) << message;

  PluggedPrinter printer(port, port_dir / "trace.jsonl");
  job = daemon.wait_status(id, "done", std::chrono::seconds(90));
  const auto events = daemon.events(id);
  const std::vector<std::string> expected = {
      "submitted", "preparing", "prepared", "waiting-for-printer", "started", "plate-done", "done"};
  EXPECT_EQ(milestones(events), expected);
  // Every file command reached the printer once, in order.
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(executed_in_order(settled_trace(port_dir / "trace.jsonl"), commands), commands.size());
  EXPECT_EQ(daemon.call("printer.status", {{"printer", "mk4"}})["link_error"], nullptr);
}

TEST(DaemonEndToEnd, APrinterSwitchedOffBetweenPlatesIsWaitedForBeforeTheNextPlate) {
  const auto port_dir = fresh_dir("off-between-plates-port");
  const auto port = port_dir / "ttyMK4";
  DaemonFixture daemon("off-between-plates",
                       "  - name: mk4\n"
                       "    port: " +
                           port.string() +
                           "\n"
                           "    profile: " +
                           kSmallBed +
                           "\n"
                           "    material: pla\n"
                           "    window: ping-pong\n");
  auto printer = std::make_unique<PluggedPrinter>(port, port_dir / "trace-1.jsonl");
  daemon.start();
  const long long id = submit(daemon, kTwoPlates + " --printer mk4");
  daemon.wait_status(id, "paused");
  ASSERT_EQ(daemon.cli("resume --yes").exit_code, 0);
  daemon.wait_status(id, "awaiting-bed-clear");

  printer.reset();  // switched off while the operator clears the bed
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto refused = daemon.cli("resume --printer mk4 --yes");
  EXPECT_NE(refused.exit_code, 0) << refused.out;
  EXPECT_NE(refused.err.find("printer mk4 is offline"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("confirm again"), std::string::npos) << refused.err;
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "awaiting-bed-clear");

  printer = std::make_unique<PluggedPrinter>(port, port_dir / "trace-2.jsonl");
  CliResult cleared;
  for (int attempt = 0; attempt < 100; ++attempt) {  // until the simulator's pty is linked
    cleared = daemon.cli("resume --printer mk4 --yes");
    if (cleared.exit_code == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(cleared.exit_code, 0) << cleared.out << cleared.err;
  daemon.wait_job(id, [](const json& j) { return j["status"] == "paused" && j["plate"] == 2; });
  ASSERT_EQ(daemon.cli("resume --yes").exit_code, 0);
  daemon.wait_status(id, "done");

  // The refused confirmation left no trace; plate 2 ran whole on the printer that came back.
  const auto events = daemon.events(id);
  const std::vector<std::string> expected = {
      "submitted", "preparing",  "prepared",           "started",   "paused",  "confirmed",
      "resumed",   "plate-done", "awaiting-bed-clear", "confirmed", "started", "paused",
      "confirmed", "resumed",    "plate-done",         "done"};
  EXPECT_EQ(milestones(events), expected);
  const auto commands = file_commands(plate_gcode(daemon, id, 2));
  EXPECT_EQ(executed_in_order(settled_trace(port_dir / "trace-2.jsonl"), commands),
            commands.size());
}

// A firmware without Cap:AUTOREPORT_TEMP reports temperatures only when asked: while printing,
// the streamer's M105 every temperature_poll_s keeps `zipfab status` live.
TEST(DaemonEndToEnd, WithoutAutoReportStatusShowsLiveTemperaturesWhilePrinting) {
  DaemonFixture daemon("no-autoreport",
                       DaemonFixture::default_printer(1, ", autoreport_temp: false") +
                           "    set: [temperature_poll_s=1]\n");
  const auto gcode = daemon.dir() / "slow-moves.gcode";
  {
    std::ofstream out(gcode);
    out << "M140 S60\nM104 S215\nM190 S60\nM109 S215\nG28\nG90\nM83\nG1 Z0.3 F600\n";
    // 0.5 s each: the planner (16 moves) fills, and the host streams for about 12 s.
    for (int k = 0; k < 40; ++k) out << "G1 X" << (k % 2 ? 0 : 2.5) << " Y0 E0.1 F300\n";
    out << "M104 S0\nM140 S0\n";
  }
  daemon.start();
  const long long id = submit(daemon, gcode.string());
  daemon.wait_status(id, "printing");
  for (int sample = 0; sample < 3; ++sample) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    const auto status = daemon.call("printer.status", {{"printer", "sim1"}});
    ASSERT_TRUE(status["job"].is_object()) << "sample " << sample << ": " << status.dump();
    ASSERT_EQ(status["job"]["status"], "printing") << "sample " << sample << ": " << status.dump();
    const auto& temperatures = status["temperatures"];
    EXPECT_EQ(temperatures["hotend"]["target_c"], 215);
    EXPECT_NEAR(temperatures["hotend"]["actual_c"].get<double>(), 215, 3);
    EXPECT_EQ(temperatures["bed"]["target_c"], 60);
    // Asked every second; a poll waits behind at most one 1-second move in ping-pong.
    ASSERT_TRUE(temperatures["age_s"].is_number()) << temperatures.dump();
    EXPECT_LT(temperatures["age_s"].get<double>(), 3.0) << "sample " << sample;
    const auto shown = daemon.cli("status");
    ASSERT_EQ(shown.exit_code, 0) << shown.err;
    EXPECT_NE(shown.out.find("/215 °C"), std::string::npos) << shown.out;
    EXPECT_NE(shown.out.find("/60 °C"), std::string::npos) << shown.out;
    EXPECT_EQ(shown.out.find(" s old)"), std::string::npos) << shown.out;
  }
  daemon.wait_status(id, "done");
  std::size_t polls = 0;
  for (const auto& record : settled_trace(daemon.sim_trace()))
    if (record.value("cmd", "").starts_with("M105")) ++polls;
  EXPECT_GE(polls, 6u) << "M105 polls in the simulator's trace";
}

TEST(DaemonEndToEnd, APrinterThatStopsAnsweringPausesUntilTheOperatorResumes) {
  // The simulator goes silent for 3 s at line 400; the daemon probes after 0.5 s of silence.
  DaemonFixture daemon("not-responding",
                       "  - name: sim1\n"
                       "    port: sim\n"
                       "    profile: prusa-mk4\n"
                       "    material: pla\n"
                       "    window: ping-pong\n"
                       "    reply_timeout_s: 0.5\n"
                       "    sim: {time_scale: 0, heat_time_scale: 0, stall_at_line: 400, "
                       "stall_s: 3}\n");
  daemon.start();
  const long long id = submit(daemon, kArc + " --printer sim1");
  auto job = daemon.wait_status(id, "paused", std::chrono::seconds(30));
  EXPECT_EQ(job["pause_reason"], "printer-not-responding");
  // The wrong confirmation is refused; "resume" is what it takes.
  try {
    daemon.call("job.resume", {{"job", id}, {"confirm", "mesh-placed"}});
    ADD_FAILURE() << "mesh-placed accepted for a printer that does not respond";
  } catch (const daemon::RpcError& error) {
    EXPECT_EQ(error.code(), daemon::rpc_code::wrong_state);
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the printer answers again
  auto resumed = daemon.cli("resume " + std::to_string(id) + " --yes");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  daemon.wait_status(id, "done");
  const auto events = daemon.events(id);
  const std::vector<std::string> expected = {"submitted", "preparing",  "prepared",
                                             "started",   "paused",     "confirmed",
                                             "resumed",   "plate-done", "done"};
  EXPECT_EQ(milestones(events), expected);
  for (const auto& event : events) {
    if (event["event"] == "confirmed") {
      EXPECT_EQ(event["kind"], "resume");
    }
  }
  // Nothing was lost or doubled across the silence.
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(executed_in_order(settled_trace(daemon.sim_trace()), commands), commands.size());
}

}  // namespace
}  // namespace zipfab::test

// Helpers of the zipfabd end-to-end tests: the commands of a G-code file, the simulator's trace,
// the journal's milestones, submitting through the CLI.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/daemon_e2e/daemon_fixture.hpp"

namespace zipfab::test {

// The inputs the end-to-end tests share: a small tooth-arc part, a two-plate design, and a
// printer profile with a small bed.
inline const std::string kArc = source_path("examples/parts/tooth-arc-12.stl").string();
inline const std::string kTwoPlates = source_path("tests/daemon_e2e/data/two-plates.yaml").string();
inline const std::string kSmallBed = source_path("tests/daemon_e2e/data/small-bed.yaml").string();

// The config line of a simulated printer with that bed ("sim1"), PLA, as fast as it goes.
inline std::string small_bed_printer(double time_scale = 0) {
  return "  - name: sim1\n"
         "    port: sim\n"
         "    profile: " +
         kSmallBed +
         "\n"
         "    material: pla\n"
         "    window: ping-pong\n"
         "    sim: {time_scale: " +
         std::to_string(time_scale) + ", heat_time_scale: 0}\n";
}

// One command line of a G-code file as the streamer sends it.
struct FileCommand {
  std::uint64_t line = 0;
  std::string text;
  int layer = -1;
};

inline std::vector<FileCommand> file_commands(const std::filesystem::path& gcode) {
  std::ifstream in(gcode);
  std::vector<FileCommand> out;
  int layer = -1;
  std::uint64_t number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.rfind(";LAYER:", 0) == 0) layer = std::stoi(line.substr(7));
    auto text = line.substr(0, line.find(';'));
    while (!text.empty() && (text.back() == ' ' || text.back() == '\r' || text.back() == '\t'))
      text.pop_back();
    if (text.empty() || text[0] == '@') continue;
    out.push_back({number, text, layer});
  }
  return out;
}

inline std::vector<nlohmann::json> read_trace(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);) {
    auto value = nlohmann::json::parse(line, nullptr, false);
    if (!value.is_discarded()) out.push_back(value);
  }
  return out;
}

// The simulator's trace once its last lines are on disk (it flushes every 200 ms).
inline std::vector<nlohmann::json> settled_trace(const std::filesystem::path& path) {
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  return read_trace(path);
}

// How many of `commands` the printer executed in order, host sequences in between allowed:
// all of them when every file command reached it once, in order.
inline std::size_t executed_in_order(const std::vector<nlohmann::json>& trace,
                                     const std::vector<FileCommand>& commands) {
  std::size_t next = 0;
  for (const auto& record : trace)
    if (record["type"] == "cmd" && next < commands.size() && record["cmd"] == commands[next].text)
      ++next;
  return next;
}

// How often the simulator logged the event `name` (boot, reset, ...).
inline int trace_events(const std::vector<nlohmann::json>& trace, const std::string& name) {
  return static_cast<int>(
      std::count_if(trace.begin(), trace.end(), [&](const nlohmann::json& record) {
        return record["type"] == "event" && record["event"] == name;
      }));
}

inline std::filesystem::path plate_gcode(const DaemonFixture& daemon, long long id, int plate) {
  char name[16];
  std::snprintf(name, sizeof name, "%06lld", id);
  return daemon.state() / "jobs" / name / "plates" / ("plate-" + std::to_string(plate) + ".gcode");
}

// The event types in order, without the progress ones (layer, resends, message).
inline std::vector<std::string> milestones(const std::vector<nlohmann::json>& events) {
  std::vector<std::string> out;
  for (const auto& event : events) {
    const std::string type = event["event"];
    if (type == "layer" || type == "resends" || type == "message") continue;
    out.push_back(type);
  }
  return out;
}

inline long long submit(const DaemonFixture& daemon, const std::string& arguments) {
  auto result = daemon.cli("submit " + arguments);
  EXPECT_EQ(result.exit_code, 0) << result.out << result.err;
  auto jobs = daemon.call("job.list")["jobs"];
  return jobs.back()["id"].get<long long>();
}

// A job that waits (status ready) for a printer it cannot reach, saying why in its message.
inline nlohmann::json wait_until_waiting(const DaemonFixture& daemon, long long id) {
  return daemon.wait_job(
      id,
      [](const nlohmann::json& j) {
        return j["status"] == "ready" && !j["message"].get<std::string>().empty();
      },
      std::chrono::seconds(60));
}

}  // namespace zipfab::test

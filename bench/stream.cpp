// bench/stream: streams the same short-segment G-code through `zipfab stream` (credit window and
// ping-pong) and through Printrun's printcore against the same zipfab-sim, at 115200 and 250000
// baud, with and without a 4 ms reply latency, and prints lines per second, the fraction of the
// link's byte capacity used, receive buffer overflows and the ratio zipfab/printcore. Then the
// noise tables (bench/stream_noise.hpp): credit, ping-pong and auto at 0 %, 0.1 % and 2 % line
// noise, and auto over many seeds at 2 % and 0.01 %. Run by hand; never part of ctest.
//
// Then the planner table (bench/stream_planner.hpp): PrusaSlicer's cone from layer 40,
// unsimplified and simplified, streamed for --planner-seconds at time_scale 1 with the planner
// reporting.
//
//   build/bench/stream [--lines N] [--keep DIR] [--seeds N] [--noise-moves N]
//                      [--parallel N] [--time-scale S] [--only throughput|noise|planner]
//                      [--planner-stl FILE] [--planner-from-layer L] [--planner-seconds S]
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench/stream_noise.hpp"
#include "bench/stream_planner.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path binary_dir = ZIPFAB_BINARY_DIR;

// Short segments along arcs of a few millimetres, as the curved teeth of a chain give: every
// line a G1 with X, Y and E, the feed rate only where it changes (as slicers write it).
std::uint64_t write_gcode(const fs::path& path, int lines) {
  std::ofstream out(path);
  out << "; bench/stream: short segments\nG90\nM82\nG92 E0\nG1 F1800\n";
  double e = 0;
  int layer = 0;
  for (int i = 0; i < lines; ++i) {
    if (i % 2000 == 0) {
      out << ";LAYER:" << layer << "\nG1 Z" << 0.2 * (layer + 1) << " F600\nG1 F1800\n";
      ++layer;
    }
    double angle = i * 0.04;
    double radius = 8 + 3 * std::sin(i * 0.013);
    e += 0.012 + 0.0005 * (i % 5);
    out << fmt::format("G1 X{:.3f} Y{:.3f} E{:.5f}\n", 100 + radius * std::cos(angle),
                       100 + radius * std::sin(angle), e);
  }
  out << "M400\n";
  out.close();
  return fs::file_size(path);
}

pid_t spawn(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err) {
  std::cout.flush();
  std::fflush(nullptr);  // the child must not inherit unwritten output
  pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> raw;
    for (auto arg : argv) raw.push_back(::strdup(arg.c_str()));
    raw.push_back(nullptr);
    if (!std::freopen(out.c_str(), "w", stdout)) ::_exit(126);
    if (!std::freopen(err.c_str(), "w", stderr)) ::_exit(126);
    if (!std::freopen("/dev/null", "r", stdin)) ::_exit(126);
    ::execv(raw[0], raw.data());
    ::_exit(127);
  }
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Result {
  bool ok = false;
  double seconds = 0;      // first to last executed command, as the simulator saw them
  std::int64_t lines = 0;  // commands executed
  std::int64_t bytes = 0;  // bytes that reached the firmware
  std::int64_t overflows = 0;
  std::int64_t resends = 0;
  std::string note;
};

// The command line of one host: Printrun's printcore through a small script, or zipfab stream.
std::vector<std::string> host_command(const std::string& host, long baud, const fs::path& link,
                                      const fs::path& gcode, const fs::path& dir) {
  std::vector<std::string> host_argv;
  if (host == "printcore") {
    // Printrun imports with the system interpreter only (BUILD-NOTES.md).
    std::string script =
        "import sys, time\n"
        "from printrun.printcore import printcore\n"
        "from printrun import gcoder\n"
        "p = printcore(sys.argv[1], int(sys.argv[2]))\n"
        "t = time.time()\n"
        "while not p.online and time.time() - t < 20: time.sleep(0.01)\n"
        "if not p.online: sys.exit('printcore: not online')\n"
        "lines = [l.rstrip('\\n') for l in open(sys.argv[3])]\n"
        "p.startprint(gcoder.LightGCode(lines))\n"
        "while p.printing: time.sleep(0.02)\n"
        "time.sleep(0.2)\n"
        "p.disconnect()\n";
    std::ofstream(dir / "printcore_run.py") << script;
    host_argv = {"/usr/bin/python3", (dir / "printcore_run.py").string(), link.string(),
                 std::to_string(baud), gcode.string()};
  } else {
    host_argv = {(binary_dir / "tools" / "zipfab").string(),
                 "stream",
                 gcode.string(),
                 "--port",
                 link.string(),
                 "--printer",
                 "generic-marlin",
                 "--yes",
                 "--set",
                 "serial_baud=" + std::to_string(baud),
                 "--window",
                 host == "zipfab-credit" ? "credit" : "ping-pong"};
  }
  return host_argv;
}

// The simulator's trace: commands executed (first and last time), bytes, overflows, resends.
void read_trace(const fs::path& trace, Result& result, std::optional<double>& first,
                std::optional<double>& last) {
  std::ifstream in(trace);
  std::string line;
  while (std::getline(in, line)) {
    auto value = nlohmann::json::parse(line, nullptr, false);
    if (value.is_discarded()) continue;
    auto type = value.value("type", "");
    if (type == "cmd") {
      double t = value["t_s"].get<double>();
      if (!first) first = t;
      last = t;
      ++result.lines;
    } else if (type == "stats") {
      result.bytes = value["bytes_received"].get<std::int64_t>();
      result.overflows = value["rx_overflows"].get<std::int64_t>();
      result.resends = value["resends_requested"].get<std::int64_t>();
    }
  }
}

// Runs one host against a fresh simulator and reads the simulator's trace.
Result run_host(const std::string& host, long baud, int latency_ms, bool advanced_ok,
                const fs::path& gcode, const fs::path& dir) {
  fs::create_directories(dir);
  auto link = dir / "printer.pty";
  auto trace = dir / "trace.jsonl";
  fs::remove(link);
  std::vector<std::string> sim_argv = {(binary_dir / "tools" / "zipfab-sim").string(),
                                       "--link",
                                       link.string(),
                                       "--trace",
                                       trace.string(),
                                       "--baud",
                                       std::to_string(baud),
                                       "--reply-latency-ms",
                                       std::to_string(latency_ms)};
  if (advanced_ok) sim_argv.push_back("--advanced-ok");
  pid_t sim = spawn(sim_argv, dir / "sim.out", dir / "sim.err");
  for (int i = 0; i < 500 && !fs::exists(link); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::vector<std::string> host_argv = host_command(host, baud, link, gcode, dir);
  pid_t pid = spawn(host_argv, dir / "host.out", dir / "host.err");
  int code = wait_for(pid);
  ::kill(sim, SIGTERM);
  wait_for(sim);

  Result result;
  std::optional<double> first, last;
  read_trace(trace, result, first, last);
  result.ok = code == 0 && first && last && *last > *first;
  if (first && last) result.seconds = *last - *first;
  if (code != 0)
    result.note = fmt::format("host exit {}; see {}", code, (dir / "host.err").string());
  return result;
}

void throughput_table(int lines, const fs::path& dir) {
  auto gcode = dir / "segments.gcode";
  auto size = write_gcode(gcode, lines);
  std::cout << fmt::format("bench/stream: {} short segments ({} bytes) through zipfab-sim\n\n",
                           lines, size);
  std::cout << fmt::format("{:>7} {:>7} {:<14} {:>9} {:>9} {:>10} {:>9} {:>9}\n", "baud", "latency",
                           "host", "lines/s", "time s", "link used", "overflow", "resends");
  for (auto [baud, latency_ms] : {std::pair{115200L, 0}, {115200L, 4}, {250000L, 0}}) {
    std::optional<double> printcore_rate;
    for (std::string host : {"printcore", "zipfab-ping", "zipfab-credit"}) {
      bool advanced = host == "zipfab-credit";
      auto result = run_host(host, baud, latency_ms, advanced, gcode,
                             dir / fmt::format("{}-{}-{}", host, baud, latency_ms));
      double rate = result.seconds > 0 ? result.lines / result.seconds : 0;
      double capacity = baud / 10.0;  // 8N1: 10 bits per byte
      double used = result.seconds > 0 ? result.bytes / result.seconds / capacity : 0;
      if (host == "printcore" && result.ok) printcore_rate = rate;
      std::string ratio = printcore_rate && host != "printcore"
                              ? fmt::format("  zipfab/printcore {:.2f}", rate / *printcore_rate)
                              : "";
      std::cout << fmt::format(
          "{:>7} {:>5} ms {:<14} {:>9.0f} {:>9.2f} {:>9.1f}% {:>9} {:>9}{}{}\n", baud, latency_ms,
          host, rate, result.seconds, used * 100, result.overflows, result.resends, ratio,
          result.ok ? "" : "  FAILED: " + result.note);
      std::cout.flush();
    }
  }
  std::cout << "\nlink used: bytes that reached the firmware / (baud / 10) over the time from the "
               "first to the last executed command. Goal: >= 95 % with the credit window, 0 "
               "overflows.\n";
}

std::string noise_row(const std::string& window, double noise, std::uint64_t seed,
                      const zipfab::bench::NoiseFigures& f) {
  double credit =
      f.lines_sent ? 100.0 * static_cast<double>(f.lines_credit) / static_cast<double>(f.lines_sent)
                   : 0;
  return fmt::format(
      "{:<9} {:>6.2f}% {:>5} {:>7} {:>6} {:>8} {:>6}/{:<6} {:>8} {:>5}/{:<5} {:>6} "
      "{:>7.1f}% {:>7.1f}{}",
      window, noise * 100, seed, f.resend_requests, f.tails, f.tail_commands, f.moves_twice_first,
      f.moves_twice_later, f.in_order ? "yes" : "NO", f.strays_seen, f.strays_sent, f.stray_pauses,
      credit, f.seconds, f.done ? "" : "  NOT DONE: " + f.message);
}

const char* kNoiseHeader =
    "window     noise  seed resends  tails commands  twice: 1st/later in order strays "
    "seen/sent pauses  credit  time s";

void noise_tables(int seeds, int moves, std::size_t parallel, double time_scale,
                  const fs::path& dir) {
  using zipfab::bench::NoiseCase;
  using zipfab::printer::WindowMode;
  std::cout << fmt::format(
      "\nNoise: Marlin 2 rule (unnumbered lines run unchecked), 115200 baud paced, 4 ms reply "
      "latency, a 1-3 ms main loop, 0.2 % lost oks, moves of {:.1f} ms (--time-scale {}); the "
      "operator resumes every stray pause.\n",
      200 * time_scale, time_scale);
  std::cout << "tails: lines the firmware ran without a number; commands: of them G/M/T; twice: "
               "extruding moves run a second time (out of order), cut by the first error's flush "
               "or a later one; strays: acknowledgements the host reported / oks the firmware "
               "sent for them.\n\n";
  std::vector<NoiseCase> cases;
  std::vector<std::string> names;
  for (auto [name, window] : {std::pair{"credit", WindowMode::credit},
                              {"ping-pong", WindowMode::ping_pong},
                              {"auto", WindowMode::automatic}}) {
    for (double noise : {0.0, 0.001, 0.02}) {
      for (std::uint64_t seed : {7, 8}) {
        cases.push_back({window, noise, 0.002, seed, 4000, time_scale});
        names.push_back(name);
      }
    }
  }
  auto figures = zipfab::bench::run_noise_cases(cases, dir / "table", parallel);
  std::cout << "4,000 extruding moves per run\n" << kNoiseHeader << "\n";
  for (std::size_t i = 0; i < cases.size(); ++i)
    std::cout << noise_row(names[i], cases[i].corrupt_rate, cases[i].seed, figures[i]) << "\n";
  for (double noise : {0.02, 0.0001}) {
    std::vector<NoiseCase> many;
    for (int seed = 1; seed <= seeds; ++seed)
      many.push_back({WindowMode::automatic, noise, 0.002, static_cast<std::uint64_t>(seed), moves,
                      time_scale});
    auto results =
        zipfab::bench::run_noise_cases(many, dir / fmt::format("auto-{}", noise), parallel);
    std::cout << fmt::format("\nauto, {} % noise, {} extruding moves per run\n", noise * 100, moves)
              << kNoiseHeader << "\n";
    std::size_t later = 0, lost = 0, sent = 0, credit = 0;
    bool all = true;
    for (std::size_t i = 0; i < many.size(); ++i) {
      const auto& f = results[i];
      std::cout << noise_row("auto", noise, many[i].seed, f) << "\n";
      later += f.moves_twice_later;
      lost += f.strays_sent - std::min(f.strays_sent, f.strays_seen);
      sent += f.lines_sent;
      credit += f.lines_credit;
      all = all && f.in_order && f.done;
    }
    std::cout << fmt::format(
        "  all done and in order: {}; moves twice after a first error's flush: {}; strays "
        "missed: {}; lines sent in credit: {:.1f} %\n",
        all ? "yes" : "NO", later, lost, sent ? 100.0 * credit / sent : 0.0);
    std::cout.flush();
  }
}

}  // namespace

int main(int argc, char** argv) {
  int lines = 8000, seeds = 10, noise_moves = 20000;
  std::size_t parallel = 5;
  double time_scale = 0;
  std::string only;
  fs::path dir = fs::temp_directory_path() / "zipfab-bench-stream";
  fs::path planner_stl = "/usr/share/PrusaSlicer/shapes/cone.stl";
  double planner_seconds = 60;
  int planner_from_layer = 40;
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string key = argv[i];
    if (key == "--lines") lines = std::atoi(argv[i + 1]);
    if (key == "--keep") dir = argv[i + 1];
    if (key == "--seeds") seeds = std::atoi(argv[i + 1]);
    if (key == "--noise-moves") noise_moves = std::atoi(argv[i + 1]);
    if (key == "--parallel")
      parallel = static_cast<std::size_t>(std::max(1, std::atoi(argv[i + 1])));
    if (key == "--only") only = argv[i + 1];
    if (key == "--time-scale") time_scale = std::atof(argv[i + 1]);
    if (key == "--planner-stl") planner_stl = argv[i + 1];
    if (key == "--planner-seconds") planner_seconds = std::atof(argv[i + 1]);
    if (key == "--planner-from-layer") planner_from_layer = std::atoi(argv[i + 1]);
  }
  fs::remove_all(dir);
  fs::create_directories(dir);
  if (only.empty() || only == "throughput") throughput_table(lines, dir);
  if (only.empty() || only == "noise") noise_tables(seeds, noise_moves, parallel, time_scale, dir);
  if (only.empty() || only == "planner")
    zipfab::bench::planner_table(fs::path(ZIPFAB_BINARY_DIR) / "tools" / "zipfab", planner_stl,
                                 planner_from_layer, planner_seconds, dir / "planner");
  return 0;
}

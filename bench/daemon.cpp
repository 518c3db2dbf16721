// bench/daemon: zipfabd's latencies. (1) Control-socket round trips with ControlClient:
// daemon.info and printer.status on an open connection, and connect + daemon.info + close.
// (2) The delay from `zipfab resume` (and from a direct job.resume call) to the resume's return
// move reaching the printer, at every one of a G-code job's mesh pauses; goal: under 50 ms.
// The simulated printer runs inside this process, so every executed command carries the time
// the simulator executed it (SimPrinter::started_at() + TraceEntry::t_s, steady clock).
// Run by hand; never part of ctest.
//
// (3) The same over the web page's WebSocket: round trips, and the button press (job.resume on
// /ws) to the return move; and zipfabd's event-loop CPU with N WebSocket clients subscribed
// while a plate prints; goal: under 5 % of one core.
//
//   build/bench/daemon [--runs N] [--bauds 0,115200] [--log-level info] [--keep DIR]
//                      [--zipfab PATH] [--zipfabd PATH] [--crowds 0,10,100,500,1000] [--window S]
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_process.hpp"
#include "bench/daemon_report.hpp"
#include "bench/daemon_web.hpp"
#include "daemon/control_client.hpp"
#include "printer/sim/sim_printer.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using zipfab::bench::DaemonProcess;
using zipfab::bench::last_lines;
using zipfab::bench::ms_between;
using zipfab::bench::print_header;
using zipfab::bench::print_row;
using zipfab::bench::read_text;
using zipfab::bench::Summary;
using zipfab::daemon::ControlClient;

namespace {

const fs::path binary_dir = ZIPFAB_BINARY_DIR;

// A G-code job with `pauses` mesh pauses: one per layer, after every layer but the last. Each
// layer is a square of four extrusions; the pause marker is the line the slicer writes.
void write_gcode(const fs::path& path, int pauses) {
  std::ofstream out(path);
  out << "; bench/daemon: " << pauses << " mesh pauses\n"
      << "G90\nM83\nM140 S60\nM104 S215\nG28\nM190 S60\nM109 S215\nG92 E0\n";
  for (int layer = 0; layer <= pauses; ++layer) {
    const double z_mm = 0.2 * (layer + 1);
    const double offset_mm = (layer % 10) * 0.5;  // every layer starts somewhere else
    out << fmt::format(";LAYER:{}\n;Z:{:.1f}\nG1 Z{:.1f} F720\n", layer, z_mm, z_mm)
        << fmt::format("G0 X{:.1f} Y{:.1f} F9000\n", 100 + offset_mm, 100 + offset_mm)
        << fmt::format("G1 X{:.1f} Y{:.1f} E0.8 F1500\n", 120 + offset_mm, 100 + offset_mm)
        << fmt::format("G1 X{:.1f} Y{:.1f} E0.8\n", 120 + offset_mm, 120 + offset_mm)
        << fmt::format("G1 X{:.1f} Y{:.1f} E0.8\n", 100 + offset_mm, 120 + offset_mm)
        << fmt::format("G1 X{:.1f} Y{:.1f} E0.8\n", 100 + offset_mm, 100 + offset_mm);
    if (layer < pauses) out << fmt::format("@pause mesh layer={} z={:.3f}\n", layer, z_mm);
  }
  out << "M104 S0\nM140 S0\nM84\n";
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

struct Options {
  int runs = 100;
  std::vector<long> bauds = {0, 115200};
  std::string log_level = "info";
  fs::path keep;
  fs::path zipfab = binary_dir / "tools" / "zipfab";
  fs::path zipfabd = binary_dir / "daemon" / "zipfabd";
  std::vector<int> crowds = {0, 10, 100, 500, 1000};  // WebSocket clients while printing
  double window_s = 10;                               // each crowd's measuring window
};

// How a pause is confirmed: the CLI, a job.resume on the socket, or the page's button (/ws).
enum class Way { cli, socket, web };

// The figures of one daemon + simulator set-up.
struct Setup {
  long baud = 0;
  std::vector<double> info_ms, status_ms, connect_ms, fsync_ms, cli_help_ms, true_ms;
  std::vector<double> cli_delay_ms, cli_wall_ms, cli_first_line_ms;
  std::vector<double> direct_delay_ms, direct_call_ms, direct_first_line_ms;
  std::vector<double> ws_info_ms, ws_status_ms;
  std::vector<double> ws_delay_ms, ws_call_ms, ws_first_line_ms;
  std::vector<double> return_after_first_ms;  // first resume line -> return move (every way)
  std::vector<zipfab::bench::CrowdLoad> crowds;
  int wrong_return_moves = 0;  // the first XY move was not to the paused XY
  int cli_failures = 0;
  std::string cli_failure;
  double load_at_start[3] = {0, 0, 0};
};

// The next journal event of `job` named one of `names`; fails on an event that ends the job.
nlohmann::json wait_event(ControlClient& events, long long job,
                          const std::vector<std::string>& names, const DaemonProcess& daemon) {
  const auto deadline = Clock::now() + std::chrono::seconds(120);
  while (Clock::now() < deadline) {
    auto message = events.next_notification(std::chrono::milliseconds(500));
    if (!message || (*message)["method"] != "notify.event") continue;
    const auto& event = (*message)["params"];
    if (event.value("job", 0LL) != job) continue;
    const std::string name = event.value("event", "");
    if (std::find(names.begin(), names.end(), name) != names.end()) return event;
    if (name == "failed" || name == "cancelled" || name == "interrupted") {
      throw std::runtime_error(
          fmt::format("job {} {}: {}\n{}", job, name, event.dump(), last_lines(daemon.log(), 20)));
    }
  }
  throw std::runtime_error(fmt::format("no {} event of job {} within 120 s\n{}", names.front(), job,
                                       last_lines(daemon.log(), 20)));
}

// What the simulator executed after a resume at t0: the first command, and the first G0/G1
// with X or Y (the return move).
struct ResumeTrace {
  std::optional<Clock::time_point> first_line;
  std::optional<Clock::time_point> return_move;
  bool return_to_pause_xy = false;
};

ResumeTrace find_resume(const zipfab::printer::sim::SimPrinter& sim, std::size_t from,
                        Clock::time_point t0, double pause_x, double pause_y) {
  const auto started = sim.started_at();
  const auto entries = sim.executed();
  ResumeTrace trace;
  for (std::size_t i = from; i < entries.size(); ++i) {
    const auto& entry = entries[i];
    const auto at = started + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(entry.t_s));
    if (at < t0) continue;  // the end of the park sequence, executed before the resume
    if (!trace.first_line) trace.first_line = at;
    const auto& command = entry.command;
    const bool move = command.starts_with("G0 ") || command.starts_with("G1 ");
    if (move &&
        (command.find('X') != std::string::npos || command.find('Y') != std::string::npos)) {
      trace.return_move = at;
      trace.return_to_pause_xy =
          std::abs(entry.x - pause_x) < 0.01 && std::abs(entry.y - pause_y) < 0.01;
      break;
    }
  }
  return trace;
}

// Append + fsync of a journal-sized line in the state directory: what each "confirmed" and
// "resumed" event costs the daemon before it tells the streamer.
std::vector<double> measure_fsync(const fs::path& dir, int runs) {
  std::vector<double> sample;
  const fs::path path = dir / "fsync-probe.jsonl";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return sample;
  const std::string line(200, 'x');
  for (int i = 0; i < runs; ++i) {
    const auto start = Clock::now();
    const bool ok = ::write(fd, (line + "\n").data(), line.size() + 1) ==
                        static_cast<ssize_t>(line.size() + 1) &&
                    ::fsync(fd) == 0;
    if (ok) sample.push_back(ms_between(start, Clock::now()));
  }
  ::close(fd);
  fs::remove(path);
  return sample;
}

// The socket answers, then the printer has been connected (handshake done).
std::unique_ptr<ControlClient> connect_when_idle(DaemonProcess& daemon, const fs::path& socket) {
  std::unique_ptr<ControlClient> calls;
  for (auto deadline = Clock::now() + std::chrono::seconds(20); !calls;) {
    if (daemon.exited())
      throw std::runtime_error("zipfabd exited at start:\n" + read_text(daemon.log()));
    try {
      calls = std::make_unique<ControlClient>(socket);
      calls->call("daemon.info");
    } catch (const std::exception&) {
      calls.reset();
      if (Clock::now() > deadline)
        throw std::runtime_error("zipfabd did not answer within 20 s:\n" + read_text(daemon.log()));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  for (auto deadline = Clock::now() + std::chrono::seconds(20);;) {
    auto status = calls->call("printer.status");
    if (status.value("state", "") == "idle") break;
    if (Clock::now() > deadline)
      throw std::runtime_error("the printer did not become idle within 20 s: " + status.dump());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return calls;
}

// The job waits for the mesh and nothing else happens: the daemon only answers.
void measure_round_trips(Setup& setup, ControlClient& calls, const Options& options,
                         const fs::path& dir, const fs::path& socket, const fs::path& state) {
  for (int i = 0; i < options.runs; ++i) {
    auto start = Clock::now();
    calls.call("daemon.info");
    auto middle = Clock::now();
    calls.call("printer.status");
    auto end = Clock::now();
    {
      ControlClient fresh(socket);
      fresh.call("daemon.info");
    }
    auto closed = Clock::now();
    setup.info_ms.push_back(ms_between(start, middle));
    setup.status_ms.push_back(ms_between(middle, end));
    setup.connect_ms.push_back(ms_between(end, closed));
  }
  setup.fsync_ms = measure_fsync(state, options.runs);
  // The CLI's start-up alone: the share of `zipfab resume` that is not the daemon's.
  for (int i = 0; i < options.runs && fs::exists(options.zipfab); ++i) {
    auto result = zipfab::bench::ProcessRun::run({options.zipfab.string(), "--help"},
                                                 (dir / "help.out").string(),
                                                 (dir / "help.err").string(), 30);
    if (result.ok()) setup.cli_help_ms.push_back(result.wall_s * 1000);
  }
  // ... and what any process costs to start from here.
  for (int i = 0; i < options.runs; ++i) {
    auto result = zipfab::bench::ProcessRun::run({"/bin/true"}, (dir / "help.out").string(),
                                                 (dir / "help.err").string(), 30);
    if (result.ok()) setup.true_ms.push_back(result.wall_s * 1000);
  }
  fs::remove(dir / "help.out");
  fs::remove(dir / "help.err");
}

// `zipfab resume --yes`, timed from its start (t0) to its exit (returned); false when it failed.
bool resume_by_cli(Setup& setup, const Options& options, const fs::path& dir,
                   const fs::path& socket, std::size_t index, Clock::time_point& t0,
                   Clock::time_point& returned) {
  const auto out = dir / fmt::format("resume-{}.out", index);
  const auto err = dir / fmt::format("resume-{}.err", index);
  t0 = Clock::now();
  auto result = zipfab::bench::ProcessRun::run(
      {options.zipfab.string(), "resume", "--yes", "--socket", socket.string()}, out.string(),
      err.string(), 30);
  returned = Clock::now();
  if (!result.ok()) {
    ++setup.cli_failures;
    setup.cli_failure = result.describe(30) + ": " + last_lines(err, 3);
    return false;
  }
  fs::remove(out);
  fs::remove(err);
  return true;
}

// job.resume over the socket or the page's WebSocket, timed from the call (t0) to its answer
// (returned).
bool resume_by_call(Way way, ControlClient& calls, zipfab::bench::WebSocketCaller& page,
                    long long job, Clock::time_point& t0, Clock::time_point& returned) {
  const nlohmann::json params = {{"job", job}, {"confirm", "mesh-placed"}};
  t0 = Clock::now();
  if (way == Way::web)
    page.call("job.resume", params);
  else
    calls.call("job.resume", params);
  returned = Clock::now();
  return true;
}

void write_config(const fs::path& config, const fs::path& state, const fs::path& socket,
                  const std::string& port) {
  std::ofstream(config) << "state_dir: " << state.string() << "\n"
                        << "socket: " << socket.string() << "\n"
                        << "group: \"\"\n"
                        << "printers:\n"
                        << "  - name: bench\n"
                        << "    port: " << port << "\n"
                        << "    profile: prusa-mk4\n"
                        << "    material: pla\n"
                        << "    window: ping-pong\n"
                        << "http:\n  listen: 127.0.0.1:0\n";
}

// The return move in the simulator's trace, timed from the resume's start.
void record_resume(Setup& setup, zipfab::printer::sim::SimPrinter& sim, std::size_t executed_before,
                   int pause, double pause_x, double pause_y, Way way, Clock::time_point t0,
                   Clock::time_point returned) {
  std::optional<ResumeTrace> trace;
  for (auto deadline = Clock::now() + std::chrono::seconds(30); Clock::now() < deadline;) {
    trace = find_resume(sim, executed_before, t0, pause_x, pause_y);
    if (trace->return_move) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!trace || !trace->return_move)
    throw std::runtime_error(fmt::format("pause {}: no return move within 30 s", pause));
  if (!trace->return_to_pause_xy) ++setup.wrong_return_moves;
  const double delay = ms_between(t0, *trace->return_move);
  const double first = ms_between(t0, *trace->first_line);
  setup.return_after_first_ms.push_back(ms_between(*trace->first_line, *trace->return_move));
  if (way == Way::cli) {
    setup.cli_delay_ms.push_back(delay);
    setup.cli_first_line_ms.push_back(first);
    setup.cli_wall_ms.push_back(ms_between(t0, returned));
  } else if (way == Way::web) {
    setup.ws_delay_ms.push_back(delay);
    setup.ws_first_line_ms.push_back(first);
    setup.ws_call_ms.push_back(ms_between(t0, returned));
  } else {
    setup.direct_delay_ms.push_back(delay);
    setup.direct_first_line_ms.push_back(first);
    setup.direct_call_ms.push_back(ms_between(t0, returned));
  }
}

Setup run_setup(const Options& options, long baud, const fs::path& dir, bool round_trips,
                bool crowds) {
  Setup setup;
  setup.baud = baud;
  getloadavg(setup.load_at_start, 3);
  fs::create_directories(dir);
  const fs::path state = dir / "state";
  const fs::path socket = dir / "zipfabd.sock";
  const fs::path config = dir / "zipfabd.yaml";
  const fs::path gcode = dir / "pauses.gcode";
  const int pauses = 3 * options.runs;  // the CLI, the socket and the page take turns
  write_gcode(gcode, pauses);

  zipfab::printer::sim::SimOptions sim_options;
  sim_options.time_scale = 0;
  sim_options.heat_time_scale = 0;
  sim_options.baud = baud;
  sim_options.record_in_memory = true;
  zipfab::printer::sim::SimPrinter sim(sim_options);
  sim.start();

  write_config(config, state, socket, sim.slave_path());
  const std::string key = zipfab::bench::make_web_key(options.zipfab, config, dir);
  DaemonProcess daemon(options.zipfabd, config, options.log_level, dir / "zipfabd.log");

  std::unique_ptr<ControlClient> calls = connect_when_idle(daemon, socket);
  ControlClient events(socket);
  events.subscribe();
  const std::string web = calls->call("daemon.info")["http"].at(0).get<std::string>();
  zipfab::bench::WebSocketCaller page(web, key);
  auto submitted = calls->call("job.submit", {{"path", gcode.string()}});
  const long long job = submitted.at("job").at("id").get<long long>();

  const bool have_cli = fs::exists(options.zipfab);
  std::size_t cli_index = 0;
  for (int pause = 0; pause < pauses; ++pause) {
    auto paused = wait_event(events, job, {"paused"}, daemon);
    const double pause_x = paused["position"].value("x", 0.0);
    const double pause_y = paused["position"].value("y", 0.0);

    if (pause == 0 && round_trips) {
      measure_round_trips(setup, *calls, options, dir, socket, state);
      zipfab::bench::measure_web_round_trips(page, options.runs, setup.ws_info_ms,
                                             setup.ws_status_ms);
    }
    const Way way = pause % 3 == 0 ? (have_cli ? Way::cli : Way::socket)
                                   : (pause % 3 == 1 ? Way::socket : Way::web);
    const std::size_t executed_before = sim.executed().size();
    Clock::time_point t0, returned;
    const bool resumed = way == Way::cli
                             ? resume_by_cli(setup, options, dir, socket, cli_index++, t0, returned)
                             : resume_by_call(way, *calls, page, job, t0, returned);
    if (!resumed) {  // the CLI failed: resume directly (if it did not), and do not count this
      try {
        calls->call("job.resume", {{"job", job}, {"confirm", "mesh-placed"}});
      } catch (const zipfab::daemon::RpcError&) {  // it had resumed before it failed
      }
      continue;
    }

    // The next pause (or the end) comes long after the return move: then read the trace.
    wait_event(events, job, {"resumed"}, daemon);
    record_resume(setup, sim, executed_before, pause, pause_x, pause_y, way, t0, returned);
  }
  wait_event(events, job, {"done"}, daemon);
  if (crowds)
    setup.crowds = zipfab::bench::measure_crowds(options.crowds, options.window_s, *calls, web, key,
                                                 daemon.pid(), dir);
  daemon.stop();
  sim.stop();
  if (!have_cli) setup.cli_failure = "missing: " + options.zipfab.string();
  return setup;
}

Options parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (key == "--help" || key == "-h") {
      std::cout
          << "usage: bench/daemon [--runs N] [--bauds 0,115200] [--log-level LEVEL] "
             "[--keep DIR] [--zipfab PATH] [--zipfabd PATH] [--crowds 0,10,100] [--window S]\n";
      std::exit(0);
    }
    if (i + 1 >= argc) {
      std::cerr << "bench/daemon: " << key << " needs a value (see --help)\n";
      std::exit(2);
    }
    const std::string value = argv[++i];
    if (key == "--runs") {
      options.runs = std::atoi(value.c_str());
    } else if (key == "--bauds") {
      options.bauds.clear();
      std::stringstream list(value);
      for (std::string item; std::getline(list, item, ',');)
        options.bauds.push_back(std::atol(item.c_str()));
    } else if (key == "--log-level") {
      options.log_level = value;
    } else if (key == "--keep") {
      options.keep = value;
    } else if (key == "--zipfab") {
      options.zipfab = value;
    } else if (key == "--zipfabd") {
      options.zipfabd = value;
    } else if (key == "--crowds") {
      options.crowds.clear();
      std::stringstream list(value);
      for (std::string item; std::getline(list, item, ',');)
        options.crowds.push_back(std::atoi(item.c_str()));
    } else if (key == "--window") {
      options.window_s = std::atof(value.c_str());
    } else {
      std::cerr << "bench/daemon: unknown option " << key << " (see --help)\n";
      std::exit(2);
    }
  }
  if (options.runs < 1 || options.bauds.empty()) {
    std::cerr << "bench/daemon: --runs must be at least 1 and --bauds must name a baud rate\n";
    std::exit(2);
  }
  return options;
}

}  // namespace

// The round trips, measured at the first set-up's first pause.
void print_round_trips(const Setup& setup) {
  std::cout << "Control socket round trips (job paused for the mesh, daemon otherwise "
               "idle):\n";
  print_header();
  print_row("daemon.info, open connection", setup.info_ms);
  print_row("printer.status, open connection", setup.status_ms);
  print_row("connect + daemon.info + close", setup.connect_ms);
  print_row("WebSocket daemon.info, open connection", setup.ws_info_ms);
  print_row("WebSocket printer.status, open connection", setup.ws_status_ms);
  print_row("append 200 B + fsync in the state dir", setup.fsync_ms);
  print_row("zipfab --help: process wall time (start-up)", setup.cli_help_ms);
  print_row("/bin/true: process wall time (fork + exec)", setup.true_ms);
  std::cout << "\n";
}

// Each way's delay from the confirmation to the return move.
void print_resumes(const Setup& setup, long baud) {
  std::cout << fmt::format(
      "Resume to the return move reaching the printer, sim baud {} (load at start {:.2f}); "
      "goal < 50 ms:\n",
      baud == 0 ? std::string("0 (no byte delay)") : std::to_string(baud), setup.load_at_start[0]);
  print_header();
  print_row("zipfab resume --yes: to the return move", setup.cli_delay_ms, setup.cli_failure);
  print_row("zipfab resume --yes: to the first resume line", setup.cli_first_line_ms);
  print_row("zipfab resume --yes: process wall time", setup.cli_wall_ms);
  print_row("job.resume call: to the return move", setup.direct_delay_ms);
  print_row("job.resume call: to the first resume line", setup.direct_first_line_ms);
  print_row("job.resume call: round trip", setup.direct_call_ms);
  print_row("page's button (/ws job.resume): to the return move", setup.ws_delay_ms);
  print_row("page's button: to the first resume line", setup.ws_first_line_ms);
  print_row("page's button: WebSocket round trip", setup.ws_call_ms);
  print_row("first resume line (M109) to the return move", setup.return_after_first_ms);
  if (setup.cli_failures > 0)
    std::cout << fmt::format("zipfab resume failed {} times; last: {}\n", setup.cli_failures,
                             setup.cli_failure);
  if (setup.wrong_return_moves > 0)
    std::cout << fmt::format("{} first moves did not go to the paused XY\n",
                             setup.wrong_return_moves);
  const auto cli = Summary::of(setup.cli_delay_ms);
  if (cli.count > 0)
    std::cout << fmt::format("goal (median < 50 ms via zipfab resume): {} ({:.1f} ms)\n",
                             cli.median_ms < 50 ? "met" : "NOT MET", cli.median_ms);
  const auto press = Summary::of(setup.ws_delay_ms);
  if (press.count > 0)
    std::cout << fmt::format("goal (median < 50 ms from the page's button): {} ({:.1f} ms)\n",
                             press.median_ms < 50 ? "met" : "NOT MET", press.median_ms);
}

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  ::signal(SIGPIPE, SIG_IGN);
  zipfab::bench::raise_file_limit();  // a thousand WebSockets
  fs::path dir = options.keep;
  if (dir.empty()) {
    std::string pattern = (fs::temp_directory_path() / "zipfab-bench-daemon-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) {
      std::cerr << "bench/daemon: cannot create a temporary directory\n";
      return 1;
    }
    dir = pattern;
  } else {
    fs::create_directories(dir);
  }

  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  std::cout << fmt::format(
      "bench/daemon: zipfabd {} with an in-process simulated prusa-mk4 (instant motion and "
      "heating), {} runs each\nload average at start {:.2f} {:.2f} {:.2f} on {} CPUs; work "
      "dir {}\n\n",
      options.zipfabd.string(), options.runs, load[0], load[1], load[2],
      std::thread::hardware_concurrency(), dir.string());

  int code = 0;
  bool first = true;
  for (long baud : options.bauds) {
    try {
      const auto setup = run_setup(options, baud, dir / fmt::format("baud-{}", baud),
                                   /*round_trips=*/first, /*crowds=*/baud == options.bauds.back());
      if (first) print_round_trips(setup);
      print_resumes(setup, baud);
      if (!setup.crowds.empty()) zipfab::bench::print_crowds(setup.crowds, options.window_s, baud);
      std::cout << "\n";
    } catch (const std::exception& error) {
      std::cout << fmt::format("baud {}: FAILED: {}\n\n", baud, error.what());
      code = 1;
    }
    first = false;
  }
  double end_load[3] = {0, 0, 0};
  getloadavg(end_load, 3);
  std::cout << fmt::format("load average at the end {:.2f} {:.2f} {:.2f}\n", end_load[0],
                           end_load[1], end_load[2]);
  if (options.keep.empty()) fs::remove_all(dir);
  return code;
}

// NoiseBench: the streamer against the simulated printer on a noisy, paced line with Marlin 2's
// rule (an unnumbered line runs unchecked), for bench/stream: how many tails of flushed lines
// ran, how many were moves run twice, whether every file command ran once in order, and
// whether the host caught every stray acknowledgement. Header-only: every bench/*.cpp becomes
// its own program.
#pragma once

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "printer/link.hpp"
#include "printer/sim/sim_printer.hpp"
#include "printer/streamer.hpp"
#include "profiles/settings.hpp"

namespace zipfab::bench {

struct NoiseCase {
  printer::WindowMode window = printer::WindowMode::automatic;
  double corrupt_rate = 0.02;
  double drop_ok_rate = 0.002;
  std::uint64_t seed = 7;
  int moves = 4000;
  double time_scale = 0;  // 0: instant moves, the link is the limit; 0.05: 10 ms each
};

struct NoiseFigures {
  bool done = false;
  std::string message;
  std::uint64_t resend_requests = 0;
  std::size_t tails = 0;              // lines run without a number
  std::size_t tail_commands = 0;      // of those, G/M/T commands
  std::size_t moves_twice_first = 0;  // extruding moves run twice, from the first error's flush
  std::size_t moves_twice_later = 0;  // ... from a later one
  bool in_order = false;              // every file command once, in order, by its number
  std::size_t strays_seen = 0;        // stray acknowledgements the host reported
  std::size_t strays_sent = 0;        // oks the firmware sent for unnumbered lines
  std::size_t stray_pauses = 0;
  std::uint64_t lines_sent = 0, lines_credit = 0;
  double seconds = 0;
};

// The operator: resumes every pause (after looking at the part).
class NoiseObserver : public printer::StreamerObserver {
 public:
  std::atomic<printer::Streamer*> streamer{nullptr};
  std::atomic<std::size_t> strays{0}, stray_pauses{0};
  void on_paused(const printer::PauseEvent& event) override {
    if (event.reason == printer::PauseReason::stray_command) ++stray_pauses;
    if (auto* s = streamer.load()) s->resume();
  }
  void on_stray(const printer::StrayCommand&) override { ++strays; }
};

// 1 mm segments at 5 mm/s (200 ms each on a printer; the simulator's time scale shortens them).
inline std::vector<std::string> noise_gcode(const std::filesystem::path& path, int moves) {
  std::vector<std::string> commands = {"G90", "M82", "G92 E0", "G1 Z0.3 F600"};
  std::ofstream out(path);
  out << ";LAYER:0\n";
  for (const auto& c : commands) out << c << "\n";
  double e = 0;
  for (int i = 0; i < moves; ++i) {
    double angle = i * 0.05;
    e += 0.02 + 0.001 * (i % 7);
    commands.push_back(fmt::format("G1 X{:.3f} Y{:.3f} E{:.5f} F300", 100 + 20 * std::cos(angle),
                                   100 + 20 * std::sin(angle), e));
    out << commands.back() << "\n";
  }
  commands.push_back("M400");
  out << "M400\n";
  return commands;
}

inline bool is_g_m_t(const std::string& c) {
  return c.size() >= 2 && (c[0] == 'G' || c[0] == 'M' || c[0] == 'T') &&
         std::isdigit(static_cast<unsigned char>(c[1]));
}

inline bool is_host_own(const std::string& c) {
  for (const char* word : {"M110", "M115", "M155", "M105"})
    if (c.rfind(word, 0) == 0) return true;
  return false;
}

inline NoiseFigures run_noise_case(const NoiseCase& c, const std::filesystem::path& dir) {
  namespace sim = printer::sim;
  std::filesystem::create_directories(dir);
  const auto gcode = dir / "segments.gcode";
  const auto commands = noise_gcode(gcode, c.moves);
  auto o = sim::SimOptions::usb_board();
  o.time_scale = c.time_scale;
  o.corrupt_rate = c.corrupt_rate;
  o.drop_ok_rate = c.drop_ok_rate;
  o.seed = c.seed;
  sim::SimPrinter printer_sim(o);
  printer_sim.start();
  auto settings = profiles::Settings::defaults();
  auto options = printer::StreamerOptions::from_settings(settings);
  options.window = c.window;
  options.reply_timeout_s = 0.5;
  options.probe_timeout_s = 1;
  options.probe_attempts = 8;
  options.boot_quiet_s = 0.3;
  options.resume_when_responding = true;
  NoiseObserver observer;
  NoiseFigures f;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    auto link = printer::Link::open(printer_sim.slave_path(), 115200);
    printer::Streamer streamer(*link, settings, options, &observer);
    observer.streamer = &streamer;
    streamer.prepare(gcode);
    streamer.connect();
    auto job = streamer.run();
    f.done = job.state == printer::JobState::done;
    f.message = job.message;
    f.resend_requests = job.resend_requests;
    f.lines_sent = job.lines_sent;
    f.lines_credit = job.lines_sent_credit;
  } catch (const std::exception& error) {
    f.message = error.what();
  }
  f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  printer_sim.stop();
  const auto trace = printer_sim.executed();
  const auto events = printer_sim.events();
  std::vector<double> errors;  // when lines were corrupted
  std::size_t dropped_unnumbered = 0;
  for (const auto& event : events) {
    if (event.event == "corrupted") errors.push_back(event.t_s);
    if (event.event == "dropped_ok" && !event.line) ++dropped_unnumbered;
  }
  // In order: the numbered commands hold the file's in order (pauses add their park and resume
  // sequences between them) and no number ran twice.
  std::size_t k = 0;  // file commands found so far
  std::int64_t last_n = -1;
  f.in_order = true;
  for (const auto& entry : trace) {
    if (entry.line_number) {
      if (is_host_own(entry.command)) continue;
      if (*entry.line_number <= last_n) f.in_order = false;
      last_n = *entry.line_number;
      if (k < commands.size() && entry.command == commands[k]) ++k;
      continue;
    }
    ++f.tails;
    if (!is_g_m_t(entry.command)) continue;
    ++f.tail_commands;
    if (entry.command.rfind("G1 ", 0) == 0 && entry.command.find(" E") != std::string::npos) {
      // The flush that cut it is the last corruption before it.
      std::size_t before = 0;
      while (before < errors.size() && errors[before] <= entry.t_s) ++before;
      (before <= 1 ? f.moves_twice_first : f.moves_twice_later) += 1;
    }
  }
  if (k != commands.size()) f.in_order = false;
  f.strays_seen = observer.strays;
  f.strays_sent = f.tails - std::min(f.tails, dropped_unnumbered);
  f.stray_pauses = observer.stray_pauses;
  return f;
}

// Runs the cases `parallel` at a time: each is paced by its link and mostly waits.
inline std::vector<NoiseFigures> run_noise_cases(const std::vector<NoiseCase>& cases,
                                                 const std::filesystem::path& dir,
                                                 std::size_t parallel) {
  std::vector<NoiseFigures> out(cases.size());
  for (std::size_t begin = 0; begin < cases.size(); begin += parallel) {
    std::vector<std::future<NoiseFigures>> running;
    for (std::size_t i = begin; i < std::min(cases.size(), begin + parallel); ++i) {
      running.push_back(std::async(std::launch::async, [&, i] {
        return run_noise_case(cases[i], dir / fmt::format("case-{}", i));
      }));
    }
    for (std::size_t i = 0; i < running.size(); ++i) out[begin + i] = running[i].get();
  }
  return out;
}

}  // namespace zipfab::bench

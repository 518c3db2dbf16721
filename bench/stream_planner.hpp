// bench/stream's planner table (issue 17): PrusaSlicer's cone sliced with and without the
// outline simplification and the link slow-down, its top layers streamed at time_scale 1 to the
// in-process
// zipfab-sim (115200 baud, 4 ms replies, ADVANCED_OK, a 16-block planner) for a fixed time, in
// the ping-pong and the credit window. Prints the streamer's planner-starved time (from the
// oks' P) and the simulator's own count of the head standing still between moves.
#pragma once

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "printer/link.hpp"
#include "printer/sim/sim_printer.hpp"
#include "printer/streamer.hpp"
#include "profiles/settings.hpp"

namespace zipfab::bench {

struct PlannerCase {
  std::string label;            // "unsimplified", "simplified", "arcs"
  std::filesystem::path gcode;  // sliced beforehand
  printer::WindowMode window = printer::WindowMode::ping_pong;
  double seconds = 60;
};

struct PlannerFigures {
  double streamed_s = 0;
  std::uint64_t commands_acked = 0;
  double starved_s = 0;  // the streamer's figure
  std::uint64_t move_oks = 0, starved_oks = 0;
  double sim_gap_s = 0;  // the simulator's: head still between two moves
  std::int64_t sim_gaps = 0;
  std::string message;
};

inline PlannerFigures run_planner_case(const PlannerCase& c) {
  auto o = printer::sim::SimOptions::usb_board();
  o.heat_time_scale = 0;  // heating is instant: the minute is all printing
  printer::sim::SimPrinter printer_sim(o);
  printer_sim.start();
  auto settings = profiles::Settings::defaults();
  auto options = printer::StreamerOptions::from_settings(settings);
  options.window = c.window;
  options.boot_quiet_s = 0.3;
  PlannerFigures f;
  try {
    auto link = printer::Link::open(printer_sim.slave_path(), 115200);
    printer::Streamer streamer(*link, settings, options, nullptr);
    streamer.prepare(c.gcode);
    streamer.connect();
    std::thread stopper([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(c.seconds));
      streamer.cancel();
    });
    const auto t0 = std::chrono::steady_clock::now();
    const auto job = streamer.run();
    f.streamed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stopper.join();
    f.commands_acked = job.commands_acked;
    f.starved_s = job.planner_starved_s;
    f.move_oks = job.planner_move_oks;
    f.starved_oks = job.planner_starved_oks;
    f.message = job.message;
  } catch (const std::exception& error) {
    f.message = error.what();
  }
  printer_sim.stop();
  f.sim_gap_s = printer_sim.stats().planner_gap_s;
  f.sim_gaps = printer_sim.stats().planner_gaps;
  return f;
}

// The start of `gcode` (up to its first layer) and its layers from `from_layer` on: the small,
// curved top of a part, where a link falls behind, without the minutes of its first layers.
inline bool write_from_layer(const std::filesystem::path& gcode, int from_layer,
                             const std::filesystem::path& out) {
  std::ifstream in(gcode);
  std::ofstream file(out);
  bool start = true, keep = true;
  const std::string first = ";LAYER:" + std::to_string(from_layer);
  for (std::string line; std::getline(in, line);) {
    if (line.starts_with(";LAYER:")) {
      if (start) keep = false;
      start = false;
      if (line == first) keep = true;
    }
    if (keep) file << line << "\n";
  }
  return static_cast<bool>(file);
}

// Slices `stl` three times with the zipfab binary (unsimplified: path_resolution_mm=0 and
// link_line_rate_percent=0; simplified: the defaults; arcs: arc_fitting), streams each in both
// windows for
// `seconds`, all four at once (each is paced by its own link and clock), and prints the table.
inline void planner_table(const std::filesystem::path& zipfab, const std::filesystem::path& stl,
                          int from_layer, double seconds, const std::filesystem::path& dir) {
  std::vector<PlannerCase> cases;
  const std::pair<const char*, const char*> variants[] = {
      {"unsimplified", " --set path_resolution_mm=0 --set link_line_rate_percent=0"},
      {"simplified", ""},
      {"arcs", " --set arc_fitting=true"}};
  for (const auto& [name, settings] : variants) {
    const auto out = dir / name;
    const std::string command = zipfab.string() + " slice -q " + stl.string() +
                                " --printer generic-marlin --material pla" + settings + " -o " +
                                out.string() + " >/dev/null 2>&1";
    if (std::system(command.c_str()) != 0) {
      std::cerr << "stream: " << command << " failed\n";
      return;
    }
    const auto top = out / "top.gcode";
    if (!write_from_layer(out / (stl.stem().string() + ".gcode"), from_layer, top)) {
      std::cerr << "stream: cannot write " << top.string() << "\n";
      return;
    }
    for (const auto window : {printer::WindowMode::ping_pong, printer::WindowMode::credit})
      cases.push_back({name, top, window, seconds});
  }
  std::vector<PlannerFigures> figures(cases.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < cases.size(); ++i)
    threads.emplace_back([&, i] { figures[i] = run_planner_case(cases[i]); });
  for (auto& thread : threads) thread.join();
  std::cout << fmt::format(
      "\nPlanner: {} from layer {}, streamed for up to {:g} s at time_scale 1 (115200 baud, "
      "4 ms replies, ADVANCED_OK, 16 blocks):\n\n",
      stl.filename().string(), from_layer, seconds);
  std::cout << fmt::format("{:<13} | {:<9} | {:>8} | {:>8} | {:>22} | {:>16} | {:>20}\n", "G-code",
                           "window", "seconds", "commands", "planner <= 1 move (s)", "starved oks",
                           "sim: head still (s)");
  std::cout << std::string(113, '-') << "\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& f = figures[i];
    std::cout << fmt::format(
        "{:<13} | {:<9} | {:>8.1f} | {:>8} | {:>22.2f} | {:>7} of {:>6} | {:>10.2f} ({:>5} "
        "gaps)\n",
        cases[i].label, printer::to_string(cases[i].window), f.streamed_s, f.commands_acked,
        f.starved_s, f.starved_oks, f.move_oks, f.sim_gap_s, f.sim_gaps);
  }
}

}  // namespace zipfab::bench

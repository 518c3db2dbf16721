// What the Streamer's files share (printer/streamer*.cpp): the clock, command names, the
// logger. Internal to the streamer; not for other users.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <string>
#include <string_view>

#include "printer/gcode_reader.hpp"

namespace zipfab::printer::streamer_detail {

// Answered probes in a row, acknowledging only each other, before the lines in flight are taken
// as acknowledged (Streamer::resync_lost_oks).
constexpr int kLostOkProbeRounds = 3;

using Clock = std::chrono::steady_clock;

inline Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// The command's name as the one tokenizer reads it ("g01 x5" -> "G1").
inline std::string command_word(std::string_view command) {
  return GcodeCommand::parse(command).name;
}

// Commands (by their name, as GcodeCommand reads it) that may keep the firmware from answering
// for a long time (homing, probing, heat waits, planner drains, dwell, operator waits): the
// silence timeout does not apply to them.
inline bool is_long_command(const std::string& word) {
  return word == "G28" || word == "G29" || word == "M109" || word == "M190" || word == "M191" ||
         word == "M400" || word == "M0" || word == "M1" || word == "G4" || word == "M600" ||
         word == "M303" || word == "M116" || word == "G34" || word == "M226";
}

// Waits that M108 (emergency parser) can break.
inline bool is_breakable_wait(const std::string& word) {
  return word == "M109" || word == "M190" || word == "M191" || word == "M0" || word == "M1";
}

inline std::shared_ptr<spdlog::logger> logger() {
  static auto instance = [] {
    auto existing = spdlog::get("printer");
    return existing ? existing : spdlog::default_logger();
  }();
  return instance;
}

// G2 or G3 (not G20, G21, G28, ...).
inline bool is_arc(const std::string& word) {
  return word == "G2" || word == "G3";
}

}  // namespace zipfab::printer::streamer_detail

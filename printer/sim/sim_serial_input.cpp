// SimFirmware's serial input: the RX interrupt (bytes into the ring, the emergency parser) and
// Marlin's get_serial_commands (lines out of the ring: line numbers, checksums, the errors and
// resend requests a host sees).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "printer/line_protocol.hpp"
#include "printer/sim/sim_firmware.hpp"

namespace zipfab::printer::sim {

namespace {

// Marlin 2.x strings (Marlin/src/core/language.h): hosts look for them, keep them exact.
constexpr const char* kErrLineNo = "Line Number is not Last Line Number+1, Last Line: ";
constexpr const char* kErrChecksum = "checksum mismatch, Last Line: ";
constexpr const char* kErrNoChecksum = "No Checksum with line number, Last Line: ";
constexpr const char* kErrNoLineNumber = "No Line Number with checksum, Last Line: ";
constexpr const char* kErrKilled = "Error:Printer halted. kill() called!";

}  // namespace

// ---- the RX interrupt ----------------------------------------------------------------------

void SimFirmware::receive(std::string_view bytes, double now_s) {
  for (char c : bytes) {
    if (opt_.emergency_parser && !halted_) emergency_parse(c, now_s);
    if (rx_.size() < rx_capacity_) {
      if (dropping_) {
        event("overflow", std::nullopt, burst_, now_s);
        dropping_ = false;
      }
      rx_.push_back(c);
      ++stats_.bytes_received;
    } else {
      ++stats_.rx_overflow_bytes;
      if (!dropping_) {
        ++stats_.rx_overflows;
        dropping_ = true;
        burst_ = 0;
      }
      ++burst_;
    }
  }
}

// Marlin's EmergencyParser (feature/e_parser.h) watches every received byte, even ones the full
// ring drops, and acts on M108, M112, M410 and M876 S<n> at the end of their line.
void SimFirmware::emergency_parse(char c, double now_s) {
  if (c != '\n' && c != '\r') {
    if (ep_line_.size() < 64) ep_line_ += c;
    return;
  }
  std::string_view s = ep_line_;
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  if (!s.empty() && s.front() == 'N') {
    s.remove_prefix(1);
    while (!s.empty() && (std::isdigit(static_cast<unsigned char>(s.front())) || s.front() == '-' ||
                          s.front() == ' '))
      s.remove_prefix(1);
  }
  if (const auto star = s.find('*'); star != std::string_view::npos) s = s.substr(0, star);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (s == "M108") {
    wait_for_user_ = wait_for_heatup_ = false;
  } else if (s == "M112") {
    kill(now_s);
  } else if (s == "M410") {
    quickstop();
  } else if (s.substr(0, 4) == "M876") {
    const auto p = SimParams::parse(s.substr(4));
    if (p.has('S')) wait_for_user_ = false;
  }
  ep_line_.clear();
}

// ---- Marlin's get_serial_commands ---------------------------------------------------------

void SimFirmware::read_serial(double now_s) {
  while (!rx_.empty()) {
    if (!halted_ && queue_.size() >= static_cast<std::size_t>(opt_.bufsize)) return;
    const char c = rx_.front();
    rx_.pop_front();
    if (c == '\n' || c == '\r') {
      skip_to_eol_ = false;
      if (line_.empty()) continue;  // an empty line: no reply
      std::string line;
      line.swap(line_);
      handle_line(std::move(line), now_s);
      if (disconnect_ || stall_until_s_) return;
      continue;
    }
    if (skip_to_eol_) continue;  // ';' comment or line overflow
    if (c == ';') {
      skip_to_eol_ = true;
      continue;
    }
    if (c == 0x08) {  // backspace erases the previous character
      if (!line_.empty()) line_.pop_back();
      continue;
    }
    line_ += c;
    if (line_.size() >= opt_.max_cmd_size - 1) skip_to_eol_ = true;  // rest is dropped
  }
}

void SimFirmware::poll_serial(double now_s) {
  if (opt_.serial_poll_s <= 0) {
    read_serial(now_s);
    return;
  }
  if (now_s < next_serial_s_ || rx_.empty()) return;
  read_serial(now_s);
  const double loop = 0.5 + std::uniform_real_distribution<double>(0.0, 1.0)(loop_rng_);
  next_serial_s_ = now_s + opt_.serial_poll_s * loop;
}

void SimFirmware::line_error(const char* message, double now_s) {
  print(std::string("Error:") + message + std::to_string(last_n_));
  // gcode_line_error: "Clear out the RX buffer" - whatever has arrived is gone, even half lines
  stats_.flushed_bytes += static_cast<std::int64_t>(rx_.size());
  rx_.clear();
  line_.clear();
  skip_to_eol_ = false;
  // flush_and_request_resend
  print("Resend: " + std::to_string(last_n_ + 1));
  print("ok");
  ++stats_.resends_requested;
  ++stats_.oks_sent;
  (void)now_s;
}

// Fault injection: one byte of the command part flipped (never the N word, '*' or the
// checksum), so the checksum must fail: XOR changes whenever one byte does.
void SimFirmware::maybe_corrupt(std::string& command, double now_s) {
  const auto star = command.rfind('*');
  if (opt_.corrupt_rate > 0 && star != std::string::npos && uniform() < opt_.corrupt_rate) {
    const auto space = command.find(' ');
    if (space != std::string::npos && space + 1 < star) {
      const std::size_t begin = space + 1;
      const std::size_t index = begin + static_cast<std::size_t>(rng_() % (star - begin));
      static constexpr std::string_view kLetters = "ABCDFHJKLQRUVWZ";  // no M, N, E, G, digits
      char replacement = kLetters[rng_() % kLetters.size()];
      if (replacement == command[index]) replacement = replacement == 'Q' ? 'K' : 'Q';
      command[index] = replacement;
      ++stats_.corrupted_lines;
      std::optional<std::int64_t> n = std::strtoll(command.c_str() + 1, nullptr, 10);
      event("corrupted", n, 0, now_s);
    }
  }
}

// Marlin's checks of a numbered line: the next number (M110 sets it) and the checksum. The
// line's number, or nullopt when it was refused (the error and the Resend are sent).
std::optional<std::int64_t> SimFirmware::check_numbered(const std::string& command, double now_s) {
  // Marlin: M110 takes its number from its N parameter and skips the sequence check.
  const bool m110 = command.find("M110") != std::string::npos;
  std::size_t npos = 0;
  if (m110) {
    const auto n2 = command.find('N', 4);
    if (n2 != std::string::npos) npos = n2;
  }
  const std::int64_t gcode_n = std::strtoll(command.c_str() + npos + 1, nullptr, 10);
  if (gcode_n != last_n_ + 1 && !m110) {
    ++stats_.line_number_errors;
    line_error(kErrLineNo, now_s);
    return std::nullopt;
  }
  const auto apos = command.rfind('*');
  if (apos != std::string::npos) {
    const auto sum = LineProtocol::checksum(std::string_view(command).substr(0, apos));
    if (std::strtol(command.c_str() + apos + 1, nullptr, 10) != sum) {
      ++stats_.checksum_errors;
      line_error(kErrChecksum, now_s);
      return std::nullopt;
    }
  } else {
    ++stats_.other_line_errors;
    line_error(kErrNoChecksum, now_s);
    return std::nullopt;
  }
  return gcode_n;
}

// Faults keyed on a correctly received line number; each fires once. False when the line
// ends there (the printer reset or the link dropped).
bool SimFirmware::line_faults(std::int64_t gcode_n, const std::string& command, double now_s,
                              bool& stall_after) {
  if (opt_.reset_at_line && !reset_done_ && gcode_n == *opt_.reset_at_line) {
    reset_done_ = true;
    reset(now_s);
    return false;
  }
  if (opt_.disconnect_at_line && !disconnect_done_ && gcode_n == *opt_.disconnect_at_line) {
    disconnect_done_ = true;
    disconnect_ = true;
    stats_.disconnected = true;
    event("disconnect", gcode_n, 0, now_s);
    return false;
  }
  if (opt_.stall_at_line && !stall_done_ && gcode_n == *opt_.stall_at_line) {
    stall_done_ = true;
    stall_after = true;
  }
  if (opt_.stray_tail_at_line && !stray_done_ && gcode_n == *opt_.stray_tail_at_line) {
    // What a flush that cut this line right after "N<n> " leaves: its command and checksum,
    // unnumbered, ahead of the line itself (re-sent and accepted).
    stray_done_ = true;
    if (const auto space = command.find(' '); space != std::string::npos) {
      event("stray_tail", gcode_n, 0, now_s);
      handle_line(command.substr(space + 1), now_s);
    }
  }
  return true;
}

// The command as the queue holds it: number, text, letter and code.
SimFirmware::Command SimFirmware::command_of(const std::string& command) {
  Command c;
  c.buffer = command;
  const UnframedLine unframed = LineProtocol::unframe(command);
  c.line_number = unframed.line_number;
  c.cmd = unframed.command;
  if (!command.empty() && command.front() != 'N') {
    // Unnumbered: Marlin's parser still ends the command at '*'.
    const auto star = command.find('*');
    std::string_view v = std::string_view(command).substr(0, star);
    while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
    c.cmd = std::string(v);
    c.line_number.reset();
  }
  if (!c.cmd.empty()) {
    const char letter = static_cast<char>(std::toupper(static_cast<unsigned char>(c.cmd[0])));
    if ((letter == 'G' || letter == 'M' || letter == 'T') && c.cmd.size() > 1 &&
        std::isdigit(static_cast<unsigned char>(c.cmd[1]))) {
      c.letter = letter;
      c.code = std::atoi(c.cmd.c_str() + 1);
    }
  }
  return c;
}

void SimFirmware::handle_line(std::string line, double now_s) {
  ++stats_.lines_received;
  std::string command = line.substr(std::min(line.find_first_not_of(' '), line.size()));
  if (command.empty()) return;

  if (halted_) {  // a killed Marlin answers nothing; we repeat the error so a host notices
    print(kErrKilled);
    return;
  }

  bool stall_after = false;
  if (command.front() == 'N') {
    maybe_corrupt(command, now_s);
    const auto gcode_n = check_numbered(command, now_s);
    if (!gcode_n) return;
    last_n_ = *gcode_n;
    if (!line_faults(*gcode_n, command, now_s, stall_after)) return;
  } else {
    if (opt_.refuse_unnumbered_checksum && command.find('*') != std::string::npos) {
      ++stats_.other_line_errors;  // Marlin 1.x: a checksum needs a line number
      line_error(kErrNoLineNumber, now_s);
      return;
    }
    ++stats_.unnumbered_lines;
  }

  if (!opt_.emergency_parser) early_command(command, now_s);
  if (halted_) return;
  queue_.push_back(command_of(command));

  if (stall_after) {
    stall_until_s_ = now_s + opt_.stall_s;
    event("stall_begin", last_n_, 0, now_s);
  }
}

// With EMERGENCY_PARSER disabled, Marlin acts on M108/M112/M410 when the line is read - but
// only on unnumbered lines: it looks at command[0..3] and a numbered line starts with 'N'.
void SimFirmware::early_command(const std::string& command, double now_s) {
  if (command.size() < 4 || command[0] != 'M') return;
  const std::string_view code = std::string_view(command).substr(1, 3);
  if (code == "108") wait_for_user_ = wait_for_heatup_ = false;
  if (code == "112") kill(now_s);
  if (code == "410") quickstop();
}

}  // namespace zipfab::printer::sim

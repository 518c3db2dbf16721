#include "printer/window_policy.hpp"

#include <fmt/format.h>

namespace zipfab::printer {

WindowPolicy::WindowPolicy(WindowMode mode, std::uint64_t clean_lines)
    : mode_(mode), clean_lines_(clean_lines) {}

WindowChange WindowPolicy::start(bool advanced_ok) {
  advanced_ok_ = advanced_ok;
  plain_oks_ = false;
  clean_run_ = 0;
  switch (mode_) {
    case WindowMode::credit:
      credit_ = true;
      return {true, "window: credit (forced)"};
    case WindowMode::ping_pong:
      credit_ = false;
      return {false, "window: ping-pong (forced)"};
    case WindowMode::automatic:
      break;
  }
  credit_ = advanced_ok;
  return advanced_ok ? WindowChange{true, "the firmware reports ADVANCED_OK"}
                     : WindowChange{false, "the firmware does not report ADVANCED_OK"};
}

std::optional<WindowChange> WindowPolicy::line_error(const std::string& what) {
  clean_run_ = 0;
  if (mode_ != WindowMode::automatic || !credit_) return std::nullopt;
  credit_ = false;
  std::string back = clean_lines_ > 0
                         ? fmt::format("credit again after {} lines without an error", clean_lines_)
                         : std::string("for the rest of the job");
  return WindowChange{false, fmt::format("{}: one line at a time, {}", what, back)};
}

std::optional<WindowChange> WindowPolicy::acknowledged() {
  ++clean_run_;
  if (mode_ != WindowMode::automatic || credit_ || !advanced_ok_ || plain_oks_) {
    return std::nullopt;
  }
  if (clean_lines_ == 0 || clean_run_ < clean_lines_) return std::nullopt;
  credit_ = true;
  return WindowChange{true, fmt::format("{} lines without a line error", clean_run_)};
}

std::optional<WindowChange> WindowPolicy::plain_oks() {
  advanced_ok_ = false;
  plain_oks_ = true;
  if (!credit_) return std::nullopt;
  credit_ = false;
  return WindowChange{false, "the printer's oks stopped naming their lines"};
}

WindowPolicy::OkKind WindowPolicy::classify(const PrinterReply& ok, bool unnumbered_in_flight,
                                            bool m110_in_flight) const {
  if (!advanced_ok_ || plain_oks_ || ok.temperatures) return OkKind::normal;
  if (!ok.ok_line) {
    bool ran_a_command = ok.planner_free || ok.buffer_free;
    return ran_a_command && !unnumbered_in_flight ? OkKind::stray_unnumbered : OkKind::normal;
  }
  if (last_ok_line_ && *ok.ok_line <= *last_ok_line_ && !m110_in_flight) {
    return OkKind::stray_repeated;
  }
  return OkKind::normal;
}

std::string_view to_string(WindowMode mode) {
  switch (mode) {
    case WindowMode::automatic:
      return "auto";
    case WindowMode::ping_pong:
      return "ping-pong";
    case WindowMode::credit:
      return "credit";
  }
  return "?";
}

std::string_view to_string(StrayPolicy policy) {
  return policy == StrayPolicy::pause ? "pause" : "warn";
}

}  // namespace zipfab::printer

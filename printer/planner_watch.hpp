// PlannerWatch: how long the printer's planner held at most one move while the file streamed,
// from the planner figure of ADVANCED_OK's oks ("ok N12 P14 B3": P blocks free). With one move
// planned the firmware must plan to stop at its end: the head slows on every segment, the
// stutter a USB link that cannot keep up causes (issue 17).
#pragma once

#include <cstdint>
#include <optional>

namespace zipfab::printer {

class PlannerWatch {
 public:
  // An interval longer than this between two oks is a wait (heating, a dwell, a pause), not a
  // starved planner; it counts for this much at most.
  static constexpr double max_interval_s = 1.0;

  // Every ok that reports P, in order. `move`: the line it acknowledges is a move of the file
  // (G0-G3) sent while streaming. Blocks planned = the most P seen (the idle planner) - P.
  void on_ok(int planner_free, double now_s, bool move);
  // A pause, a resend or the end: the interval open since the last ok is not counted.
  void interrupt() { open_since_s_.reset(); }

  double starved_s() const { return starved_s_; }
  std::uint64_t starved_oks() const { return starved_oks_; }  // moves that left <= 1 planned
  std::uint64_t move_oks() const { return move_oks_; }        // moves whose ok said P
  bool reported() const { return max_free_ >= 0; }

 private:
  int max_free_ = -1;
  std::optional<double> open_since_s_;  // a move's ok left the planner at most one move deep
  double starved_s_ = 0;
  std::uint64_t starved_oks_ = 0, move_oks_ = 0;
};

}  // namespace zipfab::printer

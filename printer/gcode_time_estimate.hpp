// GcodeTimeEstimate: print time of a sequence of moves (trapezoidal speed profile with look-ahead).
#pragma once

#include <cstddef>
#include <vector>

namespace zipfab::printer {

// The model (docs/gcode.md):
// - every move accelerates and decelerates at one acceleration `a` (max_acceleration_mm_s2) to at
//   most its feed rate: a trapezoid, or a triangle when the move is too short to reach the feed;
// - the speed at a junction between two moves is limited as in Marlin's junction deviation
//   (deviation 0.013 mm): v² = a · δ · sin(θ/2) / (1 − sin(θ/2)), θ the angle between the moves'
//   directions, and never more than either move's feed; a move that reverses stops;
// - look-ahead: a backward and a forward pass over a window of moves make every junction speed
//   reachable by accelerating or decelerating within one move; the window ends at rest;
// - an E-only move (retraction) is a move along its own axis, so the XY motion stops around it;
// - dwell (G4) adds its time; heating, homing and pauses for the operator are not counted.
class GcodeTimeEstimate {
 public:
  static constexpr double junction_deviation_mm = 0.013;

  explicit GcodeTimeEstimate(double acceleration_mm_s2);

  // A move by (dx, dy, dz) with extrusion de at feed_mm_s. E counts in the direction only when
  // there is no XYZ motion.
  void add_move(double dx, double dy, double dz, double de, double feed_mm_s);
  void add_dwell(double seconds) { dwell_s_ += seconds; }

  // Total time so far; plans what is still in the window as if the machine stopped after it.
  double total_s() const;

  // Time of one move of `length` from entry speed v0 to exit speed v1, cruising at most at
  // v_max, with acceleration a (v0, v1 <= v_max and reachable; see the class comment).
  static double trapezoid_time_s(double length, double v0, double v1, double v_max, double a);

 private:
  struct Block {
    double length = 0;
    double v_max = 0;
    double junction_max = 0;  // speed limit at the start of this block (junction with previous)
    double entry = 0;         // planned entry speed
    double dir[4] = {0, 0, 0, 0};
  };

  void plan(std::vector<Block>& blocks, double first_entry) const;
  double blocks_time(const std::vector<Block>& blocks, std::size_t count) const;
  void commit(std::size_t count);

  double acceleration_;
  double committed_s_ = 0;
  double dwell_s_ = 0;
  double start_speed_ = 0;  // entry speed of blocks_.front(), fixed by committed blocks
  std::vector<Block> blocks_;
  bool have_last_dir_ = false;
  double last_dir_[4] = {0, 0, 0, 0};
  double last_v_max_ = 0;
};

}  // namespace zipfab::printer

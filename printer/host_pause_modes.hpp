// MotionModes: the modal state of the G-code sent so far (G90/G91, M82/M83, F, position), restored
// after a pause.
#pragma once

#include <optional>
#include <string_view>

namespace zipfab::printer {

struct GcodeCommand;

class MotionModes {
 public:
  // Notes one command as it is sent ("G1 X5 F1800", "M83", "G91", ...).
  void note_command(std::string_view command);
  void note(const GcodeCommand& command);  // the same, already parsed

  bool relative_xyz() const { return relative_xyz_; }
  bool relative_e() const { return relative_e_; }
  double feed_mm_min() const { return feed_mm_min_; }  // last F of a move; 0 if none yet

  // The logical position the commands sent so far lead to, where they fully determine it
  // (nullopt after G28/G29 until the axis is set again, or before it is first set). Exact to
  // the digits of the G-code, where M114 reports two decimals.
  std::optional<double> x() const { return axes_[0]; }
  std::optional<double> y() const { return axes_[1]; }
  std::optional<double> z() const { return axes_[2]; }
  std::optional<double> e() const { return axes_[3]; }

 private:
  std::optional<double> axes_[4];
  bool relative_xyz_ = false;
  bool relative_e_ = false;
  double feed_mm_min_ = 0;
};

}  // namespace zipfab::printer

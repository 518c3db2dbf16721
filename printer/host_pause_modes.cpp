#include "printer/host_pause_modes.hpp"

#include <charconv>

namespace zipfab::printer {

namespace {

bool is_word(std::string_view command, std::string_view code) {
  if (!command.starts_with(code)) return false;
  if (command.size() == code.size()) return true;
  char next = command[code.size()];
  return next == ' ' || next == '\t';
}

}  // namespace

namespace {

// The value after `letter` in the command's words ("G1 X5 E0.2" 'E' -> 0.2); `present` tells
// whether the word is there at all (G92 X without a number is X0).
std::optional<double> word_value(std::string_view command, char letter, bool& present) {
  present = false;
  for (std::size_t i = 1; i < command.size(); ++i) {
    if (command[i] != letter || (command[i - 1] != ' ' && command[i - 1] != '\t')) continue;
    present = true;
    double value = 0;
    auto [end, error] =
        std::from_chars(command.data() + i + 1, command.data() + command.size(), value);
    if (error == std::errc() && end != command.data() + i + 1) return value;
    return 0.0;
  }
  return std::nullopt;
}

constexpr char kAxes[4] = {'X', 'Y', 'Z', 'E'};

}  // namespace

void MotionModes::note_command(std::string_view command) {
  if (is_word(command, "G90")) {
    relative_xyz_ = false;
    relative_e_ = false;  // Marlin: G90 makes E absolute too
  } else if (is_word(command, "G91")) {
    relative_xyz_ = true;
    relative_e_ = true;
  } else if (is_word(command, "M82")) {
    relative_e_ = false;
  } else if (is_word(command, "M83")) {
    relative_e_ = true;
  } else if (is_word(command, "G92")) {
    bool any = false;
    for (int axis = 0; axis < 4; ++axis) {
      bool present = false;
      auto value = word_value(command, kAxes[axis], present);
      if (present) axes_[axis] = value;
      any = any || present;
    }
    if (!any) {
      for (auto& axis : axes_) axis = 0.0;
    }
  } else if (is_word(command, "G28") || is_word(command, "G29")) {
    bool any = false;
    for (int axis = 0; axis < 3; ++axis) {
      bool present = false;
      word_value(command, kAxes[axis], present);
      if (present) axes_[axis].reset();
      any = any || present;
    }
    if (!any || is_word(command, "G29")) {
      for (int axis = 0; axis < 3; ++axis) axes_[axis].reset();
    }
  } else if (is_word(command, "G0") || is_word(command, "G1") || is_word(command, "G2") ||
             is_word(command, "G3")) {
    for (int axis = 0; axis < 4; ++axis) {
      bool present = false;
      auto value = word_value(command, kAxes[axis], present);
      if (!present || !value) continue;
      bool relative = axis == 3 ? relative_e_ : relative_xyz_;
      if (!relative) {
        axes_[axis] = *value;
      } else if (axes_[axis]) {
        axes_[axis] = *axes_[axis] + *value;
      }
    }
    bool present = false;
    if (auto feed = word_value(command, 'F', present); feed && *feed > 0) feed_mm_min_ = *feed;
  }
}

}  // namespace zipfab::printer

#include "printer/host_pause_modes.hpp"

#include "printer/gcode_reader.hpp"

namespace zipfab::printer {

namespace {

constexpr char kAxes[4] = {'X', 'Y', 'Z', 'E'};

}  // namespace

void MotionModes::note_command(std::string_view command) {
  note(GcodeCommand::parse(command));
}

void MotionModes::note(const GcodeCommand& c) {
  const std::string& name = c.name;
  if (name == "G90") {
    relative_xyz_ = false;
    relative_e_ = false;  // Marlin: G90 makes E absolute too
  } else if (name == "G91") {
    relative_xyz_ = true;
    relative_e_ = true;
  } else if (name == "M82") {
    relative_e_ = false;
  } else if (name == "M83") {
    relative_e_ = true;
  } else if (name == "G92") {
    bool any = false;
    for (int axis = 0; axis < 4; ++axis) {
      if (c.has(kAxes[axis])) axes_[axis] = c.get(kAxes[axis]);  // "G92 X" is X0
      any = any || c.has(kAxes[axis]);
    }
    if (!any) {
      for (auto& axis : axes_) axis = 0.0;
    }
  } else if (name == "G28" || name == "G29") {
    bool any = false;
    for (int axis = 0; axis < 3; ++axis) {
      if (c.has(kAxes[axis])) axes_[axis].reset();
      any = any || c.has(kAxes[axis]);
    }
    if (!any || name == "G29") {
      for (int axis = 0; axis < 3; ++axis) axes_[axis].reset();
    }
  } else if (name == "G0" || name == "G1" || name == "G2" || name == "G3") {
    for (int axis = 0; axis < 4; ++axis) {
      if (!c.has(kAxes[axis])) continue;
      const double value = c.get(kAxes[axis]);
      const bool relative = axis == 3 ? relative_e_ : relative_xyz_;
      if (!relative) {
        axes_[axis] = value;
      } else if (axes_[axis]) {
        axes_[axis] = *axes_[axis] + value;
      }
    }
    if (c.has('F') && c.get('F') > 0) feed_mm_min_ = c.get('F');
  }
}

}  // namespace zipfab::printer

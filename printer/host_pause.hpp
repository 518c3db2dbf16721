// HostPause: the command sequences the streamer runs for a host pause, its resume, and a cancel.
#pragma once

#include <string>
#include <vector>

#include "printer/firmware_pause.hpp"
#include "printer/print_job_state.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::printer {

// Built on printer/firmware_pause.hpp's park/resume sequences (one source of truth for what a
// mesh pause does to the machine), with what only a host adds: M114 before parking, a beep,
// G90/G91 restored, and commands stripped of comments so that they can be framed.
class HostPause {
 public:
  explicit HostPause(const profiles::Settings& settings);

  // Run first: drain the planner, then report the position to record (M114 answers X Y Z E).
  static std::vector<std::string> record_commands() { return {"M400", "M114"}; }

  // The sequences for a pause at `state` (from M114 and the modes of the G-code sent).
  // `reheat_c` is the hotend target to wait for on resume (the print's target before the
  // pause; the profile's hotend_temperature_c when unknown or 0).
  struct Plan {
    std::vector<std::string> park;    // retract, lift, park, standby, steppers on, M117, beep
    std::vector<std::string> resume;  // reheat, return XY, lower, unretract, G92 E, modes, F
  };
  Plan plan(const PauseState& state, double reheat_c, bool relative_xyz,
            const std::string& message) const;

  // The profile's cancel_gcode with {placeholders} expanded: heaters off, lift, park, motors off.
  std::vector<std::string> cancel_commands() const { return cancel_; }

  // Where the park sequence leaves the head's Z for a pause recorded at `recorded_z`.
  double park_z(double recorded_z) const;
  // After the motors went off while parked: pause_rehome_gcode ({park_z} replaced), then back to
  // the park position.
  std::vector<std::string> rehome_commands(double park_z) const;
  // After the heaters went off while parked: reheat the bed and wait (the hotend's reheat is the
  // resume plan's first step).
  std::vector<std::string> reheat_bed_commands(double bed_c) const;

  const FirmwarePauseOptions& options() const { return options_; }
  bool marlin_like() const { return options_.flavour != GcodeFlavour::reprap; }

  // "M117 Place mesh fiberglass-screen-0.3 then confirm": what the LCD shows at a pause.
  static std::string message_for(PauseReason reason, const std::string& mesh_name);

 private:
  FirmwarePauseOptions options_;
  std::vector<std::string> cancel_;
  std::vector<std::string> rehome_parts_;  // pause_rehome_gcode expanded, split at {park_z}
};

}  // namespace zipfab::printer

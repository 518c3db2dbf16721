// FirmwarePause: the park / wait / resume G-code around a mesh pause (written into files, or sent
// by the streamer).
#pragma once

#include <string>
#include <vector>

#include "printer/gcode_flavour.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::printer {

// What the sequence needs from the profile.
struct FirmwarePauseOptions {
  GcodeFlavour flavour = GcodeFlavour::marlin;
  PauseMode mode = PauseMode::host;
  double retract_length = 2;       // pause_retract_length
  double retract_speed_mm_s = 35;  // retract_speed_mm_s
  double lift = 20;                // pause_lift, above the print Z
  double max_height = 200;         // the lift never goes above this
  double park_x = 0;
  double park_y = 200;
  double standby_temperature_c = 170;
  double hotend_temperature_c = 210;  // reheat target
  double travel_speed_mm_s = 150;
  double z_speed_mm_s = 10;
  std::string message = "Lay mesh, then resume";  // LCD (M117) and M0 text, ASCII
  // The firmware's idle and safety timers (pause_disarm_gcode / pause_restore_gcode, expanded):
  // disarmed once parked, restored at the end of the resume, so a long pause is not ended by
  // the firmware switching the heaters or motors off.
  std::vector<std::string> disarm_timers;
  std::vector<std::string> restore_timers;

  static FirmwarePauseOptions from_settings(const profiles::Settings& settings);
};

// Where the print stands when it pauses: logical position and E as the G-code sees them.
struct PauseState {
  double x = 0, y = 0, z = 0;
  double e = 0;             // absolute E to restore (ignored when relative_e)
  bool relative_e = false;  // the E mode to restore
  double feed_mm_s = 0;     // restored after the sequence when > 0
};

// The three parts, one command per string (no '\n'). The streamer runs `park`, waits for the
// operator itself, then runs `resume`; a file pause puts `pause` between them.
//   park:   M400, M83, G1 E-<retract>, G1 Z<z+lift>, G0 X<park_x> Y<park_y>,
//           standby hotend temperature (the bed is not touched), keep steppers on, disarm the
//           firmware's idle timers, M117 message
//   pause:  M0 <message> / M600 / M25 (flavour: see gcode_flavour.hpp); empty for host mode
//   resume: reheat and wait, G0 X<x> Y<y> (at the lifted Z), G1 Z<z>, G1 E<retract> (still
//           M83), then G92 E<e> and M82 for absolute E (relative: stays M83), G1 F<feed>,
//           restore the firmware's idle timers
struct PauseSequence {
  std::vector<std::string> park;
  std::vector<std::string> pause;
  std::vector<std::string> resume;

  // Every line in order, each followed by '\n'.
  std::string text() const;
};

// "G0 X<x> Y<y> F<feed>", the park and return moves.
std::string g0_xy(double x, double y, double speed_mm_s);

// Splits G-code text into commands, comments and blank lines removed.
std::vector<std::string> split_commands(const std::string& text);

PauseSequence firmware_pause_sequence(const FirmwarePauseOptions& options, const PauseState& state);

}  // namespace zipfab::printer

// GcodeFlavour: the firmware dialects the writer speaks, and the few commands that differ between
// them.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace zipfab::printer {

// What differs (docs/gcode.md has the table):
//   marlin   M104/M109 hotend, M140/M190 bed, M84 S0 keeps the steppers on (it sets Marlin's
//            stepper inactivity timeout to 0 = never; it does not disable them), M0 <message>.
//   reprap   RepRapFirmware 3.3+: tool temperatures with M568 P0 S<t> A2 and M116 P0 to wait;
//            M226 is the in-file pause (RRF's M0 ends the print, and M25 is meant for other
//            input channels, so m0 and m25 both become M226); idle motors only drop to their
//            idle current, they are never disabled, so nothing is needed to keep them on.
//   klipper  as Marlin for temperatures; nothing keeps the steppers on by itself (Klipper's M84
//            would switch the motors off): its [idle_timeout] turns motors and heaters off
//            together, and the profile's pause_disarm_gcode (SET_IDLE_TIMEOUT TIMEOUT=<s>)
//            disarms it; PAUSE (needs [pause_resume]) is the m0 pause;
//            SET_PRINT_STATS_INFO TOTAL_LAYER / CURRENT_LAYER report layers.
enum class GcodeFlavour { marlin, reprap, klipper };

std::string_view to_string(GcodeFlavour flavour);
std::optional<GcodeFlavour> gcode_flavour_from_string(std::string_view text);

// How the mesh pause is written: a host marker, or a firmware pause sequence around one of
// these commands (printer/firmware_pause.hpp).
enum class PauseMode { host, m0, m600, m25 };

std::string_view to_string(PauseMode mode);
std::optional<PauseMode> pause_mode_from_string(std::string_view text);

// Flavour-specific lines, each appended with its trailing '\n'.
class GcodeDialect {
 public:
  explicit GcodeDialect(GcodeFlavour flavour) : flavour_(flavour) {}

  GcodeFlavour flavour() const { return flavour_; }

  void set_hotend(std::string& out, double celsius) const;
  void wait_hotend(std::string& out, double celsius) const;  // sets and waits
  void set_bed(std::string& out, double celsius) const;
  void wait_bed(std::string& out, double celsius) const;  // sets and waits
  // Keeps the steppers holding position through a long wait (a mesh pause).
  void keep_steppers_on(std::string& out) const;
  // A short LCD message (M117); `text` must be one line of printable ASCII.
  void message(std::string& out, std::string_view text) const;
  // The command that waits for the operator in the given firmware pause mode (not host).
  void pause_command(std::string& out, PauseMode mode, std::string_view text) const;
  // Reported at the start of the print (total) and of every layer, where the firmware has it.
  void total_layers(std::string& out, int count) const;
  void layer_start(std::string& out, int index) const;

  // True if `command` (an upper-case command word such as "M109") waits for the hotend or the bed
  // to reach its target in this flavour; used to avoid duplicating waits in the start G-code.
  bool waits_for_hotend(std::string_view command) const;
  bool waits_for_bed(std::string_view command) const;
  // True if `command` sets a hotend or bed target (with or without waiting).
  bool sets_hotend(std::string_view command) const;
  bool sets_bed(std::string_view command) const;

 private:
  GcodeFlavour flavour_;
};

}  // namespace zipfab::printer

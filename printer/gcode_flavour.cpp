#include "printer/gcode_flavour.hpp"

#include "printer/gcode_format.hpp"

namespace zipfab::printer {

std::string_view to_string(GcodeFlavour flavour) {
  switch (flavour) {
    case GcodeFlavour::marlin:
      return "marlin";
    case GcodeFlavour::reprap:
      return "reprap";
    case GcodeFlavour::klipper:
      return "klipper";
  }
  return "?";
}

std::optional<GcodeFlavour> gcode_flavour_from_string(std::string_view text) {
  if (text == "marlin") return GcodeFlavour::marlin;
  if (text == "reprap") return GcodeFlavour::reprap;
  if (text == "klipper") return GcodeFlavour::klipper;
  return std::nullopt;
}

std::string_view to_string(PauseMode mode) {
  switch (mode) {
    case PauseMode::host:
      return "host";
    case PauseMode::m0:
      return "m0";
    case PauseMode::m600:
      return "m600";
    case PauseMode::m25:
      return "m25";
  }
  return "?";
}

std::optional<PauseMode> pause_mode_from_string(std::string_view text) {
  if (text == "host") return PauseMode::host;
  if (text == "m0") return PauseMode::m0;
  if (text == "m600") return PauseMode::m600;
  if (text == "m25") return PauseMode::m25;
  return std::nullopt;
}

namespace {

void command_s(std::string& out, std::string_view command, double celsius) {
  out += command;
  out += " S";
  append_temperature(out, celsius);
  out += '\n';
}

void rrf_tool_temperature(std::string& out, double celsius) {
  out += "M568 P0 S";
  append_temperature(out, celsius);
  out += " A2\n";
}

}  // namespace

void GcodeDialect::set_hotend(std::string& out, double celsius) const {
  if (flavour_ == GcodeFlavour::reprap)
    rrf_tool_temperature(out, celsius);
  else
    command_s(out, "M104", celsius);
}

void GcodeDialect::wait_hotend(std::string& out, double celsius) const {
  if (flavour_ == GcodeFlavour::reprap) {
    rrf_tool_temperature(out, celsius);
    out += "M116 P0\n";
  } else {
    command_s(out, "M109", celsius);
  }
}

void GcodeDialect::set_bed(std::string& out, double celsius) const {
  command_s(out, "M140", celsius);
}

void GcodeDialect::wait_bed(std::string& out, double celsius) const {
  command_s(out, "M190", celsius);
}

void GcodeDialect::keep_steppers_on(std::string& out) const {
  switch (flavour_) {
    // Marlin: S sets the inactivity timeout and 0 means never; it does not disable anything.
    case GcodeFlavour::marlin:
      out += "M84 S0\n";
      break;
    // RepRapFirmware only lowers idle motors to their idle current: nothing to do.
    case GcodeFlavour::reprap:
      break;
    // Klipper has no stepper timeout of its own: its [idle_timeout] switches motors and heaters
    // off together, and the profile's pause_disarm_gcode disarms it (SET_IDLE_TIMEOUT).
    case GcodeFlavour::klipper:
      break;
  }
}

void GcodeDialect::message(std::string& out, std::string_view text) const {
  out += "M117 ";
  out += text;
  out += '\n';
}

void GcodeDialect::pause_command(std::string& out, PauseMode mode, std::string_view text) const {
  switch (mode) {
    case PauseMode::host:
      return;
    case PauseMode::m0:
      if (flavour_ == GcodeFlavour::reprap) {
        out += "M226\n";
      } else if (flavour_ == GcodeFlavour::klipper) {
        out += "PAUSE\n";
      } else {
        out += "M0 ";
        out += text;
        out += '\n';
      }
      return;
    case PauseMode::m600:
      out += "M600\n";
      return;
    case PauseMode::m25:
      out += flavour_ == GcodeFlavour::reprap ? "M226\n" : "M25\n";
      return;
  }
}

void GcodeDialect::total_layers(std::string& out, int count) const {
  if (flavour_ != GcodeFlavour::klipper) return;
  out += "SET_PRINT_STATS_INFO TOTAL_LAYER=";
  append_integer(out, count);
  out += '\n';
}

void GcodeDialect::layer_start(std::string& out, int index) const {
  if (flavour_ != GcodeFlavour::klipper) return;
  out += "SET_PRINT_STATS_INFO CURRENT_LAYER=";
  append_integer(out, index + 1);  // Klipper counts layers from 1
  out += '\n';
}

bool GcodeDialect::waits_for_hotend(std::string_view command) const {
  if (command == "M109") return true;
  if (flavour_ == GcodeFlavour::reprap && command == "M116") return true;
  return false;
}

bool GcodeDialect::waits_for_bed(std::string_view command) const {
  if (command == "M190") return true;
  if (flavour_ == GcodeFlavour::reprap && command == "M116") return true;
  return false;
}

bool GcodeDialect::sets_hotend(std::string_view command) const {
  if (command == "M104" || command == "M109") return true;
  return flavour_ == GcodeFlavour::reprap && command == "M568";
}

bool GcodeDialect::sets_bed(std::string_view command) const {
  return command == "M140" || command == "M190";
}

}  // namespace zipfab::printer

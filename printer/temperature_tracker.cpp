#include "printer/temperature_tracker.hpp"

#include <fmt/format.h>

#include <charconv>

namespace zipfab::printer {

namespace {

// The value of parameter `letter` in a command ("M104 S210 T0", 'S' -> 210).
std::optional<double> parameter(std::string_view command, char letter) {
  for (std::size_t i = 1; i < command.size(); ++i) {
    if (command[i] == letter && (command[i - 1] == ' ' || command[i - 1] == '\t')) {
      double value = 0;
      auto begin = command.data() + i + 1;
      auto [end, error] = std::from_chars(begin, command.data() + command.size(), value);
      if (error == std::errc() && end != begin) return value;
    }
  }
  return std::nullopt;
}

bool is_command(std::string_view command, std::string_view code) {
  return command.starts_with(code) && (command.size() == code.size() ||
                                       command[code.size()] == ' ' || command[code.size()] == '\t');
}

}  // namespace

void TemperatureTracker::update(const Temperatures& temperatures, Clock::time_point now) {
  for (const auto& reading : temperatures.heaters) {
    auto& heater = heaters_[reading.name];
    heater.current_c = reading.current_c;
    if (reading.target_c) heater.target_c = *reading.target_c;
    heater.reported = true;
  }
  last_report_ = now;
}

void TemperatureTracker::note_command(std::string_view command) {
  std::string heater;
  if (is_command(command, "M104") || is_command(command, "M109")) {
    heater = "T";
  } else if (is_command(command, "M140") || is_command(command, "M190")) {
    heater = "B";
  } else {
    return;
  }
  auto target = parameter(command, 'S');
  if (!target) target = parameter(command, 'R');
  if (target) heaters_[heater].target_c = *target;
}

HeaterState TemperatureTracker::get(const std::string& name) const {
  auto it = heaters_.find(name);
  return it == heaters_.end() ? HeaterState{} : it->second;
}

std::string TemperatureTracker::summary() const {
  std::string out;
  for (const char* name : {"T", "B"}) {
    auto it = heaters_.find(name);
    if (it == heaters_.end()) continue;
    if (!out.empty()) out += ' ';
    out += fmt::format("{} {:.1f}/{:.0f}", name, it->second.current_c, it->second.target_c);
  }
  return out;
}

std::optional<std::string> TemperatureTracker::below_target(const std::string& name,
                                                            double tolerance_c) const {
  auto it = heaters_.find(name);
  if (it == heaters_.end() || !it->second.reported || it->second.target_c <= 0) return std::nullopt;
  if (it->second.current_c >= it->second.target_c - tolerance_c) return std::nullopt;
  return fmt::format("{} reads {:.1f} °C, {:.1f} °C below its target {:.0f} °C", name,
                     it->second.current_c, it->second.target_c - it->second.current_c,
                     it->second.target_c);
}

}  // namespace zipfab::printer

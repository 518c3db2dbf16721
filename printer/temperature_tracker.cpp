#include "printer/temperature_tracker.hpp"

#include <fmt/format.h>

#include "printer/gcode_reader.hpp"

namespace zipfab::printer {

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
  note(GcodeCommand::parse(command));
}

void TemperatureTracker::note(const GcodeCommand& c) {
  std::string heater;
  if (c.name == "M104" || c.name == "M109") {
    heater = "T";
  } else if (c.name == "M140" || c.name == "M190") {
    heater = "B";
  } else {
    return;
  }
  if (c.has_value('S'))
    heaters_[heater].target_c = c.get('S');
  else if (c.has_value('R'))
    heaters_[heater].target_c = c.get('R');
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

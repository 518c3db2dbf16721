// TemperatureTracker: the latest temperature and target of every heater the firmware reports.
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "printer/printer_reply.hpp"

namespace zipfab::printer {

struct GcodeCommand;

struct HeaterState {
  double current_c = 0;
  double target_c = 0;
  bool reported = false;  // a report has been seen (not just a target we sent)
};

class TemperatureTracker {
 public:
  using Clock = std::chrono::steady_clock;

  // A report from the firmware (M105's ok, M155 auto-reports, M109/M190 wait lines).
  void update(const Temperatures& temperatures, Clock::time_point now = Clock::now());
  // A command we send: M104/M109 (hotend) and M140/M190 (bed) targets are noted at once, so
  // the tracker knows the targets even before the firmware reports them.
  void note_command(std::string_view command);
  void note(const GcodeCommand& command);  // the same, already parsed

  HeaterState hotend() const { return get("T"); }
  HeaterState bed() const { return get("B"); }
  HeaterState get(const std::string& name) const;
  const std::map<std::string, HeaterState, std::less<>>& heaters() const { return heaters_; }

  // Time of the last report; nullopt before the first.
  std::optional<Clock::time_point> last_report() const { return last_report_; }

  // "T 209.8/210 B 60.1/60" (only heaters seen so far).
  std::string summary() const;

  // A heater whose target is set but which reads more than `tolerance_c` below it, while it
  // should be holding (used while paused: the bed must keep the lower part stuck).
  std::optional<std::string> below_target(const std::string& name, double tolerance_c) const;

 private:
  std::map<std::string, HeaterState, std::less<>> heaters_;
  std::optional<Clock::time_point> last_report_;
};

}  // namespace zipfab::printer

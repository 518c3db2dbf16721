#include "printer/firmware_pause.hpp"

#include <algorithm>

#include "core/input_error.hpp"
#include "printer/gcode_format.hpp"
#include "printer/line_protocol.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

std::vector<std::string> split_commands(const std::string& text) {
  std::vector<std::string> commands;
  std::size_t start = 0;
  while (start <= text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    auto prepared = LineProtocol::prepare(std::string_view(text).substr(start, end - start));
    if (prepared.kind == LineKind::command) commands.push_back(std::move(prepared.text));
    start = end + 1;
  }
  return commands;
}

FirmwarePauseOptions FirmwarePauseOptions::from_settings(const profiles::Settings& settings) {
  FirmwarePauseOptions options;
  const auto& flavour = settings.get(profiles::key::gcode_flavour);
  const auto& mode = settings.get(profiles::key::pause_mode);
  auto parsed_flavour = gcode_flavour_from_string(flavour);
  auto parsed_mode = pause_mode_from_string(mode);
  if (!parsed_flavour) throw InputError("gcode_flavour: unknown flavour `" + flavour + "`");
  if (!parsed_mode) throw InputError("pause_mode: unknown pause mode `" + mode + "`");
  options.flavour = *parsed_flavour;
  options.mode = *parsed_mode;
  options.retract_length = settings.get(profiles::key::pause_retract_length);
  options.retract_speed_mm_s = settings.get(profiles::key::retract_speed_mm_s);
  options.lift = settings.get(profiles::key::pause_lift);
  options.max_height = settings.get(profiles::key::max_height);
  options.park_x = settings.get(profiles::key::park_x);
  options.park_y = settings.get(profiles::key::park_y);
  options.standby_temperature_c = settings.get(profiles::key::standby_temperature_c);
  options.hotend_temperature_c = settings.get(profiles::key::hotend_temperature_c);
  options.travel_speed_mm_s = settings.get(profiles::key::travel_speed_mm_s);
  options.z_speed_mm_s = settings.get(profiles::key::max_z_speed_mm_s);
  options.disarm_timers = split_commands(settings.expand_template(
      settings.get(profiles::key::pause_disarm_gcode), "pause_disarm_gcode"));
  options.restore_timers = split_commands(settings.expand_template(
      settings.get(profiles::key::pause_restore_gcode), "pause_restore_gcode"));
  return options;
}

namespace {

// Splits text made of '\n'-terminated lines into `lines`.
void take_lines(std::string& text, std::vector<std::string>& lines) {
  std::size_t start = 0;
  while (start < text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    lines.emplace_back(text, start, end - start);
    start = end + 1;
  }
  text.clear();
}

std::string g1_e(double e, double speed_mm_s) {
  std::string line = "G1 E";
  append_e(line, e);
  line += " F";
  append_feed(line, speed_mm_s);
  return line;
}

std::string g1_z(double z, double speed_mm_s) {
  std::string line = "G1 Z";
  append_xyz(line, z);
  line += " F";
  append_feed(line, speed_mm_s);
  return line;
}

}  // namespace

std::string g0_xy(double x, double y, double speed_mm_s) {
  std::string line = "G0 X";
  append_xyz(line, x);
  line += " Y";
  append_xyz(line, y);
  line += " F";
  append_feed(line, speed_mm_s);
  return line;
}

PauseSequence firmware_pause_sequence(const FirmwarePauseOptions& options,
                                      const PauseState& state) {
  const GcodeDialect dialect(options.flavour);
  PauseSequence sequence;
  const double lifted_z = std::max(state.z, std::min(state.z + options.lift, options.max_height));
  const bool retract = options.retract_length > 0;

  auto& park = sequence.park;
  park.push_back("M400");  // the planner drains: the recorded position is where the nozzle is
  park.push_back("M83");   // retract and unretract are relative whatever the print's E mode
  if (retract) park.push_back(g1_e(-options.retract_length, options.retract_speed_mm_s));
  if (lifted_z != state.z) park.push_back(g1_z(lifted_z, options.z_speed_mm_s));
  park.push_back(g0_xy(options.park_x, options.park_y, options.travel_speed_mm_s));
  std::string text;
  dialect.set_hotend(text, options.standby_temperature_c);  // the bed keeps its temperature
  dialect.keep_steppers_on(text);
  take_lines(text, park);
  park.insert(park.end(), options.disarm_timers.begin(), options.disarm_timers.end());
  dialect.message(text, options.message);
  take_lines(text, park);

  dialect.pause_command(text, options.mode, options.message);
  take_lines(text, sequence.pause);

  auto& resume = sequence.resume;
  dialect.wait_hotend(text, options.hotend_temperature_c);
  take_lines(text, resume);
  resume.push_back(g0_xy(state.x, state.y, options.travel_speed_mm_s));
  if (lifted_z != state.z) resume.push_back(g1_z(state.z, options.z_speed_mm_s));
  if (retract) resume.push_back(g1_e(options.retract_length, options.retract_speed_mm_s));
  if (!state.relative_e) {
    std::string g92 = "G92 E";
    append_e(g92, state.e);
    resume.push_back(std::move(g92));
    resume.push_back("M82");
  }
  if (state.feed_mm_s > 0) {
    std::string feed = "G1 F";
    append_feed(feed, state.feed_mm_s);
    resume.push_back(std::move(feed));
  }
  resume.insert(resume.end(), options.restore_timers.begin(), options.restore_timers.end());
  return sequence;
}

std::string PauseSequence::text() const {
  std::string out;
  for (const auto* part : {&park, &pause, &resume})
    for (const auto& line : *part) {
      out += line;
      out += '\n';
    }
  return out;
}

}  // namespace zipfab::printer

#include "printer/host_pause.hpp"

#include <algorithm>

#include "printer/gcode_format.hpp"
#include "printer/line_protocol.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

HostPause::HostPause(const profiles::Settings& settings)
    : options_(FirmwarePauseOptions::from_settings(settings)) {
  options_.mode = PauseMode::host;
  cancel_ = split_commands(
      settings.expand_template(settings.get(profiles::key::cancel_gcode), "cancel_gcode"));
  // {park_z} is known only at the pause; every other placeholder is checked now.
  const std::string& rehome = settings.get(profiles::key::pause_rehome_gcode);
  static constexpr std::string_view kParkZ = "{park_z}";
  std::size_t start = 0;
  while (true) {
    auto at = rehome.find(kParkZ, start);
    rehome_parts_.push_back(settings.expand_template(
        std::string_view(rehome).substr(start,
                                        at == std::string::npos ? std::string::npos : at - start),
        "pause_rehome_gcode"));
    if (at == std::string::npos) break;
    start = at + kParkZ.size();
  }
}

double HostPause::park_z(double recorded_z) const {
  return std::max(recorded_z, std::min(recorded_z + options_.lift, options_.max_height));
}

std::vector<std::string> HostPause::rehome_commands(double z) const {
  std::string text;
  for (std::size_t i = 0; i < rehome_parts_.size(); ++i) {
    if (i > 0) append_xyz(text, z);
    text += rehome_parts_[i];
  }
  auto commands = split_commands(text);
  commands.push_back(g0_xy(options_.park_x, options_.park_y, options_.travel_speed_mm_s));
  return commands;
}

std::vector<std::string> HostPause::reheat_bed_commands(double bed_c) const {
  std::string text;
  GcodeDialect(options_.flavour).wait_bed(text, bed_c);
  return split_commands(text);
}

std::string HostPause::message_for(PauseReason reason, const std::string& mesh_name) {
  switch (reason) {
    case PauseReason::mesh:
      return mesh_name.empty() || mesh_name == "none" ? "Place the mesh, then confirm"
                                                      : "Place mesh " + mesh_name + ", confirm";
    case PauseReason::not_responding:
      return "Printer not responding";
    case PauseReason::stray_command:
      return "Stray move: check part";
    case PauseReason::operator_request:
    case PauseReason::none:
      break;
  }
  return "Paused by the operator";
}

HostPause::Plan HostPause::plan(const PauseState& state, double reheat_c, bool relative_xyz,
                                const std::string& message) const {
  FirmwarePauseOptions options = options_;
  options.message = message;
  if (reheat_c > 0) options.hotend_temperature_c = reheat_c;
  PauseSequence sequence = firmware_pause_sequence(options, state);
  Plan plan;
  auto take = [](const std::vector<std::string>& lines, std::vector<std::string>& into) {
    for (const auto& line : lines) {
      auto prepared = LineProtocol::prepare(line);
      if (prepared.kind == LineKind::command) into.push_back(std::move(prepared.text));
    }
  };
  // The park sequence's absolute moves need G90; a print in G91 gets it back on resume.
  if (relative_xyz) plan.park.push_back("G90");
  take(sequence.park, plan.park);
  // record_commands() already drained the planner: the park's own M400 is left out.
  if (!plan.park.empty() && plan.park.front() == "M400") plan.park.erase(plan.park.begin());
  if (marlin_like()) plan.park.push_back("M300 S880 P300");  // beep: someone must come
  take(sequence.resume, plan.resume);
  if (relative_xyz) plan.resume.push_back("G91");
  return plan;
}

}  // namespace zipfab::printer

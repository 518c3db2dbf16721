#include "printer/host_pause.hpp"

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

HostPause::HostPause(const profiles::Settings& settings)
    : options_(FirmwarePauseOptions::from_settings(settings)) {
  options_.mode = PauseMode::host;
  cancel_ =
      split_commands(settings.expand_template(settings.get_string("cancel_gcode"), "cancel_gcode"));
}

std::string HostPause::message_for(PauseReason reason, const std::string& mesh_name) {
  switch (reason) {
    case PauseReason::mesh:
      return mesh_name.empty() || mesh_name == "none" ? "Place the mesh, then confirm"
                                                      : "Place mesh " + mesh_name + ", confirm";
    case PauseReason::not_responding:
      return "Printer not responding";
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

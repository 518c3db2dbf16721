#include "printer/print_job_state.hpp"

#include <fmt/format.h>

namespace zipfab::printer {

std::string_view to_string(JobState state) {
  switch (state) {
    case JobState::idle:
      return "idle";
    case JobState::connecting:
      return "connecting";
    case JobState::printing:
      return "printing";
    case JobState::pausing:
      return "pausing";
    case JobState::paused:
      return "paused";
    case JobState::resuming:
      return "resuming";
    case JobState::cancelling:
      return "cancelling";
    case JobState::done:
      return "done";
    case JobState::cancelled:
      return "cancelled";
    case JobState::failed:
      return "failed";
    case JobState::interrupted:
      return "interrupted";
  }
  return "?";
}

std::string_view to_string(PauseReason reason) {
  switch (reason) {
    case PauseReason::none:
      return "none";
    case PauseReason::mesh:
      return "mesh";
    case PauseReason::operator_request:
      return "operator";
    case PauseReason::not_responding:
      return "not_responding";
    case PauseReason::stray_command:
      return "stray_command";
  }
  return "?";
}

bool is_final(JobState state) {
  return state == JobState::done || state == JobState::cancelled || state == JobState::failed ||
         state == JobState::interrupted;
}

std::string PrintJobState::last_acked_text() const {
  if (last_acked_file_line == 0) return "no line of the file acknowledged yet";
  std::string layer = last_acked_layer >= 0 ? fmt::format("layer {}", last_acked_layer)
                                            : std::string("before the first layer");
  return fmt::format("last acknowledged line {} ({}): {}", last_acked_file_line, layer,
                     last_acked_command);
}

}  // namespace zipfab::printer

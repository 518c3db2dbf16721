// Daemon: what the printer sessions report (layers, pauses, resumes, link events, the end of a
// plate), journalled and pushed to subscribers.
#include <fmt/format.h>

#include "daemon/daemon.hpp"
#include "daemon/job_state_machine.hpp"
#include "daemon/rpc_error.hpp"
#include "daemon/utc_time.hpp"

namespace zipfab::daemon {

namespace {

PauseReason pause_reason_of(printer::PauseReason reason) {
  switch (reason) {
    case printer::PauseReason::mesh:
      return PauseReason::mesh;
    case printer::PauseReason::operator_request:
      return PauseReason::operator_request;
    case printer::PauseReason::not_responding:
      return PauseReason::printer_not_responding;
    case printer::PauseReason::stray_command:
      return PauseReason::stray_command;
    case printer::PauseReason::none:
      break;
  }
  return PauseReason::none;
}

}  // namespace

// ---- what the printers report ---------------------------------------------------------------

void Daemon::on_plate_layer(long long id, int plate, const printer::PrintJobState& state) {
  auto* found = jobs_.unfinished(id);
  // Layer -1 is the start G-code: the first layer event is the first printed layer.
  if (!found || state.last_acked_layer < 0) return;
  auto& entry = *found;
  const int layers = entry.job.plates.at(static_cast<std::size_t>(plate - 1)).layers;
  record(entry, "layer", entry.job.status,
         {{"plate", plate},
          {"layer", state.last_acked_layer},
          {"layers", layers},
          {"line", state.last_acked_file_line},
          {"commands_acked", state.commands_acked}},
         false);
  entry.journal->sync_progress();
  if (state.resend_requests != entry.last_link.resend_requests ||
      state.lines_resent != entry.last_link.lines_resent ||
      state.timeouts != entry.last_link.timeouts) {
    entry.last_link = state;
    record(entry, "resends", entry.job.status,
           {{"plate", plate},
            {"resend_requests", state.resend_requests},
            {"lines_resent", state.lines_resent},
            {"timeouts", state.timeouts}},
           false);
  }
}

void Daemon::on_plate_paused(long long id, int plate, const printer::PauseEvent& event) {
  auto* found = jobs_.unfinished(id);
  if (!found) return;
  auto& entry = *found;
  entry.journal->sync_progress();
  // Attention comes for a pause already waiting: its wait goes on.
  if (!event.attention || entry.job.status != JobStatus::paused)
    entry.job.waiting_since_unix_s = unix_now_s();
  entry.attention = event.attention;
  nlohmann::json fields = {
      {"plate", plate},
      {"reason", std::string(to_string(pause_reason_of(event.reason)))},
      {"message", event.message},
      {"layer", event.layer},
      {"z", event.marker_z},
      {"position",
       {{"x", event.recorded.x},
        {"y", event.recorded.y},
        {"z", event.recorded.z},
        {"e", event.recorded.e}}},
      {"relative_e", event.recorded.relative_e},
      {"relative_xyz", event.relative_xyz},
      {"feed_mm_s", event.recorded.feed_mm_s},
      {"reheat_c", event.reheat_c},
      {"marker_line", event.marker_file_line},
      {"last_acked_line", event.last_acked_file_line},
      {"commands_acked", sessions_.at(entry.job.printer)->snapshot().commands_acked},
      {"timers_disarmed", event.timers_disarmed}};
  if (event.attention) {
    fields["attention"] = event.attention->message;
    fields["heaters_off"] = event.attention->heaters_off;
    fields["position_lost"] = event.attention->position_lost;
  }
  record(entry, "paused", JobStatus::paused, std::move(fields));
}

void Daemon::on_plate_resumed(long long id, int plate, const printer::ResumeEvent& event) {
  auto* found = jobs_.unfinished(id);
  if (!found) return;
  auto& entry = *found;
  entry.attention.reset();
  if (event.timers_restored.empty()) return;
  std::string commands;
  for (const auto& command : event.timers_restored)
    commands += (commands.empty() ? "" : ", ") + command;
  record(entry, "message", entry.job.status,
         {{"plate", plate},
          {"message", "the printer's idle timers are restored: " + commands},
          {"timers_restored", event.timers_restored},
          {"resume_mode", std::string(to_string(event.mode))}});
}

void Daemon::on_plate_message(long long id, int plate, const std::string& text) {
  auto* found = jobs_.unfinished(id);
  if (!found) return;
  record(*found, "message", found->job.status, {{"plate", plate}, {"message", text}}, false);
}

void Daemon::on_plate_link(long long id, int plate, const std::string& event,
                           const nlohmann::json& fields) {
  auto* found = jobs_.unfinished(id);
  if (!found) return;
  nlohmann::json with = fields;
  with["plate"] = plate;
  record(*found, event, found->job.status, with, event == "stray-command");
}

void Daemon::on_plate_finished(long long id, int plate, const printer::PrintJobState& state) {
  auto* found = jobs_.find(id);
  if (!found) return;
  auto& entry = *found;
  entry.streaming = false;
  if (is_final(entry.job.status)) return;
  entry.journal->write_progress(
      {plate, state.last_acked_file_line, state.last_acked_layer, state.commands_acked});
  entry.journal->sync_progress();
  const nlohmann::json where = {{"plate", plate},
                                {"last_acked_line", state.last_acked_file_line},
                                {"last_acked_layer", state.last_acked_layer}};
  auto with = [&](nlohmann::json fields) {
    fields.update(where);
    return fields;
  };
  if (entry.cancelling_restored) {
    entry.cancelling_restored = false;
    std::string message =
        state.state == printer::JobState::cancelled
            ? "cancelled by the operator while paused after a restart: the printer was found "
              "parked and the cancel G-code switched its heaters off"
            : fmt::format(
                  "cancelled by the operator while paused after a restart; the cancel "
                  "G-code was not sent: {}",
                  state.message);
    record(entry, "cancelled", JobStatus::cancelled,
           with({{"message", message}, {"user", entry.cancel_user}}));
    if (!stopping_) schedule();
    return;
  }
  switch (state.state) {
    case printer::JobState::done: {
      record(entry, "plate-done", JobStatus::printing,
             with({{"resend_requests", state.resend_requests},
                   {"lines_resent", state.lines_resent},
                   {"commands_acked", state.commands_acked}}));
      if (plate < static_cast<int>(entry.job.plates.size())) {
        entry.job.waiting_since_unix_s = unix_now_s();
        record(entry, "awaiting-bed-clear", JobStatus::awaiting_bed_clear,
               {{"plate", plate + 1},
                {"message", fmt::format("plate {} is done: take it off and clear the bed for "
                                        "plate {} of {}",
                                        plate, plate + 1, entry.job.plates.size())}});
      } else {
        record(entry, "done", JobStatus::done,
               {{"message", fmt::format("{} plate(s) printed", entry.job.plates.size())}});
      }
      break;
    }
    case printer::JobState::cancelled:
      record(entry, "cancelled", JobStatus::cancelled,
             with({{"message", state.message}, {"user", entry.cancel_user}}));
      break;
    case printer::JobState::interrupted:
      record(entry, "interrupted", JobStatus::interrupted, with({{"message", state.message}}));
      break;
    default:
      record(entry, "failed", JobStatus::failed, with({{"message", state.message}}));
      break;
  }
  if (stopping_) return;
  schedule();
}

}  // namespace zipfab::daemon

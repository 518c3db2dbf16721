// Daemon: the control protocol's job methods (job.submit, job.list, job.get, job.pause,
// job.resume, job.cancel).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "core/excerpt.hpp"
#include "core/input_error.hpp"
#include "daemon/daemon.hpp"
#include "daemon/job_state_machine.hpp"
#include "daemon/rpc_error.hpp"
#include "daemon/rpc_params.hpp"
#include "daemon/utc_time.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::daemon {

void Daemon::register_job_methods() {
  methods_.add(
      "job.submit", [this](const RpcCall& call) { return job_submit(call); }, true);
  methods_.add("job.list", [this](const RpcCall& call) { return job_list(call); });
  methods_.add("job.get", [this](const RpcCall& call) { return job_get(call); });
  methods_.add("job.pause", [this](const RpcCall& call) { return job_pause(call); });
  methods_.add(
      "job.resume", [this](const RpcCall& call) { return job_resume(call); }, true);
  methods_.add("job.cancel", [this](const RpcCall& call) { return job_cancel(call); });
}

const std::string& Daemon::mesh_of(JobEntry& entry) {
  if (!entry.mesh && !entry.job.plates.empty()) {
    entry.mesh = "";
    try {
      const auto settings = JobPreparer::plate_settings(manifest_of(entry, 1));
      if (settings.get(profiles::key::mesh_embed))
        entry.mesh = settings.get(profiles::key::mesh_name);
    } catch (const std::exception& error) {
      spdlog::warn("job {}: {}", entry.job.id, error.what());
    }
  }
  static const std::string none;
  return entry.mesh ? *entry.mesh : none;
}

nlohmann::json Daemon::job_json(JobEntry& entry) {
  auto out = entry.job.to_json();
  out["mesh"] = mesh_of(entry);
  out["attention"] = entry.attention ? nlohmann::json(entry.attention->message) : nullptr;
  // Between layer events the streamer knows better how far the plate is.
  if (entry.streaming && entry.job.status == JobStatus::printing) {
    const auto live = sessions_.at(entry.job.printer)->snapshot();
    auto& progress = out["progress"];
    if (live.commands_acked > progress.value("commands_acked", std::uint64_t{0})) {
      progress["commands_acked"] = live.commands_acked;
      progress["last_acked_line"] = live.last_acked_file_line;
      progress["last_acked_layer"] = live.last_acked_layer;
      const auto total = progress.value("commands_total", std::uint64_t{0});
      if (total > 0)
        progress["percent"] = std::floor(static_cast<double>(live.commands_acked) * 1000.0 /
                                         static_cast<double>(total)) /
                              10.0;
    }
  }
  return out;
}

JobEntry& Daemon::job_param(const RpcCall& call) {
  auto it = call.params.find("job");
  if (it != call.params.end() && !it->is_null()) {
    long long id = 0;
    if (it->is_number_unsigned() &&
        it->get<std::uint64_t>() > static_cast<std::uint64_t>(LLONG_MAX)) {
      throw RpcError(rpc_code::invalid_params, "job: expected a job number");
    } else if (it->is_number_integer()) {
      id = it->get<long long>();
    } else if (it->is_string()) {
      try {
        std::size_t used = 0;
        id = std::stoll(it->get<std::string>(), &used);
        if (used != it->get<std::string>().size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw RpcError(rpc_code::invalid_params, "job: expected a job number");
      }
    } else {
      throw RpcError(rpc_code::invalid_params, "job: expected a job number");
    }
    auto* found = jobs_.find(id);
    if (!found) throw RpcError(rpc_code::not_found, fmt::format("no job {}", id));
    return *found;
  }
  const std::string printer = printer_param(call, true);
  if (auto* entry = jobs_.active(printer)) return *entry;
  if (auto* entry = jobs_.oldest_ready(printer)) return *entry;
  throw RpcError(rpc_code::not_found, fmt::format("printer {} has no active job", printer));
}

namespace {

// What job.submit is to take in: a file the daemon reads (an absolute path) or the content itself.
struct SubmitInput {
  std::string path;  // "" when the content came in the request
  std::string file_name;
  std::string content;
};

SubmitInput submit_input(const RpcCall& call) {
  SubmitInput in{param_string(call, "path", false), param_string(call, "file_name", false), {}};
  if (in.path.empty()) {
    if (!call.params.contains("content_base64"))
      throw RpcError(rpc_code::invalid_params, "path: required (or content_base64 and file_name)");
    in.content = base64_decode(param_string(call, "content_base64", true));
    if (in.file_name.empty())
      throw RpcError(rpc_code::invalid_params, "file_name: required with content_base64");
  } else {
    // The file system would read only up to a NUL: "/etc/passwd\u0000.gcode" is /etc/passwd.
    if (in.path.find('\0') != std::string::npos)
      throw RpcError(rpc_code::invalid_params, "path: contains a NUL character");
    if (!std::filesystem::path(in.path).is_absolute())
      throw RpcError(rpc_code::invalid_params,
                     fmt::format("path: '{}' is not absolute (the daemon has its own working "
                                 "directory)",
                                 excerpt(in.path)));
    try {
      ::close(JobJournal::open_input(in.path).first);
    } catch (const std::exception& error) {
      throw RpcError(rpc_code::invalid_params, fmt::format("path: {}", excerpt(error.what(), 240)));
    }
    if (in.file_name.empty()) in.file_name = std::filesystem::path(in.path).filename().string();
  }
  const std::string& name = in.file_name;
  if (name.find('/') != std::string::npos || name.find('\0') != std::string::npos || name == "." ||
      name == ".." || name.size() > 200)
    throw RpcError(rpc_code::invalid_params,
                   fmt::format("file_name: '{}' is not a file name", excerpt(name)));
  return in;
}

// "kind", else the file name's extension.
JobKind submit_kind(const RpcCall& call, const std::string& file_name) {
  if (std::string text = param_string(call, "kind", false); !text.empty()) {
    const auto kind = job_kind_from(text);
    if (!kind)
      throw RpcError(rpc_code::invalid_params,
                     fmt::format("kind: '{}' is not design, stl or gcode", excerpt(text)));
    return *kind;
  }
  const auto kind = job_kind_for_file(file_name);
  if (!kind)
    throw RpcError(rpc_code::invalid_params,
                   fmt::format("kind: cannot tell the kind of '{}' from its extension (.yaml, "
                               ".stl, .obj, .off, .ply, .3mf, .gcode): give kind",
                               excerpt(file_name)));
  return *kind;
}

// The job's options: the mesh and material profiles (each must resolve) and `set` overrides.
nlohmann::json submit_options(const RpcCall& call) {
  nlohmann::json options = nlohmann::json::object();
  const profiles::ProfileLoader loader;
  for (const char* key : {"mesh", "material"}) {
    if (std::string value = param_string(call, key, false); !value.empty()) {
      try {
        loader.resolve(key, value);
      } catch (const InputError& error) {
        throw RpcError(rpc_code::invalid_params, fmt::format("{}: {}", key, error.what()));
      }
      options[key] = value;
    }
  }
  if (auto it = call.params.find("set"); it != call.params.end() && !it->is_null()) {
    if (!it->is_array())
      throw RpcError(rpc_code::invalid_params, "set: expected a list of key=value");
    for (const auto& item : *it) {
      if (!item.is_string() || item.get<std::string>().find('=') == std::string::npos)
        throw RpcError(rpc_code::invalid_params, "set: expected a list of key=value");
    }
    options["set"] = *it;
  }
  if (auto it = call.params.find("slicer_pause"); it != call.params.end() && !it->is_null()) {
    if (!it->is_boolean())
      throw RpcError(rpc_code::invalid_params, "slicer_pause: expected true or false");
    if (it->get<bool>()) options["slicer_pause"] = true;
  }
  return options;
}

}  // namespace

nlohmann::json Daemon::job_submit(const RpcCall& call) {
  const std::string printer = printer_param(call, true);
  const SubmitInput in = submit_input(call);
  const JobKind kind = submit_kind(call, in.file_name);
  const nlohmann::json options = submit_options(call);
  std::string name = param_string(call, "name", false);
  if (name.size() > 200) throw RpcError(rpc_code::invalid_params, "name: longer than 200 bytes");
  if (name.empty()) name = std::filesystem::path(in.file_name).stem().string();

  const long long id = jobs_.take_id();
  const auto jobs_dir = config_.state_dir / "jobs";
  JobEntry entry;
  try {
    entry.journal = std::make_unique<JobJournal>(
        in.path.empty() ? JobJournal::create_from_content(jobs_dir, id, in.file_name, in.content)
                        : JobJournal::create(jobs_dir, id, in.file_name, in.path));
  } catch (const std::exception& error) {
    throw RpcError(rpc_code::internal_error,
                   fmt::format("cannot create job {}: {}", id, error.what()));
  }
  entry.job.id = id;
  auto& job_entry = jobs_.add(id, std::move(entry));
  record(job_entry, "submitted", JobStatus::queued,
         {{"printer", printer},
          {"kind", std::string(to_string(kind))},
          {"input", in.file_name},
          {"name", name},
          {"source", in.path.empty() ? nlohmann::json(nullptr) : nlohmann::json(in.path)},
          {"user", call.peer.to_json()},
          {"options", options}});
  prepare(job_entry);
  return {{"job", job_json(job_entry)}};
}

nlohmann::json Daemon::job_list(const RpcCall& call) {
  const std::string printer = param_string(call, "printer", false);
  bool active_only = false;
  if (auto it = call.params.find("active"); it != call.params.end() && it->is_boolean())
    active_only = it->get<bool>();
  nlohmann::json list = nlohmann::json::array();
  for (auto& [id, entry] : jobs_) {
    if (!printer.empty() && entry.job.printer != printer) continue;
    if (active_only && is_final(entry.job.status)) continue;
    list.push_back(job_json(entry));
  }
  return {{"jobs", list}};
}

nlohmann::json Daemon::job_get(const RpcCall& call) {
  auto& entry = job_param(call);
  auto out = job_json(entry);
  if (auto it = call.params.find("events"); it != call.params.end() && it->is_boolean() && *it) {
    out["events"] = entry.journal->read_events();
  }
  return out;
}

nlohmann::json Daemon::job_pause(const RpcCall& call) {
  auto& entry = job_param(call);
  if (entry.job.status != JobStatus::printing || !entry.streaming)
    throw RpcError(rpc_code::wrong_state,
                   fmt::format("job {} is {}: only a printing job can be paused", entry.job.id,
                               to_string(entry.job.status)));
  sessions_.at(entry.job.printer)->pause();
  record(entry, "requested", entry.job.status,
         {{"action", "pause"}, {"user", call.peer.to_json()}, {"plate", entry.job.plate}});
  return {{"job", job_json(entry)}};
}

nlohmann::json Daemon::job_resume(const RpcCall& call) {
  const std::string confirm_text = param_string(call, "confirm", true);
  const auto confirm = confirmation_from(confirm_text);
  if (!confirm)
    throw RpcError(rpc_code::invalid_params,
                   fmt::format("confirm: '{}' is not mesh-placed, bed-cleared or resume",
                               excerpt(confirm_text)));
  auto& entry = job_param(call);
  auto& job = entry.job;
  const auto needed = confirmation_needed(job.status, job.pause_reason());
  if (!needed)
    throw RpcError(rpc_code::wrong_state,
                   fmt::format("job {} is {}: nothing to confirm", job.id, to_string(job.status)));
  if (*needed != *confirm) {
    std::string what = job.status == JobStatus::awaiting_bed_clear
                           ? "waiting for the bed to be cleared"
                           : fmt::format("paused ({})", to_string(job.pause_reason()));
    throw RpcError(rpc_code::wrong_state,
                   fmt::format("job {} is {}: confirm with {}, not {}", job.id, what,
                               to_string(*needed), to_string(*confirm)));
  }
  if (entry.cancelling_restored)
    throw RpcError(rpc_code::wrong_state, fmt::format("job {} is being cancelled", job.id));
  const std::string recover = param_string(call, "recover", false);
  auto mode = printer::ResumeMode::normal;
  if (recover == "reheat") {
    mode = printer::ResumeMode::reheat;
  } else if (recover == "rehome") {
    mode = printer::ResumeMode::rehome;
  } else if (!recover.empty()) {
    throw RpcError(rpc_code::invalid_params,
                   fmt::format("recover: '{}' is not reheat or rehome", excerpt(recover)));
  }
  if (entry.attention) {
    if (auto refusal = entry.attention->refusal(mode))
      throw RpcError(rpc_code::wrong_state, fmt::format("job {}: {}", job.id, *refusal));
  }
  auto& session = *sessions_.at(job.printer);
  if (!entry.streaming && session.busy())
    throw RpcError(rpc_code::wrong_state,
                   fmt::format("printer {} is still busy with another plate", job.printer));
  if (!entry.streaming) {
    // The next plate, or a pause from before a restart: nothing changes until the port opens.
    if (auto problem = session.open_port(manifest_of(entry, job.plate)))
      throw RpcError(rpc_code::wrong_state,
                     fmt::format("printer {} is offline: {}; connect it and confirm again",
                                 job.printer, *problem));
  }
  const double wait_s = std::max(0.0, unix_now_s() - job.waiting_since_unix_s);
  record(entry, "confirmed", job.status,
         {{"kind", std::string(to_string(*confirm))},
          {"user", call.peer.to_json()},
          {"wait_s", std::round(wait_s * 10) / 10},
          {"plate", job.plate},
          {"recover", recover.empty() ? nlohmann::json(nullptr) : nlohmann::json(recover)}});
  if (job.status == JobStatus::awaiting_bed_clear) {
    set_bed_clear(job.printer, true);
    start_plate(entry, job.plate, std::nullopt);
  } else if (entry.streaming) {
    record(entry, "resumed", JobStatus::printing, {{"plate", job.plate}});
    session.resume(mode);
  } else {
    // Paused before zipfabd restarted: reopen the port and restore the pause.
    start_plate(entry, job.plate, resume_point_of(job), false, mode);
  }
  return {{"job", job_json(entry)}};
}

printer::ResumePoint Daemon::resume_point_of(const Job& job) {
  const auto& pause = *job.pause;
  printer::ResumePoint point;
  point.pause.reason = pause.reason == PauseReason::mesh ? printer::PauseReason::mesh
                       : pause.reason == PauseReason::stray_command
                           ? printer::PauseReason::stray_command
                           : printer::PauseReason::operator_request;
  point.pause.message = pause.message;
  point.pause.layer = pause.layer;
  point.pause.marker_z = pause.marker_z;
  point.pause.recorded.x = pause.x;
  point.pause.recorded.y = pause.y;
  point.pause.recorded.z = pause.z;
  point.pause.recorded.e = pause.e;
  point.pause.recorded.relative_e = pause.relative_e;
  point.pause.recorded.feed_mm_s = pause.feed_mm_s;
  point.pause.reheat_c = pause.reheat_c;
  point.pause.relative_xyz = pause.relative_xyz;
  point.pause.marker_file_line = pause.marker_line;
  point.pause.last_acked_file_line = pause.last_acked_line;
  point.commands_acked = 0;  // counted again from the file up to the pause
  return point;
}

nlohmann::json Daemon::job_cancel(const RpcCall& call) {
  auto& entry = job_param(call);
  auto& job = entry.job;
  if (is_final(job.status))
    throw RpcError(rpc_code::wrong_state,
                   fmt::format("job {} is {}: nothing to cancel", job.id, to_string(job.status)));
  auto& session = *sessions_.at(job.printer);
  if (entry.streaming) {
    entry.cancel_user = call.peer.to_json();
    session.cancel();
    record(entry, "requested", job.status,
           {{"action", "cancel"}, {"user", call.peer.to_json()}, {"plate", job.plate}});
    return {{"job", job_json(entry)}};
  }
  nlohmann::json fields = {{"user", call.peer.to_json()},
                           {"plate", job.plate},
                           {"message", "cancelled by the operator"}};
  if (job.status == JobStatus::paused && job.pause && !session.busy()) {
    // Paused before zipfabd restarted: the printer is parked with its heaters at standby. The
    // port is reopened without a reset and, once the printer is found parked, the cancel
    // G-code switches them off; on_plate_finished records the outcome.
    const auto offline = session.open_port(manifest_of(entry, job.plate));
    if (!offline) {
      entry.cancel_user = call.peer.to_json();
      entry.cancelling_restored = true;
      record(entry, "requested", job.status,
             {{"action", "cancel"}, {"user", call.peer.to_json()}, {"plate", job.plate}});
      start_plate(entry, job.plate, resume_point_of(job), true);
      return {{"job", job_json(entry)}};
    }
    fields["message"] = fmt::format(
        "cancelled by the operator while paused after a restart; printer {} is offline ({}): "
        "its heaters were not switched off",
        job.printer, *offline);
  }
  *entry.cancelled = true;
  if (job.status == JobStatus::paused) set_bed_clear(job.printer, false);
  record(entry, "cancelled", JobStatus::cancelled, fields);
  schedule();
  return {{"job", job_json(entry)}};
}

}  // namespace zipfab::daemon

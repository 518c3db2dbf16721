#include "daemon/daemon.hpp"

#include <fmt/format.h>
#include <grp.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <boost/asio/post.hpp>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <fstream>

#include "daemon/job_preparer.hpp"
#include "daemon/job_state_machine.hpp"
#include "daemon/journal_salvage.hpp"
#include "daemon/rpc_error.hpp"
#include "printer/atomic_file_set.hpp"
#include "profiles/contained.hpp"
#include "profiles/excerpt.hpp"
#include "profiles/input_error.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::daemon {

namespace {

using Clock = std::chrono::steady_clock;

double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string base64_decode(const std::string& text) {
  static const std::string alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned value = 0;
  int bits = -8;
  for (char c : text) {
    if (c == '=' || c == '\n' || c == '\r') continue;
    auto index = alphabet.find(c);
    if (index == std::string::npos)
      throw RpcError(rpc_code::invalid_params, "content_base64: not base64");
    value = (value << 6) | static_cast<unsigned>(index);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((value >> bits) & 0xff));
      bits -= 8;
    }
  }
  return out;
}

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

std::string param_string(const RpcCall& call, const char* key, bool required) {
  auto it = call.params.find(key);
  if (it == call.params.end() || it->is_null()) {
    if (required) throw RpcError(rpc_code::invalid_params, fmt::format("{}: required", key));
    return {};
  }
  if (!it->is_string())
    throw RpcError(rpc_code::invalid_params, fmt::format("{}: expected a string", key));
  return it->get<std::string>();
}

}  // namespace

Daemon::Daemon(DaemonConfig config)
    : config_(std::move(config)), signals_(io_, SIGTERM, SIGINT), tick_timer_(io_) {}

Daemon::~Daemon() {
  {
    std::lock_guard lock(work_mutex_);
    work_stop_ = true;
  }
  work_ready_.notify_all();
  if (worker_.joinable()) worker_.join();
}

// ---- start-up ---------------------------------------------------------------------------------

void Daemon::validate(const DaemonConfig& config) {
  for (const auto& printer : config.printers) {
    const auto where = fmt::format("{}:{}: printer {}", config.source.string(),
                                   printer.line_in_file, printer.name);
    try {
      // Loading them is the check: every profile found and valid, and their layering.
      JobPreparer::settings_for(nlohmann::json::object(), printer);
    } catch (const InputError& error) {
      throw InputError(fmt::format("{}: {}", where, error.what()));
    }
  }
}

void Daemon::load_bed_state() {
  for (const auto& printer : config_.printers) {
    bool clear = true;  // a printer this daemon never printed on
    std::ifstream in(config_.state_dir / "printers" / (printer.name + ".json"));
    if (in) {
      auto state = nlohmann::json::parse(in, nullptr, false);
      if (!state.is_discarded() && state.contains("bed_clear")) clear = state["bed_clear"];
    }
    bed_clear_[printer.name] = clear;
  }
}

void Daemon::set_bed_clear(const std::string& printer, bool clear) {
  if (bed_clear_[printer] == clear) return;
  bed_clear_[printer] = clear;
  // Durable like the journal: after a power cut a bed with a print on it must not read clear.
  printer::AtomicFileSet files(config_.state_dir / "printers");
  files.open(printer + ".json") << nlohmann::json{{"bed_clear", clear}}.dump() << "\n";
  files.commit();
}

void Daemon::recover_jobs() {
  const auto jobs_dir = config_.state_dir / "jobs";
  std::filesystem::create_directories(jobs_dir);
  for (const auto& [id, dir] : JobJournal::list(jobs_dir)) {
    next_id_ = std::max(next_id_, id + 1);
    JobEntry entry;
    std::optional<JournalDamage> damage;
    std::optional<JournalDamage> progress_damage;
    try {
      auto salvaged = JournalSalvage::open(dir);
      if (!salvaged.warning.empty()) spdlog::warn("job {}: {}", id, salvaged.warning);
      if (salvaged.job.last_seq == 0) {
        spdlog::warn("job {}: {} has no events; skipped", id, dir.string());
        continue;
      }
      entry.job = std::move(salvaged.job);
      entry.journal = std::make_unique<JobJournal>(std::move(salvaged.journal));
      damage = std::move(salvaged.events_damage);
      progress_damage = std::move(salvaged.progress_damage);
    } catch (const std::exception& error) {
      spdlog::error("job {}: the journal can neither be read nor repaired, left as it is: {}", id,
                    error.what());
      continue;
    }
    auto [it, inserted] = jobs_.emplace(id, std::move(entry));
    auto& recovered = it->second;
    // The progress record matters only to a plate that was printing: its last line.
    if (progress_damage && !damage && recovered.job.status != JobStatus::printing) {
      spdlog::warn("job {}: {}; not needed by a job that is {}", id, progress_damage->message(),
                   to_string(recovered.job.status));
      progress_damage.reset();
    }
    if (damage || progress_damage) {
      fail_damaged(recovered, damage ? *damage : *progress_damage);
      continue;
    }
    if (!config_.printer(recovered.job.printer) && !is_final(recovered.job.status)) {
      spdlog::warn("job {}: printer {} is no longer configured", id, recovered.job.printer);
    }
    if (config_.printer(recovered.job.printer)) recover_job(recovered);
  }
}

void Daemon::fail_damaged(JobEntry& entry, const JournalDamage& damage) {
  const std::string message = damage.message();
  spdlog::error("job {}: {}", entry.job.id, message);
  // Damage after the job ended costs nothing more: it stays as it ended.
  if (is_final(entry.job.status)) return;
  // What happened after the damage is unknown: a part may be on the bed.
  if (config_.printer(entry.job.printer)) set_bed_clear(entry.job.printer, false);
  record(entry, "failed", JobStatus::failed,
         {{"message", message},
          {"plate", entry.job.plate},
          {"last_acked_line", entry.job.last_acked_line},
          {"last_acked_layer", entry.job.last_acked_layer},
          {"journal_damage",
           {{"file", damage.file},
            {"line", damage.line},
            {"why", damage.why},
            {"kept_as", damage.kept_as}}}});
}

void Daemon::recover_job(JobEntry& entry) {
  auto& job = entry.job;
  switch (job.status) {
    case JobStatus::queued:
      prepare(entry);
      break;
    case JobStatus::preparing:
      record(entry, "requeued", JobStatus::queued,
             {{"message", "zipfabd restarted while preparing: prepared again"}});
      prepare(entry);
      break;
    case JobStatus::printing: {
      // The printer went on without us, or stopped: either way the plate is lost. The progress
      // record holds the last line the printer acknowledged.
      auto line = job.last_acked_line;
      auto layer = job.last_acked_layer;
      if (auto progress = entry.journal->read_progress();
          progress && progress->plate == job.plate && progress->line >= line) {
        line = progress->line;
        layer = progress->layer;
      }
      record(entry, "interrupted", JobStatus::interrupted,
             {{"message", fmt::format("zipfabd stopped while printing plate {}; last acknowledged "
                                      "line {} (layer {})",
                                      job.plate, line, layer)},
              {"plate", job.plate},
              {"last_acked_line", line},
              {"last_acked_layer", layer}});
      set_bed_clear(job.printer, false);
      break;
    }
    case JobStatus::paused:
      if (job.pause && job.pause->reason != PauseReason::printer_not_responding) {
        record(entry, "recovered", JobStatus::paused,
               {{"message", fmt::format("zipfabd restarted; still paused ({}): confirm to resume "
                                        "on the same printer",
                                        to_string(job.pause->reason))}});
      } else {
        record(entry, "interrupted", JobStatus::interrupted,
               {{"message", "zipfabd restarted while the printer was not responding"},
                {"plate", job.plate},
                {"last_acked_line", job.last_acked_line},
                {"last_acked_layer", job.last_acked_layer}});
        set_bed_clear(job.printer, false);
      }
      break;
    case JobStatus::awaiting_bed_clear:
      record(entry, "recovered", JobStatus::awaiting_bed_clear,
             {{"message", "zipfabd restarted; still waiting for the bed to be cleared"}});
      break;
    default:
      break;  // ready waits for its printer; final states stay as they are
  }
}

int Daemon::run() {
  started_ = Clock::now();
  validate(config_);
  std::optional<gid_t> group;
  if (!config_.group.empty()) {
    struct group* entry = ::getgrnam(config_.group.c_str());
    if (!entry)
      throw InputError(fmt::format("{}: group: no group named '{}' on this machine",
                                   config_.source.string(), config_.group));
    group = entry->gr_gid;
  }
  std::filesystem::create_directories(config_.state_dir);
  if (config_.socket_path.has_parent_path())
    std::filesystem::create_directories(config_.socket_path.parent_path());

  for (const auto& printer : config_.printers) {
    sessions_[printer.name] =
        std::make_unique<PrinterSession>(io_, printer, config_.state_dir, *this);
  }
  load_bed_state();
  worker_ = std::thread([this] { worker_loop(); });
  recover_jobs();

  ControlServerOptions options;
  options.socket_path = config_.socket_path;
  options.group = group;
  server_ = std::make_unique<ControlServer>(io_, options,
                                            [this](const RpcCall& call) { return dispatch(call); });
  server_->start();
  spdlog::info("zipfabd {} listening on {} ({} printer(s), {} job(s) in {})", ZIPFAB_VERSION,
               config_.socket_path.string(), config_.printers.size(), jobs_.size(),
               config_.state_dir.string());

  signals_.async_wait([this](const boost::system::error_code& error, int) {
    if (!error) begin_stop();
  });
  schedule();
  tick();
  notifier_.ready(fmt::format("{} printer(s), {} job(s)", config_.printers.size(), jobs_.size()));
  // Every handler contains its own failures; this is the last net, so that one that slipped
  // through costs its own step, not every printer's print.
  for (;;) {
    if (contained("zipfabd: an event-loop handler", [this] { io_.run(); })) break;
  }
  return exit_code_;
}

// ---- the journal ------------------------------------------------------------------------------

nlohmann::json Daemon::record(JobEntry& entry, const std::string& type, JobStatus state,
                              nlohmann::json fields, bool durable) {
  if (state != entry.job.status) JobStateMachine::check(entry.job.id, entry.job.status, state);
  fields["event"] = type;
  fields["state"] = std::string(to_string(state));
  auto written = entry.journal->append(std::move(fields), durable);
  const auto before = entry.job.status;
  entry.job.apply(written);
  // Time spent printing, for the ETA: counted while the state is printing.
  if (before == JobStatus::printing && entry.job.status != JobStatus::printing) {
    entry.printing_s += std::chrono::duration<double>(Clock::now() - entry.printing_since).count();
  } else if (before != JobStatus::printing && entry.job.status == JobStatus::printing) {
    entry.printing_since = Clock::now();
  }
  if (server_) {
    server_->notify("notify.event", written);
    if (type != "layer") push_status(entry.job.printer);
  }
  return written;
}

void Daemon::push_status(const std::string& printer) {
  if (!server_ || !sessions_.count(printer)) return;
  server_->notify("notify.status", printer_status_of(printer));
}

// ---- the queue --------------------------------------------------------------------------------

void Daemon::post_work(std::function<void()> work) {
  {
    std::lock_guard lock(work_mutex_);
    work_.push_back(std::move(work));
  }
  work_ready_.notify_one();
}

void Daemon::post_contained(std::string what, std::function<void()> work) {
  boost::asio::post(io_,
                    [what = std::move(what), work = std::move(work)] { contained(what, work); });
}

void Daemon::worker_loop() {
  while (true) {
    std::function<void()> work;
    {
      std::unique_lock lock(work_mutex_);
      work_ready_.wait(lock, [&] { return work_stop_ || !work_.empty(); });
      if (work_stop_) return;
      work = std::move(work_.front());
      work_.pop_front();
    }
    contained("zipfabd: the worker thread", work);
  }
}

void Daemon::prepare(JobEntry& entry) {
  const long long id = entry.job.id;
  const auto kind = entry.job.kind;
  const auto input = entry.journal->input_dir() / entry.job.input;
  const auto options = entry.job.options;
  const auto printer = *config_.printer(entry.job.printer);
  const auto dir = entry.journal->dir();
  auto cancelled = entry.cancelled;
  post_work([this, id, kind, input, options, printer, dir, cancelled] {
    if (*cancelled) return;
    post_contained(fmt::format("job {}: preparing", id), [this, id] {
      auto it = jobs_.find(id);
      if (it != jobs_.end() && it->second.job.status == JobStatus::queued)
        record(it->second, "preparing", JobStatus::preparing);
    });
    std::string failure;
    try {
      auto prepared = JobPreparer::prepare(kind, input, options, printer, dir);
      post_contained(fmt::format("job {}: prepared", id),
                     [this, id, prepared = std::move(prepared)]() mutable {
                       on_prepared(id, std::move(prepared));
                     });
      return;
    } catch (const std::exception& error) {
      failure = error.what();
    } catch (...) {
      failure = "preparing failed with an exception that is not a std::exception";
    }
    post_contained(fmt::format("job {}: preparing failed", id),
                   [this, id, failure] { on_prepare_failed(id, failure); });
  });
}

void Daemon::on_prepared(long long id, PreparedJob prepared) {
  auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second.job.status != JobStatus::preparing) return;
  nlohmann::json plates = nlohmann::json::array();
  for (const auto& plate : prepared.plates) plates.push_back(plate.to_json());
  nlohmann::json artifacts = nlohmann::json::array();
  for (const auto& artifact : prepared.artifacts) artifacts.push_back(artifact.to_json());
  nlohmann::json fields = {
      {"plates", plates},
      {"artifacts", artifacts},
      {"artifacts_dir", std::filesystem::absolute(prepared.artifacts_dir).string()}};
  // What the repair of a mesh job fixed, in the journal (and so in `zipfab log`).
  if (prepared.mesh_repair.is_object()) fields["mesh_repair"] = prepared.mesh_repair;
  record(it->second, "prepared", JobStatus::ready, fields);
  if (prepared.plates.empty()) {
    finish_without_prints(it->second);
    return;
  }
  schedule();
}

void Daemon::finish_without_prints(JobEntry& entry) {
  record(entry, "done", JobStatus::done,
         {{"message",
           fmt::format("nothing to print; {} artifact{} in {}", entry.job.artifacts.size(),
                       entry.job.artifacts.size() == 1 ? "" : "s", entry.job.artifacts_dir)}});
}

void Daemon::on_prepare_failed(long long id, const std::string& message) {
  auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second.job.status != JobStatus::preparing) return;
  record(it->second, "failed", JobStatus::failed, {{"message", message}});
}

Daemon::JobEntry* Daemon::active_job(const std::string& printer) {
  for (auto& [id, entry] : jobs_) {
    if (entry.job.printer != printer) continue;
    auto status = entry.job.status;
    if (status == JobStatus::printing || status == JobStatus::paused ||
        status == JobStatus::awaiting_bed_clear)
      return &entry;
  }
  return nullptr;
}

void Daemon::schedule() {
  if (stopping_) return;
  for (auto& [name, session] : sessions_) {
    if (session->busy() || active_job(name)) continue;
    for (auto& [id, entry] : jobs_) {
      if (entry.job.printer != name || entry.job.status != JobStatus::ready) continue;
      if (entry.job.plates.empty()) {  // stopped between its prepared and done events
        finish_without_prints(entry);
        continue;
      }
      if (bed_clear_[name]) {
        if (auto problem = session->open_port(manifest_of(entry, 1))) {
          wait_for_printer(entry, *problem);
        } else {
          entry.waiting_for_printer.clear();
          start_plate(entry, 1, std::nullopt);
        }
      } else {
        entry.job.waiting_since_unix_s = unix_now_s();
        record(entry, "awaiting-bed-clear", JobStatus::awaiting_bed_clear,
               {{"plate", 1}, {"message", "the bed has a print on it: clear it for plate 1"}});
      }
      break;
    }
  }
}

// The printer is unplugged, off or taken: the job keeps its place and tick() tries again.
void Daemon::wait_for_printer(JobEntry& entry, const std::string& problem) {
  if (problem == entry.waiting_for_printer) return;
  entry.waiting_for_printer = problem;
  record(entry, "waiting-for-printer", entry.job.status,
         {{"plate", 1},
          {"message", fmt::format("printer {} is offline: {}; the job starts when its port opens "
                                  "(tried every second)",
                                  entry.job.printer, problem)}});
}

std::filesystem::path Daemon::manifest_of(const JobEntry& entry, int plate) const {
  return entry.journal->dir() / entry.job.plates.at(static_cast<std::size_t>(plate - 1)).manifest;
}

void Daemon::start_plate(JobEntry& entry, int plate, std::optional<printer::ResumePoint> resume,
                         bool cancel_when_parked, printer::ResumeMode mode) {
  auto& session = *sessions_.at(entry.job.printer);
  const PlateInfo info = entry.job.plates.at(
      static_cast<std::size_t>(plate - 1));  // a copy: record() replaces the job
  if (cancel_when_parked) {
    // Stays paused until the streamer has cancelled it.
  } else if (resume) {
    record(entry, "resumed", JobStatus::printing, {{"plate", plate}, {"reattached", true}});
  } else {
    record(entry, "started", JobStatus::printing,
           {{"plate", plate}, {"layers", info.layers}, {"commands", info.commands}});
    entry.printing_s = 0;
  }
  // Opened here, on the event loop's thread; the streamer's thread only rewrites it.
  entry.journal->write_progress(
      {plate, entry.job.last_acked_line, entry.job.last_acked_layer, entry.job.commands_acked});
  entry.last_link = {};
  set_bed_clear(entry.job.printer, false);
  PlateRun run;
  run.job = entry.job.id;
  run.plate = plate;
  run.gcode = entry.journal->dir() / info.gcode;
  run.manifest = manifest_of(entry, plate);
  run.resume_point = std::move(resume);
  run.cancel_when_parked = cancel_when_parked;
  run.resume_mode = mode;
  JobJournal* journal = entry.journal.get();
  run.on_acked = [journal, plate](std::uint64_t line, int layer, std::uint64_t acked) {
    journal->write_progress({plate, line, layer, acked});
  };
  entry.streaming = true;
  session.start_plate(std::move(run));
}

// ---- what the printers report ---------------------------------------------------------------

void Daemon::on_plate_layer(long long id, int plate, const printer::PrintJobState& state) {
  auto it = jobs_.find(id);
  // Layer -1 is the start G-code: the first layer event is the first printed layer.
  if (it == jobs_.end() || is_final(it->second.job.status) || state.last_acked_layer < 0) return;
  auto& entry = it->second;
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
  auto it = jobs_.find(id);
  if (it == jobs_.end() || is_final(it->second.job.status)) return;
  auto& entry = it->second;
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
  auto it = jobs_.find(id);
  if (it == jobs_.end() || is_final(it->second.job.status)) return;
  auto& entry = it->second;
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
  auto it = jobs_.find(id);
  if (it == jobs_.end() || is_final(it->second.job.status)) return;
  record(it->second, "message", it->second.job.status, {{"plate", plate}, {"message", text}},
         false);
}

void Daemon::on_plate_link(long long id, int plate, const std::string& event,
                           const nlohmann::json& fields) {
  auto it = jobs_.find(id);
  if (it == jobs_.end() || is_final(it->second.job.status)) return;
  nlohmann::json with = fields;
  with["plate"] = plate;
  record(it->second, event, it->second.job.status, with, event == "stray-command");
}

void Daemon::on_plate_finished(long long id, int plate, const printer::PrintJobState& state) {
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return;
  auto& entry = it->second;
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

// ---- the control socket ---------------------------------------------------------------------

nlohmann::json Daemon::dispatch(const RpcCall& call) {
  using Method = nlohmann::json (Daemon::*)(const RpcCall&);
  static const std::map<std::string, Method> methods = {
      {"daemon.info", &Daemon::daemon_info},
      {"printers.list", &Daemon::printers_list},
      {"printer.status", &Daemon::printer_status},
      {"job.submit", &Daemon::job_submit},
      {"job.list", &Daemon::job_list},
      {"job.get", &Daemon::job_get},
      {"job.pause", &Daemon::job_pause},
      {"job.resume", &Daemon::job_resume},
      {"job.cancel", &Daemon::job_cancel},
  };
  auto it = methods.find(call.method);
  if (it == methods.end()) {
    throw RpcError(rpc_code::method_not_found,
                   fmt::format("method not found: '{}' (methods: daemon.info, printers.list, "
                               "printer.status, job.submit, job.list, job.get, job.pause, "
                               "job.resume, job.cancel, events.subscribe)",
                               excerpt(call.method)));
  }
  if (stopping_ && (call.method == "job.submit" || call.method == "job.resume"))
    throw RpcError(rpc_code::wrong_state, "zipfabd is stopping");
  return (this->*(it->second))(call);
}

nlohmann::json Daemon::daemon_info(const RpcCall&) {
  return {{"version", ZIPFAB_VERSION},
          {"pid", ::getpid()},
          {"uptime_s", std::chrono::duration<double>(Clock::now() - started_).count()},
          {"state_dir", config_.state_dir.string()},
          {"socket", config_.socket_path.string()},
          {"printers", config_.printers.size()},
          {"jobs", jobs_.size()}};
}

std::string Daemon::printer_param(const RpcCall& call, bool required) {
  std::string name = param_string(call, "printer", false);
  if (name.empty()) {
    if (config_.printers.size() == 1) return config_.printers.front().name;
    if (!required) return {};
    std::string names;
    for (const auto& printer : config_.printers)
      names += (names.empty() ? "" : ", ") + printer.name;
    throw RpcError(rpc_code::invalid_params,
                   fmt::format("printer: required when there are several printers ({})", names));
  }
  if (!sessions_.count(name)) {
    std::string names;
    for (const auto& printer : config_.printers)
      names += (names.empty() ? "" : ", ") + printer.name;
    throw RpcError(rpc_code::not_found,
                   fmt::format("no printer named '{}' (printers: {})", excerpt(name), names));
  }
  return name;
}

nlohmann::json Daemon::printer_status_of(const std::string& name) {
  auto& session = *sessions_.at(name);
  nlohmann::json out = session.status();
  out["bed_clear"] = bed_clear_[name];
  JobEntry* entry = active_job(name);
  std::string state = session.busy() ? "printing" : "idle";
  if (!out["link_error"].is_null() && !entry) state = "offline";
  nlohmann::json job = nullptr;
  if (entry) {
    const auto& j = entry->job;
    state = std::string(to_string(j.status));
    const PlateInfo* plate = j.plate >= 1 && j.plate <= static_cast<int>(j.plates.size())
                                 ? &j.plates[static_cast<std::size_t>(j.plate - 1)]
                                 : nullptr;
    std::uint64_t acked = j.commands_acked;
    int layer = j.last_acked_layer;
    std::uint64_t line = j.last_acked_line;
    nlohmann::json link = {{"window", nullptr},
                           {"resend_requests", nullptr},
                           {"stray_acks", j.stray_acks},
                           {"stray_commands", j.stray_commands},
                           {"planner_starved_s", nullptr},
                           {"arcs_as_lines", nullptr}};
    if (entry->streaming) {
      const auto live = session.snapshot();
      link["window"] = live.credit_window ? "credit" : "ping-pong";
      link["resend_requests"] = live.resend_requests;
      // Seconds the planner held at most one move (ADVANCED_OK's P); null without reports.
      if (live.planner_move_oks > 0)
        link["planner_starved_s"] = std::round(live.planner_starved_s * 10) / 10;
      // Arcs the printer cannot run (Cap:ARCS:0), sent as the G1 segments Marlin would plan.
      link["arcs_as_lines"] = live.arcs_as_lines;
      if (live.commands_acked >= acked) {
        acked = live.commands_acked;
        layer = live.last_acked_layer;
        line = live.last_acked_file_line;
      }
    }
    const double fraction = plate && plate->commands
                                ? static_cast<double>(acked) / static_cast<double>(plate->commands)
                                : 0.0;
    double printing_s = entry->printing_s;
    if (j.status == JobStatus::printing)
      printing_s += std::chrono::duration<double>(Clock::now() - entry->printing_since).count();
    const auto confirm = confirmation_needed(j.status, j.pause_reason());
    nlohmann::json eta = nullptr;
    if (fraction > 0.01 && fraction < 1) eta = std::round(printing_s * (1 - fraction) / fraction);
    job = {{"id", j.id},
           {"name", j.name},
           {"mesh", mesh_of(*entry)},
           {"status", std::string(to_string(j.status))},
           {"pause_reason", j.pause ? nlohmann::json(std::string(to_string(j.pause->reason)))
                                    : nlohmann::json(nullptr)},
           {"pause_message", j.pause ? j.pause->message : j.message},
           {"attention",
            entry->attention ? nlohmann::json(entry->attention->message) : nlohmann::json(nullptr)},
           {"message", j.message},
           {"confirm",
            confirm ? nlohmann::json(std::string(to_string(*confirm))) : nlohmann::json(nullptr)},
           {"plate", j.plate},
           {"plates", j.plates.size()},
           {"layer", layer},
           {"layers", plate ? plate->layers : 0},
           {"commands_acked", acked},
           {"commands", plate ? plate->commands : 0},
           {"percent", std::floor(fraction * 1000) / 10},
           {"eta_s", eta},
           {"last_acked_line", line},
           {"link", link}};
  }
  out["state"] = state;
  out["job"] = job;
  return out;
}

nlohmann::json Daemon::printers_list(const RpcCall&) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& printer : config_.printers) {
    auto status = printer_status_of(printer.name);
    list.push_back(
        {{"name", printer.name},
         {"port", printer.port},
         {"profile", printer.profile},
         {"material", printer.material},
         {"mesh", printer.mesh},
         {"state", status["state"]},
         {"connected", status["connected"]},
         {"job", status["job"].is_null() ? nlohmann::json(nullptr) : status["job"]["id"]}});
  }
  return {{"printers", list}};
}

nlohmann::json Daemon::printer_status(const RpcCall& call) {
  return printer_status_of(printer_param(call, true));
}

const std::string& Daemon::mesh_of(JobEntry& entry) {
  if (!entry.mesh && !entry.job.plates.empty()) {
    entry.mesh = "";
    try {
      const auto settings = JobPreparer::plate_settings(manifest_of(entry, 1));
      if (settings.get_bool("mesh_embed")) entry.mesh = settings.get_string("mesh_name");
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

Daemon::JobEntry& Daemon::job_param(const RpcCall& call) {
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
    auto found = jobs_.find(id);
    if (found == jobs_.end()) throw RpcError(rpc_code::not_found, fmt::format("no job {}", id));
    return found->second;
  }
  const std::string printer = printer_param(call, true);
  if (auto* entry = active_job(printer)) return *entry;
  for (auto& [id, entry] : jobs_) {
    if (entry.job.printer == printer && entry.job.status == JobStatus::ready) return entry;
  }
  throw RpcError(rpc_code::not_found, fmt::format("printer {} has no active job", printer));
}

nlohmann::json Daemon::job_submit(const RpcCall& call) {
  const std::string printer = printer_param(call, true);
  std::string path = param_string(call, "path", false);
  std::string file_name = param_string(call, "file_name", false);
  std::string content;
  if (path.empty()) {
    if (!call.params.contains("content_base64"))
      throw RpcError(rpc_code::invalid_params, "path: required (or content_base64 and file_name)");
    content = base64_decode(param_string(call, "content_base64", true));
    if (file_name.empty())
      throw RpcError(rpc_code::invalid_params, "file_name: required with content_base64");
  } else {
    // The file system would read only up to a NUL: "/etc/passwd\u0000.gcode" is /etc/passwd.
    if (path.find('\0') != std::string::npos)
      throw RpcError(rpc_code::invalid_params, "path: contains a NUL character");
    if (!std::filesystem::path(path).is_absolute())
      throw RpcError(rpc_code::invalid_params,
                     fmt::format("path: '{}' is not absolute (the daemon has its own working "
                                 "directory)",
                                 excerpt(path)));
    try {
      ::close(JobJournal::open_input(path).first);
    } catch (const std::exception& error) {
      throw RpcError(rpc_code::invalid_params, fmt::format("path: {}", excerpt(error.what(), 240)));
    }
    if (file_name.empty()) file_name = std::filesystem::path(path).filename().string();
  }
  if (file_name.find('/') != std::string::npos || file_name.find('\0') != std::string::npos ||
      file_name == "." || file_name == ".." || file_name.size() > 200)
    throw RpcError(rpc_code::invalid_params,
                   fmt::format("file_name: '{}' is not a file name", excerpt(file_name)));

  std::optional<JobKind> kind;
  if (std::string text = param_string(call, "kind", false); !text.empty()) {
    kind = job_kind_from(text);
    if (!kind)
      throw RpcError(rpc_code::invalid_params,
                     fmt::format("kind: '{}' is not design, stl or gcode", excerpt(text)));
  } else {
    kind = job_kind_for_file(file_name);
    if (!kind)
      throw RpcError(rpc_code::invalid_params,
                     fmt::format("kind: cannot tell the kind of '{}' from its extension (.yaml, "
                                 ".stl, .obj, .off, .ply, .3mf, .gcode): give kind",
                                 excerpt(file_name)));
  }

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
  std::string name = param_string(call, "name", false);
  if (name.size() > 200) throw RpcError(rpc_code::invalid_params, "name: longer than 200 bytes");
  if (name.empty()) name = std::filesystem::path(file_name).stem().string();

  const long long id = next_id_++;
  const auto jobs_dir = config_.state_dir / "jobs";
  JobEntry entry;
  try {
    entry.journal = std::make_unique<JobJournal>(
        path.empty() ? JobJournal::create_from_content(jobs_dir, id, file_name, content)
                     : JobJournal::create(jobs_dir, id, file_name, path));
  } catch (const std::exception& error) {
    throw RpcError(rpc_code::internal_error,
                   fmt::format("cannot create job {}: {}", id, error.what()));
  }
  entry.job.id = id;
  auto [it, inserted] = jobs_.emplace(id, std::move(entry));
  auto& job_entry = it->second;
  record(job_entry, "submitted", JobStatus::queued,
         {{"printer", printer},
          {"kind", std::string(to_string(*kind))},
          {"input", file_name},
          {"name", name},
          {"source", path.empty() ? nlohmann::json(nullptr) : nlohmann::json(path)},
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

// ---- time and stopping ------------------------------------------------------------------------

void Daemon::tick() {
  bool stop_now = false;
  contained("zipfabd: the 1 s tick", [&] { stop_now = tick_step(Clock::now()); });
  if (stop_now) {
    finish_stop();
    return;
  }
  tick_timer_.expires_after(std::chrono::milliseconds(stopping_ ? 100 : 1000));
  tick_timer_.async_wait([this](const boost::system::error_code& error) {
    if (!error) tick();
  });
}

bool Daemon::tick_step(Clock::time_point now) {
  if (auto interval = notifier_.watchdog_interval();
      interval && now - last_watchdog_ >= *interval) {
    notifier_.ping();  // from the event loop: a stuck loop stops the pings
    last_watchdog_ = now;
  }
  for (auto& [name, session] : sessions_) {
    if (session->busy()) push_status(name);
  }
  const bool waiting = std::any_of(jobs_.begin(), jobs_.end(), [](const auto& item) {
    return item.second.job.status == JobStatus::ready && !item.second.waiting_for_printer.empty();
  });
  if (waiting && !stopping_) schedule();  // try the ports of offline printers again
  if (!stopping_) return false;
  const bool printing = std::any_of(jobs_.begin(), jobs_.end(), [](const auto& item) {
    return item.second.streaming && item.second.job.status == JobStatus::printing;
  });
  return !printing || now >= stop_deadline_;
}

void Daemon::begin_stop() {
  if (stopping_) return;
  stopping_ = true;
  notifier_.stopping();
  spdlog::info("zipfabd: stopping");
  // A printing plate is paused (parked, heaters at standby) so that it can resume after the
  // restart; a plate that cannot park within 30 s is recorded as interrupted.
  for (auto& item : jobs_) {
    auto& entry = item.second;  // not a structured binding: lambdas capture it (clang 14)
    if (entry.streaming && entry.job.status == JobStatus::printing) {
      sessions_.at(entry.job.printer)->pause();
      contained(fmt::format("job {}: recording the pause for the stop", item.first), [&] {
        record(entry, "requested", entry.job.status,
               {{"action", "pause"},
                {"user", {{"name", "zipfabd"}, {"reason", "the daemon is stopping"}}},
                {"plate", entry.job.plate}});
      });
    }
  }
  stop_deadline_ = Clock::now() + std::chrono::seconds(30);
  tick_timer_.cancel();
  tick_timer_.expires_after(std::chrono::milliseconds(100));
  tick_timer_.async_wait([this](const boost::system::error_code& error) {
    if (!error) tick();
  });
}

void Daemon::finish_stop() {
  for (auto& item : jobs_) {
    auto& entry = item.second;
    if (entry.streaming && entry.job.status == JobStatus::printing) {
      contained(fmt::format("job {}: recording the interruption", item.first), [&] {
        record(entry, "interrupted", JobStatus::interrupted,
               {{"message", "zipfabd stopped before the plate could be parked"},
                {"plate", entry.job.plate},
                {"last_acked_line", entry.job.last_acked_line},
                {"last_acked_layer", entry.job.last_acked_layer}});
      });
    }
  }
  // A simulator keeps running while a job on it is paused: it resumes after the restart.
  for (auto& [name, session] : sessions_) {
    auto* entry = active_job(name);
    if (!entry || entry->job.status != JobStatus::paused) session->stop_simulator();
  }
  if (server_) server_->stop();
  io_.stop();
}

}  // namespace zipfab::daemon

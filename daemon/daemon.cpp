#include "daemon/daemon.hpp"

#include <fmt/format.h>
#include <grp.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <boost/asio/post.hpp>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "core/atomic_output.hpp"
#include "core/contained.hpp"
#include "core/excerpt.hpp"
#include "core/input_error.hpp"
#include "daemon/api_key_store.hpp"
#include "daemon/job_preparer.hpp"
#include "daemon/job_state_machine.hpp"
#include "daemon/journal_salvage.hpp"
#include "daemon/rpc_error.hpp"
#include "daemon/utc_time.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::daemon {

namespace {

using Clock = std::chrono::steady_clock;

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
  AtomicOutput files(config_.state_dir / "printers");
  files.open(printer + ".json") << nlohmann::json{{"bed_clear", clear}}.dump() << "\n";
  files.commit();
}

void Daemon::recover_jobs() {
  const auto jobs_dir = config_.state_dir / "jobs";
  std::filesystem::create_directories(jobs_dir);
  for (const auto& [id, dir] : JobJournal::list(jobs_dir)) {
    jobs_.note_id(id);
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
    auto& recovered = jobs_.add(id, std::move(entry));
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
  // Every web client is a socket: take the hard limit (systemd's is high), not the soft 1024.
  if (rlimit files{}; ::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
    files.rlim_cur = files.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &files);
  }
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

  register_methods();
  ControlServerOptions options;
  options.socket_path = config_.socket_path;
  options.group = group;
  server_ = std::make_unique<ControlServer>(io_, options,
                                            [this](const RpcCall& call) { return dispatch(call); });
  server_->start();
  spdlog::info("zipfabd {} listening on {} ({} printer(s), {} job(s) in {})", ZIPFAB_VERSION,
               config_.socket_path.string(), config_.printers.size(), jobs_.size(),
               config_.state_dir.string());
  start_http();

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

// The web server, when the configuration asks for one (docs/web.md).
void Daemon::start_http() {
  if (!config_.http) return;
  HttpServerOptions options;
  options.listen = config_.http->listen;
  options.trust_loopback = config_.http->trust_loopback;
  options.api_keys =
      config_.http->api_keys.empty() ? ApiKeyStore::default_path(config_) : config_.http->api_keys;
  options.version = ZIPFAB_VERSION;
  options.state_dir = config_.state_dir;
  if (const char* web_dir = std::getenv("ZIPFAB_WEB_DIR"); web_dir != nullptr && *web_dir != 0) {
    options.web_dir = web_dir;
    spdlog::warn("http: serving the page from {} (ZIPFAB_WEB_DIR), not the built-in one", web_dir);
  }
  options.max_upload_bytes = static_cast<std::size_t>(config_.http->upload_max_mb) << 20;
  options.max_sessions = static_cast<std::size_t>(config_.http->max_sessions);
  // The same method table as the Unix socket: one dispatcher for every transport.
  options.dispatch = [this](const RpcCall& call) { return dispatch(call); };
  http_ = std::make_unique<HttpServer>(io_, options);
  try {
    http_->start();
  } catch (const InputError& error) {
    throw InputError(fmt::format("{}:{}: {}", config_.source.string(), config_.http->line_in_file,
                                 error.what()));
  }
  for (const auto& endpoint : http_->endpoints()) spdlog::info("http listening on {}", endpoint);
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
  if (server_) server_->notify("notify.event", written);
  if (http_) http_->notify("notify.event", written);
  if (type != "layer") push_status(entry.job.printer);
  return written;
}

void Daemon::push_status(const std::string& printer) {
  if ((!server_ && !http_) || !sessions_.count(printer)) return;
  const auto status = printer_status_of(printer);
  if (server_) server_->notify("notify.status", status);
  if (http_) http_->notify("notify.status", status);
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
  const std::filesystem::path source_dir =
      entry.job.source.empty() ? std::filesystem::path()
                               : std::filesystem::path(entry.job.source).parent_path();
  const auto options = entry.job.options;
  const auto printer = *config_.printer(entry.job.printer);
  const auto dir = entry.journal->dir();
  auto cancelled = entry.cancelled;
  post_work([this, id, kind, input, source_dir, options, printer, dir, cancelled] {
    if (*cancelled) return;
    post_contained(fmt::format("job {}: preparing", id), [this, id] {
      auto* queued = jobs_.find(id);
      if (queued && queued->job.status == JobStatus::queued)
        record(*queued, "preparing", JobStatus::preparing);
    });
    std::string failure;
    try {
      auto prepared = JobPreparer::prepare(kind, input, options, printer, dir, source_dir);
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
  auto* entry = jobs_.find(id);
  if (!entry || entry->job.status != JobStatus::preparing) return;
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
  // The pause an uploaded G-code's slicer left, made the mesh pause (docs/web.md).
  if (prepared.slicer_pause.is_object()) fields["slicer_pause"] = prepared.slicer_pause;
  record(*entry, "prepared", JobStatus::ready, fields);
  if (prepared.plates.empty()) {
    finish_without_prints(*entry);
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
  auto* entry = jobs_.find(id);
  if (!entry || entry->job.status != JobStatus::preparing) return;
  record(*entry, "failed", JobStatus::failed, {{"message", message}});
}

void Daemon::schedule() {
  if (stopping_) return;
  for (auto& [name, session] : sessions_) {
    if (session->busy() || jobs_.active(name)) continue;
    while (JobEntry* next = jobs_.oldest_ready(name)) {
      auto& entry = *next;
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

// ---- the control socket ---------------------------------------------------------------------

void Daemon::register_methods() {
  register_printer_methods();
  register_job_methods();
  methods_.add_transport("events.subscribe");
}

nlohmann::json Daemon::dispatch(const RpcCall& call) {
  return methods_.dispatch(call, stopping_);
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
  // Try the ports of offline printers again.
  if (jobs_.any_waiting_for_printer() && !stopping_) schedule();
  if (!stopping_) return false;
  return !jobs_.any_streaming() || now >= stop_deadline_;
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
    auto* entry = jobs_.active(name);
    if (!entry || entry->job.status != JobStatus::paused) session->stop_simulator();
  }
  if (http_) http_->stop();
  if (server_) server_->stop();
  io_.stop();
}

}  // namespace zipfab::daemon

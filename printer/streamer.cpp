// Streamer: construction, the public calls, connecting, the run loop's state (the rest:
// streamer_send.cpp, streamer_replies.cpp, streamer_timers.cpp, streamer_phases.cpp).
#include "printer/streamer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "core/contained.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/marlin_arc.hpp"
#include "printer/reply_parser.hpp"
#include "printer/streamer_support.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

using namespace streamer_detail;

bool Streamer::arcs_as_lines() const {
  // A firmware that lists its capabilities and not arcs among them (Marlin without ARC_SUPPORT)
  // gets lines; one that lists none (Klipper) is taken at the profile's word.
  return !firmware_.capabilities.empty() && !firmware_.capability("ARCS");
}

bool FirmwareInfo::capability(const std::string& name) const {
  auto it = capabilities.find(name);
  return it != capabilities.end() && it->second;
}

std::string FirmwareInfo::name() const {
  auto it = fields.find("FIRMWARE_NAME");
  return it == fields.end() ? std::string("unknown firmware") : it->second;
}

StreamerOptions StreamerOptions::from_settings(const profiles::Settings& settings) {
  StreamerOptions options;
  options.rx_buffer_bytes = static_cast<std::size_t>(settings.get(profiles::key::rx_buffer_bytes));
  options.command_buffer_lines =
      static_cast<int>(settings.get(profiles::key::command_buffer_lines));
  options.max_line_bytes = static_cast<std::size_t>(settings.get(profiles::key::max_line_bytes));
  options.baud = static_cast<long>(settings.get(profiles::key::serial_baud));
  options.keepalive_command = settings.get(profiles::key::pause_keepalive_gcode);
  options.printing_poll_s = settings.get(profiles::key::temperature_poll_s);
  options.credit_clean_lines =
      static_cast<std::uint64_t>(settings.get(profiles::key::credit_clean_lines));
  options.stray_command =
      settings.get(profiles::key::stray_command) == "warn" ? StrayPolicy::warn : StrayPolicy::pause;
  options.history_lines =
      std::max<std::size_t>(512, 4 * static_cast<std::size_t>(options.command_buffer_lines));
  return options;
}

namespace {

// The resend history always outlasts the largest window: four times the queue, and some.
StreamerOptions with_history_floor(StreamerOptions options) {
  options.history_lines = std::max<std::size_t>(
      options.history_lines, 4 * static_cast<std::size_t>(options.command_buffer_lines) + 16);
  return options;
}

}  // namespace

Streamer::Streamer(Link& link, const profiles::Settings& settings, StreamerOptions options,
                   StreamerObserver* observer)
    : link_(link),
      settings_(settings),
      options_(with_history_floor(options)),
      observer_(observer),
      protocol_(options.max_line_bytes),
      window_(options.window, options.credit_clean_lines),
      phases_(settings, options_.bed_tolerance_c),
      lines_(SendWindow::Limits{options_.rx_buffer_bytes, options_.command_buffer_lines,
                                options_.history_lines}) {}

Streamer::~Streamer() = default;

// ---- public ---------------------------------------------------------------------------------

const GcodeScan& Streamer::prepare(const std::filesystem::path& gcode, const GcodeScan* known) {
  scan_ = known ? *known : GcodeSource::scan(gcode, protocol_);
  path_ = gcode;
  std::lock_guard lock(mutex_);
  job_.commands_total = scan_.commands;
  job_.layers_total = scan_.layers;
  job_.bytes_total = scan_.bytes;
  return scan_;
}

namespace {

// What a journalled pause may be continued from: the file line it resumes after.
std::uint64_t restorable_line(const PauseEvent& pause, const std::string& file,
                              const GcodeScan& scan) {
  if (pause.reason != PauseReason::mesh && pause.reason != PauseReason::operator_request &&
      pause.reason != PauseReason::stray_command) {
    throw InputError(
        fmt::format("{}: cannot continue a pause with reason '{}': only mesh, operator and "
                    "stray-command pauses leave the printer parked",
                    file, to_string(pause.reason)));
  }
  // A pause() parks after every line sent was acknowledged; a marker pause after every line
  // before the marker was.
  const std::uint64_t resume_after =
      pause.marker_file_line ? pause.marker_file_line : pause.last_acked_file_line;
  if (resume_after > scan.file_lines) {
    throw InputError(fmt::format("{}:{}: the pause's line is past the end of the file ({} lines)",
                                 file, resume_after, scan.file_lines));
  }
  return resume_after;
}

// The file read up to a journalled pause and checked against the journal: the modes and heater
// targets of every command before it, its last acknowledged command and the one after it.
struct ReplayedFile {
  std::unique_ptr<GcodeSource> source;
  MotionModes modes;
  TemperatureTracker temps;
  std::optional<SourceCommand> last_acked;
  std::optional<SourceCommand> next;
  std::uint64_t commands = 0;
};

void check_replay(const ReplayedFile& replay, const PauseEvent& pause, const std::string& file,
                  bool marker_found) {
  if (pause.marker_file_line && !marker_found) {
    throw InputError(fmt::format(
        "{}:{}: not an '@pause {}' line: the journal does not match the file", file,
        pause.marker_file_line, pause.reason == PauseReason::mesh ? "mesh" : "operator"));
  }
  if (pause.last_acked_file_line &&
      (!replay.last_acked || replay.last_acked->file_line != pause.last_acked_file_line)) {
    throw InputError(
        fmt::format("{}:{}: not a command line, but the pause recorded it as the "
                    "last acknowledged one: the journal does not match the file",
                    file, pause.last_acked_file_line));
  }
}

ReplayedFile replay_to_pause(const std::filesystem::path& path, const PauseEvent& pause,
                             std::uint64_t resume_after) {
  const std::string file = path.string();
  ReplayedFile replay;
  replay.source = std::make_unique<GcodeSource>(path);
  bool marker_found = false;
  while (auto command = replay.source->next()) {
    if (command->file_line > resume_after) {
      replay.next = std::move(command);
      break;
    }
    if (command->kind == LineKind::host) {
      if (command->file_line == pause.marker_file_line) {
        auto host = HostCommand::parse(command->text, fmt::format("{}:{}", file, resume_after));
        marker_found = (host.word == "mesh") == (pause.reason == PauseReason::mesh);
      }
      continue;
    }
    if (command->file_line > pause.last_acked_file_line) {
      throw InputError(fmt::format(
          "{}:{}: the pause was recorded with line {} as the last acknowledged one, but this "
          "command before the pause was not: the journal does not match the file",
          file, command->file_line, pause.last_acked_file_line));
    }
    replay.modes.note_command(command->text);
    replay.temps.note_command(command->text);
    ++replay.commands;
    replay.last_acked = std::move(command);
  }
  check_replay(replay, pause, file, marker_found);
  return replay;
}

}  // namespace

void Streamer::restore_pause(const ResumePoint& point) {
  if (!path_) throw StreamError("Streamer::restore_pause without prepare()");
  if (connected_ || source_) throw StreamError("Streamer::restore_pause after connect() or run()");
  const PauseEvent& pause = point.pause;
  const auto resume_after = restorable_line(pause, path_->string(), scan_);
  ReplayedFile replay = replay_to_pause(*path_, pause, resume_after);
  const auto& plan = phases_.restore(pause, settings_.get(profiles::key::mesh_name));
  // The printer ran the park after the file's lines: the modes are where it left them.
  for (const auto& command : plan.park) {
    replay.modes.note_command(command);
    replay.temps.note_command(command);
  }
  modes_ = replay.modes;
  source_ = std::move(replay.source);
  lookahead_ = std::move(replay.next);
  source_done_ = !lookahead_;
  const auto& last_acked = replay.last_acked;
  std::lock_guard lock(mutex_);
  temps_ = replay.temps;
  job_.state = JobState::paused;
  job_.pause_reason = pause.reason;
  job_.message = phases_.event().message;
  job_.last_acked_file_line = last_acked ? last_acked->file_line : 0;
  job_.last_acked_layer = last_acked ? last_acked->layer : -1;
  job_.last_acked_command = last_acked ? last_acked->text : std::string();
  job_.bytes_acked = last_acked ? last_acked->end_offset : 0;
  job_.current_layer = job_.last_acked_layer;
  job_.commands_acked = point.commands_acked ? point.commands_acked : replay.commands;
}

void Streamer::resume(ResumeMode mode) {
  want_resume_mode_ = mode;
  want_resume_ = true;
  link_.wake();
}

void Streamer::pause() {
  want_pause_ = true;
  link_.wake();
}

void Streamer::cancel() {
  want_cancel_ = true;
  link_.wake();
}

void Streamer::detach() {
  want_detach_ = true;
  link_.wake();
}

PrintJobState Streamer::snapshot() const {
  std::lock_guard lock(mutex_);
  return job_;
}

TemperatureTracker Streamer::temperatures() const {
  std::lock_guard lock(mutex_);
  return temps_;
}

void Streamer::connect() {
  // A restored pause stays paused for the observer while the link comes up.
  if (!phases_.restoring()) set_state(JobState::connecting);
  phases_.begin_connect();
  firmware_announced_start_ = false;
  const auto deadline = Clock::now() + seconds(options_.connect_timeout_s);
  wait_for_boot(deadline);
  reset_numbering(deadline);
  last_heard_ = Clock::now();
  ask_capabilities(deadline);
  logger()->debug("connected to {} ({}), {} window", firmware_.name(), link_.description(),
                  window_.credit() ? "credit" : "ping-pong");
  if (!phases_.restoring()) set_state(JobState::idle);
}

void Streamer::wait_for_boot(Clock::time_point deadline) {
  // A freshly opened USB printer may be booting: wait for "start" and its banner, or for a
  // quiet line (already running). Temperature auto-reports do not count as noise.
  auto remaining = [&] { return std::max(Clock::duration::zero(), deadline - Clock::now()); };
  bool saw_start = false;
  auto quiet_since = Clock::now();
  while (true) {
    auto quiet = seconds(saw_start ? 0.3 : options_.boot_quiet_s);
    if (Clock::now() - quiet_since >= quiet) break;
    if (remaining() == Clock::duration::zero()) {
      throw StreamError(link_.description() + ": the printer never fell quiet after opening");
    }
    auto line = link_.read_line(std::min(remaining(), quiet_since + quiet - Clock::now()));
    if (!line) continue;
    auto reply = ReplyParser::parse(*line);
    if (reply.temperatures) temps_.update(*reply.temperatures);
    if (reply.kind == ReplyKind::temperature) continue;
    if (reply.kind == ReplyKind::start) saw_start = firmware_announced_start_ = true;
    quiet_since = Clock::now();
  }
}

void Streamer::reset_numbering(Clock::time_point deadline) {
  // M110 N0: numbering starts again at 1. Retried: the first bytes after a boot can be lost.
  window_.numbering_reset();
  for (int attempt = 0; attempt < 5 && Clock::now() < deadline; ++attempt) {
    link_.write(protocol_.reset(0) + "\n");
    auto wait_until = std::min(deadline, Clock::now() + seconds(2.0));
    while (Clock::now() < wait_until) {
      auto line = link_.read_line(std::max(Clock::duration::zero(), wait_until - Clock::now()));
      if (!line) continue;
      auto reply = ReplyParser::parse(*line);
      if (reply.temperatures) temps_.update(*reply.temperatures);
      if (reply.kind == ReplyKind::ok) {
        if (reply.buffer_free) {
          firmware_.advanced_ok = true;
          lines_.set_free_slots(*reply.buffer_free);
        }
        return;
      }
      if (reply.kind == ReplyKind::start) firmware_announced_start_ = true;
      if (reply.kind == ReplyKind::start || reply.kind == ReplyKind::resend ||
          (reply.kind == ReplyKind::error && reply.is_protocol_error())) {
        // Rebooted or garbled: let the replies it causes (a Resend, an ok) pass, then retry.
        while (link_.read_line(std::chrono::milliseconds(200))) {
        }
        break;
      }
    }
  }
  throw StreamError(link_.description() + ": the printer does not answer M110 N0 (wrong port " +
                    "or baud rate? serial_baud is " + std::to_string(options_.baud) + ")");
}

void Streamer::ask_capabilities(Clock::time_point deadline) {
  // M115, then auto-report where offered, through the normal machinery.
  connected_ = true;
  queue_.push_back("M115");
  while (!idle() && !is_final(job_.state)) {
    if (Clock::now() > deadline) throw StreamError(link_.description() + ": no answer to M115");
    loop_once();
  }
  if (is_final(job_.state)) throw StreamError(link_.description() + ": " + job_.message);
  if (firmware_.capability("ADVANCED_OK")) firmware_.advanced_ok = true;
  WindowChange window = window_.start(firmware_.advanced_ok);
  {
    std::lock_guard lock(mutex_);
    job_.credit_window = window.credit;
  }
  if (firmware_.capability("AUTOREPORT_TEMP") && options_.autoreport_interval_s > 0) {
    queue_.push_back(fmt::format("M155 S{}", options_.autoreport_interval_s));
    while (!idle() && !is_final(job_.state)) {
      if (Clock::now() > deadline) throw StreamError(link_.description() + ": no answer to M155");
      loop_once();
    }
  }
}

PrintJobState Streamer::run() {
  if (!path_) throw StreamError("Streamer::run without prepare()");
  if (!connected_) connect();
  if (phases_.restoring()) {
    // The source is already positioned after the pause.
    apply(phases_.begin_verify(firmware_announced_start_));
  } else {
    source_ = std::make_unique<GcodeSource>(*path_);
    phases_.begin_streaming();
    set_state(JobState::printing);
  }
  while (!is_final(snapshot().state) && !want_detach_) loop_once();
  return snapshot();
}

// ---- state ----------------------------------------------------------------------------------

std::string Streamer::where() const {
  std::lock_guard lock(mutex_);
  return job_.last_acked_text();
}

void Streamer::set_state(JobState state, PauseReason reason, const std::string& text) {
  PrintJobState copy;
  {
    std::lock_guard lock(mutex_);
    job_.state = state;
    job_.pause_reason = reason;
    job_.message = text;
    copy = job_;
  }
  if (observer_) contained("streamer: on_state", [&] { observer_->on_state(copy); });
}

void Streamer::finish(JobState state, const std::string& text) {
  if (is_final(job_.state)) return;
  std::string full = text;
  if (state != JobState::done) full += "; " + where();
  set_state(state, PauseReason::none, full);
  logger()->debug("job {}: {}", to_string(state), full);
}

void Streamer::message(const std::string& text) {
  logger()->debug("{}", text);
  if (observer_) contained("streamer: on_message", [&] { observer_->on_message(text); });
}

}  // namespace zipfab::printer

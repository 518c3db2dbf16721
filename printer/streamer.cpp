#include "printer/streamer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "core/contained.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/marlin_arc.hpp"
#include "printer/reply_parser.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

namespace {

// Answered probes in a row, acknowledging only each other, before the lines in flight are taken
// as acknowledged (Streamer::resync_lost_oks).
constexpr int kLostOkProbeRounds = 3;

using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// The command's name as the one tokenizer reads it ("g01 x5" -> "G1").
std::string command_word(std::string_view command) {
  return GcodeCommand::parse(command).name;
}

// Commands that may keep the firmware from answering for a long time (homing, probing, heat
// waits, planner drains, dwell, operator waits): the silence timeout does not apply to them.
bool is_long_command(std::string_view command) {
  const std::string word = command_word(command);
  return word == "G28" || word == "G29" || word == "M109" || word == "M190" || word == "M191" ||
         word == "M400" || word == "M0" || word == "M1" || word == "G4" || word == "M600" ||
         word == "M303" || word == "M116" || word == "G34" || word == "M226";
}

// Waits that M108 (emergency parser) can break.
bool is_breakable_wait(std::string_view command) {
  const std::string word = command_word(command);
  return word == "M109" || word == "M190" || word == "M191" || word == "M0" || word == "M1";
}

std::shared_ptr<spdlog::logger> logger() {
  static auto instance = [] {
    auto existing = spdlog::get("printer");
    return existing ? existing : spdlog::default_logger();
  }();
  return instance;
}

// G2 or G3 (not G20, G21, G28, ...).
bool is_arc(std::string_view command) {
  const std::string word = command_word(command);
  return word == "G2" || word == "G3";
}

}  // namespace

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
  options.rx_buffer_bytes = static_cast<std::size_t>(settings.get_int("rx_buffer_bytes"));
  options.command_buffer_lines = static_cast<int>(settings.get_int("command_buffer_lines"));
  options.max_line_bytes = static_cast<std::size_t>(settings.get_int("max_line_bytes"));
  options.baud = static_cast<long>(settings.get_int("serial_baud"));
  options.keepalive_command = settings.get_string("pause_keepalive_gcode");
  options.printing_poll_s = settings.get_real("temperature_poll_s");
  options.credit_clean_lines = static_cast<std::uint64_t>(settings.get_int("credit_clean_lines"));
  options.stray_command =
      settings.get_string("stray_command") == "warn" ? StrayPolicy::warn : StrayPolicy::pause;
  options.history_lines =
      std::max<std::size_t>(512, 4 * static_cast<std::size_t>(options.command_buffer_lines));
  return options;
}

Streamer::Streamer(Link& link, const profiles::Settings& settings, StreamerOptions options,
                   StreamerObserver* observer)
    : link_(link),
      settings_(settings),
      options_(options),
      observer_(observer),
      protocol_(options.max_line_bytes),
      host_pause_(settings),
      window_(options.window, options.credit_clean_lines),
      idle_timeout_s_(settings.get_real("idle_timeout_s")),
      idle_timeout_stops_motors_(settings.get_bool("idle_timeout_stops_motors")) {
  options_.history_lines = std::max<std::size_t>(
      options_.history_lines, 4 * static_cast<std::size_t>(options_.command_buffer_lines) + 16);
}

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

void Streamer::restore_pause(const ResumePoint& point) {
  if (!path_) throw StreamError("Streamer::restore_pause without prepare()");
  if (connected_ || source_) throw StreamError("Streamer::restore_pause after connect() or run()");
  const PauseEvent& pause = point.pause;
  const std::string file = path_->string();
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
  if (resume_after > scan_.file_lines) {
    throw InputError(fmt::format("{}:{}: the pause's line is past the end of the file ({} lines)",
                                 file, resume_after, scan_.file_lines));
  }
  auto source = std::make_unique<GcodeSource>(*path_);
  MotionModes modes;
  TemperatureTracker temps;
  std::optional<SourceCommand> last_acked;
  std::optional<SourceCommand> next;
  std::uint64_t commands = 0;
  bool marker_found = false;
  while (auto command = source->next()) {
    if (command->file_line > resume_after) {
      next = std::move(command);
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
    modes.note_command(command->text);
    temps.note_command(command->text);
    ++commands;
    last_acked = std::move(command);
  }
  if (pause.marker_file_line && !marker_found) {
    throw InputError(fmt::format(
        "{}:{}: not an '@pause {}' line: the journal does not match the file", file,
        pause.marker_file_line, pause.reason == PauseReason::mesh ? "mesh" : "operator"));
  }
  if (pause.last_acked_file_line &&
      (!last_acked || last_acked->file_line != pause.last_acked_file_line)) {
    throw InputError(
        fmt::format("{}:{}: not a command line, but the pause recorded it as the "
                    "last acknowledged one: the journal does not match the file",
                    file, pause.last_acked_file_line));
  }

  pause_event_ = pause;
  if (pause_event_.message.empty()) {
    pause_event_.message = HostPause::message_for(pause.reason, settings_.get_string("mesh_name"));
  }
  pause_reason_ = pause.reason;
  plan_ =
      host_pause_.plan(pause.recorded, pause.reheat_c, pause.relative_xyz, pause_event_.message);
  // The printer ran the park after the file's lines: the modes are where it left them.
  for (const auto& command : plan_.park) {
    modes.note_command(command);
    temps.note_command(command);
  }
  modes_ = modes;
  source_ = std::move(source);
  lookahead_ = std::move(next);
  source_done_ = !lookahead_;
  restoring_ = true;
  std::lock_guard lock(mutex_);
  temps_ = temps;
  job_.state = JobState::paused;
  job_.pause_reason = pause.reason;
  job_.message = pause_event_.message;
  job_.last_acked_file_line = last_acked ? last_acked->file_line : 0;
  job_.last_acked_layer = last_acked ? last_acked->layer : -1;
  job_.last_acked_command = last_acked ? last_acked->text : std::string();
  job_.bytes_acked = last_acked ? last_acked->end_offset : 0;
  job_.current_layer = job_.last_acked_layer;
  job_.commands_acked = point.commands_acked ? point.commands_acked : commands;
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
  if (!restoring_) set_state(JobState::connecting);
  phase_ = Phase::connecting;
  firmware_announced_start_ = false;
  const auto deadline = Clock::now() + seconds(options_.connect_timeout_s);
  auto remaining = [&] { return std::max(Clock::duration::zero(), deadline - Clock::now()); };

  // 1. A freshly opened USB printer may be booting: wait for "start" and its banner, or for a
  // quiet line (already running). Temperature auto-reports do not count as noise.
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

  // 2. M110 N0: numbering starts again at 1. Retried: the first bytes after a boot can be lost.
  window_.numbering_reset();
  bool numbered = false;
  for (int attempt = 0; attempt < 5 && !numbered; ++attempt) {
    if (remaining() == Clock::duration::zero()) break;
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
          free_slots_ = *reply.buffer_free;
        }
        numbered = true;
        break;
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
  if (!numbered) {
    throw StreamError(link_.description() + ": the printer does not answer M110 N0 (wrong port " +
                      "or baud rate? serial_baud is " + std::to_string(options_.baud) + ")");
  }
  last_heard_ = Clock::now();

  // 3. M115, then auto-report where offered, through the normal machinery.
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
  logger()->debug("connected to {} ({}), {} window", firmware_.name(), link_.description(),
                  window_.credit() ? "credit" : "ping-pong");
  if (!restoring_) set_state(JobState::idle);
}

PrintJobState Streamer::run() {
  if (!path_) throw StreamError("Streamer::run without prepare()");
  if (!connected_) connect();
  if (restoring_) {
    begin_verify();  // the source is already positioned after the pause
  } else {
    source_ = std::make_unique<GcodeSource>(*path_);
    phase_ = Phase::streaming;
    set_state(JobState::printing);
  }
  while (!is_final(snapshot().state) && !want_detach_) loop_once();
  return snapshot();
}

// ---- the loop -------------------------------------------------------------------------------

void Streamer::loop_once() {
  handle_requests();
  if (is_final(job_.state)) return;
  pump();
  if (is_final(job_.state)) return;

  auto now = Clock::now();
  Clock::duration wait = std::chrono::milliseconds(250);
  if (settling_) wait = std::min(wait, settle_deadline_ - now);
  if (!inflight_.empty() && !stalled_ && !settling_) {
    bool long_running = std::any_of(inflight_.begin(), inflight_.end(),
                                    [](const InFlight& f) { return f.long_command; });
    double limit = probes_sent_ > 0 ? options_.probe_timeout_s
                   : long_running   ? options_.long_command_timeout_s
                                    : options_.reply_timeout_s;
    wait = std::min(wait, last_heard_ + seconds(limit) - now);
  }
  wait = std::max<Clock::duration>(wait, std::chrono::milliseconds(1));

  std::optional<std::string> line;
  try {
    line = link_.read_line(wait);
  } catch (const LinkClosed& closed) {
    finish(JobState::interrupted, fmt::format("the printer disconnected ({})", closed.what()));
    return;
  }
  if (line) handle_line(*line);
  if (!is_final(job_.state)) check_timers(Clock::now());
  if (!is_final(job_.state)) advance_phase();
}

bool Streamer::idle() const {
  return inflight_.empty() && queue_.empty() && !settling_ && resend_next_ > resend_end_;
}

bool Streamer::window_allows(std::size_t bytes) const {
  if (inflight_.empty()) return true;
  if (!window_.credit()) return false;
  // Lines the last ok showed in the command queue have left the receive ring; every other
  // line in flight may still be in it (or on its way), and those must fit the ring and the
  // free queue slots.
  std::size_t queued = std::min(queued_known_, inflight_.size());
  std::size_t ring_bytes = inflight_bytes_;
  for (std::size_t i = 0; i < queued; ++i) ring_bytes -= inflight_[i].bytes;
  std::size_t ring_lines = inflight_.size() - queued;
  // A ring of N bytes holds N - 1 (one slot tells full from empty), as in Marlin.
  if (ring_bytes + bytes + 1 > options_.rx_buffer_bytes) return false;
  int slots = free_slots_ >= 0 ? free_slots_ : options_.command_buffer_lines;
  return static_cast<int>(ring_lines) < std::max(1, slots);
}

void Streamer::pump() {
  while (!settling_ && !stalled_ && !is_final(job_.state)) {
    if (resend_next_ <= resend_end_) {
      if (history_.empty() || resend_next_ < history_.front().n ||
          resend_next_ > history_.back().n) {
        finish(JobState::failed,
               fmt::format("the printer asked for line {}, which is no longer in the resend "
                           "history ({} lines)",
                           resend_next_, options_.history_lines));
        return;
      }
      const auto& entry = history_[static_cast<std::size_t>(resend_next_ - history_.front().n)];
      if (!window_allows(entry.framed.size() + 1)) return;
      send_history(entry);
      ++resend_next_;
      continue;
    }
    if (!queue_.empty()) {
      const auto& command = queue_.front();
      if (!window_allows(LineProtocol::framed_bytes(protocol_.next_line_number(), command))) {
        return;
      }
      std::string next = command;
      queue_.pop_front();
      send_new(next, std::nullopt);
      continue;
    }
    if (phase_ != Phase::streaming || !source_ || source_done_) return;
    if (!arc_lines_.empty()) {
      if (!window_allows(
              LineProtocol::framed_bytes(protocol_.next_line_number(), arc_lines_.front())))
        return;
      std::string line = std::move(arc_lines_.front());
      arc_lines_.pop_front();
      send_new(line, arc_lines_.empty() ? arc_ref_ : std::nullopt);
      continue;
    }
    if (!lookahead_) {
      lookahead_ = source_->next();
      if (!lookahead_) {
        source_done_ = true;
        return;
      }
    }
    if (lookahead_->kind == LineKind::host) {
      auto where = fmt::format("{}:{}", source_->path().string(), lookahead_->file_line);
      auto host = HostCommand::parse(lookahead_->text, where);
      int layer = lookahead_->layer;
      if (auto it = host.arguments.find("layer"); it != host.arguments.end()) {
        layer = std::atoi(it->second.c_str());
      }
      double z = 0;
      if (auto it = host.arguments.find("z"); it != host.arguments.end()) {
        z = std::atof(it->second.c_str());
      }
      std::uint64_t marker_line = lookahead_->file_line;
      lookahead_.reset();
      begin_pause(host.word == "mesh" ? PauseReason::mesh : PauseReason::operator_request, layer, z,
                  marker_line);
      continue;
    }
    if (!window_allows(
            LineProtocol::framed_bytes(protocol_.next_line_number(), lookahead_->text))) {
      return;
    }
    SourceRef ref{lookahead_->file_line, lookahead_->layer, lookahead_->end_offset};
    std::string text = std::move(lookahead_->text);
    lookahead_.reset();
    if (arcs_as_lines() && is_arc(text)) {
      std::string error;
      auto lines = arc_as_lines(text, modes_, error);
      if (!lines) {
        finish(JobState::failed, fmt::format("{}:{}: the printer has no arcs (Cap:ARCS:0) and "
                                             "this arc cannot be cut into lines: {}",
                                             source_->path().string(), ref.file_line, error));
        return;
      }
      if (lines->empty()) continue;  // shorter than Marlin plans
      arc_lines_.assign(std::make_move_iterator(lines->begin()),
                        std::make_move_iterator(lines->end()));
      arc_ref_ = ref;
      std::uint64_t count = 0;
      {
        std::lock_guard lock(mutex_);
        count = ++job_.arcs_as_lines;
      }
      if (count == 1)
        logger()->info(
            "{}:{}: the printer reports Cap:ARCS:0: every G2/G3 is sent as the G1 "
            "segments Marlin would cut it into",
            source_->path().string(), ref.file_line);
      continue;
    }
    send_new(text, ref);
  }
}

void Streamer::send_new(const std::string& command, std::optional<SourceRef> source) {
  std::int64_t n = protocol_.next_line_number();
  std::string framed = protocol_.frame_next(command);
  modes_.note_command(command);
  {
    std::lock_guard lock(mutex_);
    temps_.note_command(command);
    if (source) job_.current_layer = source->layer;
  }
  history_.push_back(HistoryEntry{n, framed, command, source});
  while (history_.size() > options_.history_lines) history_.pop_front();
  InFlight entry;
  entry.n = n;
  entry.bytes = framed.size() + 1;
  entry.long_command = is_long_command(command);
  entry.m105 = command_word(command) == "M105";
  entry.source = source;
  entry.command = command;
  write_line(framed, std::move(entry));
}

void Streamer::send_history(const HistoryEntry& history) {
  InFlight entry;
  entry.n = history.n;
  entry.bytes = history.framed.size() + 1;
  entry.long_command = is_long_command(history.command);
  entry.m105 = command_word(history.command) == "M105";
  entry.source = history.source;
  entry.command = history.command;
  {
    std::lock_guard lock(mutex_);
    ++job_.lines_resent;
  }
  write_line(history.framed, std::move(entry));
}

void Streamer::write_line(const std::string& framed, InFlight entry) {
  if (inflight_.empty()) last_heard_ = Clock::now();  // the silence timer starts now
  inflight_bytes_ += entry.bytes;
  inflight_.push_back(std::move(entry));
  {
    std::lock_guard lock(mutex_);
    ++job_.lines_sent;
    if (window_.credit()) ++job_.lines_sent_credit;
  }
  try {
    link_.write(framed + "\n");
  } catch (const LinkClosed& closed) {
    finish(JobState::interrupted, fmt::format("the printer disconnected ({})", closed.what()));
  }
}

void Streamer::send_probe() {
  // A numbered M105: its ok (with temperatures) proves that every line before it was
  // executed, and if a line before it never arrived the firmware asks for it again.
  std::size_t bytes = LineProtocol::framed_bytes(protocol_.next_line_number(), "M105");
  if (inflight_bytes_ + bytes + 1 > options_.rx_buffer_bytes) return;  // never overfill the ring
  send_new("M105", std::nullopt);
}

// ---- replies --------------------------------------------------------------------------------

void Streamer::handle_line(const std::string& line) {
  PrinterReply reply = ReplyParser::parse(line);
  auto now = Clock::now();
  if (reply.temperatures) {
    {
      std::lock_guard lock(mutex_);
      temps_.update(*reply.temperatures, now);
    }
    if (observer_)
      contained("streamer: on_temperatures", [&] { observer_->on_temperatures(temps_); });
  }
  if (reply.kind != ReplyKind::temperature && reply.kind != ReplyKind::wait) {
    last_heard_ = now;
    probes_sent_ = 0;
    if (stalled_) {
      if (options_.resume_when_responding || (phase_ == Phase::paused && !restoring_)) {
        stalled_ = false;
        message(phase_ == Phase::paused ? "the printer answers again (still paused)"
                                        : "the printer answers again: resuming");
        if (phase_ == Phase::paused || restoring_) {
          set_state(JobState::paused, pause_reason_, pause_event_.message);
        } else {
          set_state(JobState::printing);
        }
      } else if (job_.message.find("answers again") == std::string::npos) {
        set_state(JobState::paused, PauseReason::not_responding,
                  "the printer answers again: resume to continue; " + where());
        message(job_.message);
      }
    }
  }
  if (settling_ && reply.kind != ReplyKind::temperature) {
    settle_deadline_ = now + settle_quiet_;
  }
  if (phase_ == Phase::paused && pause_watch_.check_text(line, now)) notify_attention();
  if (reply.kind != ReplyKind::temperature && reply.kind != ReplyKind::ok) {
    // Marlin answers an unnumbered tail that is no command with this, then its ok.
    bool unknown =
        reply.kind == ReplyKind::echo && reply.text.find("Unknown command") != std::string::npos;
    unknown_command_ = unknown ? reply.text : std::string();
  }
  switch (reply.kind) {
    case ReplyKind::ok:
      handle_ok(reply);
      unknown_command_.clear();
      break;
    case ReplyKind::resend:
      if (reply.line) handle_resend(*reply.line);
      break;
    case ReplyKind::error:
      handle_error(reply);
      break;
    case ReplyKind::busy:
      if (reply.busy == BusyKind::paused_for_user || reply.busy == BusyKind::paused_for_input) {
        if (!firmware_waits_user_)
          message("the printer waits for the user (M0/M1): resume to go on");
        firmware_waits_user_ = true;
      }
      break;
    case ReplyKind::start:
      if (connected_) {
        finish(JobState::interrupted,
               "the printer restarted (it sent 'start'): its queue and position are lost");
      }
      break;
    case ReplyKind::position:
      if (reply.position && (phase_ == Phase::recording || phase_ == Phase::verifying ||
                             phase_ == Phase::resume_check)) {
        position_ = reply.position;
      }
      break;
    case ReplyKind::firmware_info:
      for (const auto& [key, value] : reply.firmware) firmware_.fields[key] = value;
      break;
    case ReplyKind::capability:
      firmware_.capabilities[reply.capability] = reply.capability_enabled;
      break;
    case ReplyKind::action:
      handle_action(reply);
      break;
    case ReplyKind::echo:
      if (reply.text.find("Unknown command") != std::string::npos)
        message("printer: " + reply.text);
      break;
    case ReplyKind::temperature:
    case ReplyKind::wait:
    case ReplyKind::unknown:
      break;
  }
}

void Streamer::ack_front() {
  InFlight entry = std::move(inflight_.front());
  inflight_.pop_front();
  inflight_bytes_ -= std::min(inflight_bytes_, entry.bytes);
  if (!entry.m105) probe_rounds_ = 0;
  if (entry.n && *entry.n == repeat_line_) repeats_ = 0;  // the troublesome line got through
  if (entry.n && !settling_) window_changed(window_.acknowledged());
  if (!entry.source) return;
  std::uint64_t acked = 0;
  {
    std::lock_guard lock(mutex_);
    if (entry.source->file_line <= job_.last_acked_file_line) return;  // acknowledged before
    job_.last_acked_file_line = entry.source->file_line;
    job_.last_acked_layer = entry.source->layer;
    job_.last_acked_command = entry.command;
    job_.bytes_acked = entry.source->end_offset;
    acked = ++job_.commands_acked;
  }
  if (observer_) {
    contained("streamer: on_acked",
              [&] { observer_->on_acked(entry.source->file_line, entry.source->layer, acked); });
  }
}

void Streamer::ack_through_number(std::int64_t n) {
  // The firmware works in order: an ok for line n also covers every line sent before it
  // (their oks may have been lost).
  bool present = std::any_of(inflight_.begin(), inflight_.end(),
                             [&](const InFlight& f) { return f.n && *f.n == n; });
  if (!present) return;  // an ok for a line no longer in flight (stale): nothing to do
  while (!inflight_.empty()) {
    bool last = inflight_.front().n && *inflight_.front().n == n;
    ack_front();
    if (last) break;
  }
}

// A move of the file acknowledged while streaming tells how deep the planner is.
void Streamer::watch_planner(std::int64_t ok_line, int planner_free) {
  const auto entry = std::find_if(inflight_.begin(), inflight_.end(),
                                  [&](const InFlight& f) { return f.n && *f.n == ok_line; });
  bool move = false;
  if (entry != inflight_.end() && entry->source && phase_ == Phase::streaming) {
    const std::string& c = entry->command;
    move = c.size() >= 2 && c[0] == 'G' && c[1] >= '0' && c[1] <= '3' &&
           (c.size() == 2 || c[2] == ' ');
  }
  const double now_s = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
  planner_watch_.on_ok(planner_free, now_s, move);
  std::lock_guard lock(mutex_);
  job_.planner_starved_s = planner_watch_.starved_s();
  job_.planner_move_oks = planner_watch_.move_oks();
  job_.planner_starved_oks = planner_watch_.starved_oks();
}

void Streamer::handle_ok(const PrinterReply& reply) {
  bool unnumbered =
      std::any_of(inflight_.begin(), inflight_.end(), [](const InFlight& f) { return !f.n; });
  bool m110 = std::any_of(inflight_.begin(), inflight_.end(),
                          [](const InFlight& f) { return LineProtocol::is_m110(f.command); });
  if (window_.classify(reply, unnumbered, m110) != WindowPolicy::OkKind::normal) {
    stray_ack(reply);
    return;
  }
  if (reply.ok_line) window_.note_ok_line(*reply.ok_line);
  if (settling_) {
    // An ok after a Resend belongs to a rejected line, unless it names an accepted one.
    if (reply.ok_line && *reply.ok_line < settle_line_) {
      ack_through_number(*reply.ok_line);
    } else if (!reply.ok_line || *reply.ok_line >= settle_line_) {
      if (stale_expected_ > 0) --stale_expected_;
      if (stale_expected_ == 0) finish_settle();
    }
    return;
  }
  if (reply.ok_line) {
    bare_oks_ = 0;
    bool matched = std::any_of(inflight_.begin(), inflight_.end(),
                               [&](const InFlight& f) { return f.n && *f.n == *reply.ok_line; });
    if (reply.planner_free) watch_planner(*reply.ok_line, *reply.planner_free);
    ack_through_number(*reply.ok_line);
    queued_known_ = 0;
    if (reply.buffer_free) {
      free_slots_ = *reply.buffer_free;
      max_free_slots_ = std::max(max_free_slots_, free_slots_);
      // When the ok was sent its own line still held a slot: the queue held that line and
      // `queued` more, the next ones we sent (the firmware reads in order). Only trusted
      // when the ok was for the oldest line in flight and the next ones follow without a gap.
      int size = std::min(options_.command_buffer_lines, max_free_slots_ + 1);
      int queued = size - free_slots_ - 1;
      if (matched && queued > 0) {
        std::size_t count = 0;
        std::int64_t expect = *reply.ok_line + 1;
        for (const auto& f : inflight_) {
          if (count == static_cast<std::size_t>(queued) || !f.n || *f.n != expect) break;
          ++count;
          ++expect;
        }
        queued_known_ = count;
      }
    }
    return;
  }
  queued_known_ = 0;
  if (inflight_.empty()) return;
  // M105's ok carries temperatures: it covers every line before the oldest M105 in flight.
  if (reply.temperatures) {
    auto it =
        std::find_if(inflight_.begin(), inflight_.end(), [](const InFlight& f) { return f.m105; });
    if (it != inflight_.end()) {
      auto count = static_cast<std::size_t>(it - inflight_.begin()) + 1;
      for (std::size_t i = 0; i < count; ++i) ack_front();
      return;
    }
  }
  // With ADVANCED_OK every numbered line's ok names it: a bare ok is for the oldest unnumbered
  // line, and the firmware works in order, so it covers the numbered lines before that one.
  if (firmware_.advanced_ok && inflight_.front().n) {
    auto it =
        std::find_if(inflight_.begin(), inflight_.end(), [](const InFlight& f) { return !f.n; });
    if (it != inflight_.end()) {
      auto count = static_cast<std::size_t>(it - inflight_.begin()) + 1;
      for (std::size_t i = 0; i < count; ++i) ack_front();
      return;
    }
    if (!bare_ok_means_plain_oks()) return;
  }
  ack_front();
}

void Streamer::stray_ack(const PrinterReply& reply) {
  StrayCommand stray;
  stray.ran_command = unknown_command_.empty();
  stray.firmware_said = unknown_command_;
  stray.ok = reply.raw;
  for (const auto& f : inflight_) {
    if (f.n) stray.lines_in_flight.push_back(*f.n);
    if (f.source) stray.file_lines_in_flight.push_back(f.source->file_line);
  }
  {
    std::lock_guard lock(mutex_);
    stray.count = ++job_.stray_acks;
    if (stray.ran_command) ++job_.stray_commands;
  }
  stray.pausing = stray.ran_command && options_.stray_command == StrayPolicy::pause &&
                  phase_ == Phase::streaming && !is_final(job_.state);
  std::string lines = stray.lines_in_flight.empty()
                          ? std::string("no line in flight")
                          : fmt::format("lines {} to {} in flight", stray.lines_in_flight.front(),
                                        stray.lines_in_flight.back());
  std::string what = stray.ran_command
                         ? "the printer ran a line zipfab did not number (the tail of a line its "
                           "receive buffer flushed; it may have moved or extruded out of order)"
                         : "the printer received a line zipfab did not number and ran nothing (" +
                               stray.firmware_said + ")";
  stray.message =
      fmt::format("{}: '{}', {}{}", what, reply.raw, lines,
                  stray.pausing ? "; pausing: look at the part, then resume or cancel" : "");
  logger()->warn("{}", stray.message);
  if (observer_) contained("streamer: on_stray", [&] { observer_->on_stray(stray); });
  window_changed(window_.line_error("a stray acknowledgement"));
  if (stray.pausing) begin_pause(PauseReason::stray_command, job_.last_acked_layer, 0, 0);
}

void Streamer::window_changed(const std::optional<WindowChange>& change) {
  if (!change) return;
  {
    std::lock_guard lock(mutex_);
    job_.credit_window = change->credit;
    ++job_.window_switches;
  }
  logger()->info("window: {} ({})", change->credit ? "credit" : "ping-pong", change->reason);
  if (observer_) contained("streamer: on_window", [&] { observer_->on_window(*change); });
}

void Streamer::resync_lost_oks() {
  // Each probe was answered, yet only probes were acknowledged: the printer is idle and has
  // everything it ever took. Every line is numbered, so taking the lines in flight as
  // acknowledged is safe: a line it lacks, it asks for again when the next one arrives.
  const std::string lines =
      inflight_.front().n && inflight_.back().n
          ? fmt::format("lines {} to {}", *inflight_.front().n, *inflight_.back().n)
          : "the lines in flight";
  message("the printer answers, but the oks of " + lines +
          " never came (lost, or they carry no line number): taken as acknowledged");
  while (!inflight_.empty()) ack_front();
  queued_known_ = 0;
  probe_rounds_ = 0;
}

bool Streamer::bare_ok_means_plain_oks() {
  // Three oks in a row that no line in flight can own: the firmware has stopped naming its
  // lines (a reset into other settings, a firmware bug). Waiting for names that never come
  // would probe the printer for ever, so its oks are taken as plain ones from here, oldest line
  // first, one line in flight at a time, as for a firmware without ADVANCED_OK.
  if (++bare_oks_ < 3) return false;
  firmware_.advanced_ok = false;
  window_changed(window_.plain_oks());
  message(
      "the printer's oks stopped naming their lines (ADVANCED_OK): each ok now acknowledges the "
      "oldest line, and one line is sent at a time");
  for (int earlier = 0; earlier < bare_oks_ - 1 && !inflight_.empty(); ++earlier) ack_front();
  bare_oks_ = 0;
  return !inflight_.empty();
}

void Streamer::handle_resend(std::int64_t line) {
  if (settling_ && line == settle_line_) return;  // one error, several requests: answered once
  if (line == repeat_line_) {
    ++repeats_;
  } else {
    repeat_line_ = line;
    repeats_ = 1;
  }
  if (repeats_ > options_.max_resend_repeats) {
    std::string file_line;
    for (const auto& entry : history_) {
      if (entry.n == line && entry.source) {
        file_line = fmt::format(" (file line {}: {})", entry.source->file_line, entry.command);
      }
    }
    finish(JobState::failed,
           fmt::format("the printer rejected line {}{} {} times in a row: the link corrupts "
                       "data (cable, noise, or a wrong serial_baud)",
                       line, file_line, repeats_));
    return;
  }
  {
    std::lock_guard lock(mutex_);
    ++job_.resend_requests;
  }
  window_changed(window_.line_error(fmt::format("the printer refused a line (Resend: {})", line)));
  // Lines before the requested one were accepted.
  while (!inflight_.empty() && inflight_.front().n && *inflight_.front().n < line) ack_front();
  while (!inflight_.empty() && !inflight_.front().n) ack_front();
  stale_expected_ = inflight_.size();
  queued_known_ = 0;
  settling_ = true;
  settle_line_ = line;
  // Stale replies come for as long as the bytes in flight take on the wire, and then some.
  double wire_s = options_.baud > 0 ? 3.0 * 10.0 * static_cast<double>(inflight_bytes_) /
                                          static_cast<double>(options_.baud)
                                    : 0.0;
  settle_quiet_ = seconds(std::max(options_.resend_quiet_s, wire_s));
  settle_deadline_ = Clock::now() + settle_quiet_;
  if (stale_expected_ == 0) finish_settle();
}

void Streamer::finish_settle() {
  settling_ = false;
  queued_known_ = 0;
  inflight_.clear();  // rejected or flushed: none of them is in the firmware any more
  inflight_bytes_ = 0;
  std::int64_t last = protocol_.last_line_number();
  if (settle_line_ == last + 1) return;  // it has everything we sent
  if (settle_line_ > last + 1 || settle_line_ < 1) {
    finish(JobState::failed,
           fmt::format("the printer asked for line {}, but the last line sent was {}", settle_line_,
                       last));
    return;
  }
  resend_next_ = settle_line_;
  resend_end_ = last;
}

void Streamer::handle_error(const PrinterReply& reply) {
  if (reply.is_protocol_error()) return;  // the Resend that follows says what to do
  if (reply.is_fatal_error()) {
    std::string heater = reply.heater_id.empty() ? "" : " (heater " + reply.heater_id + ")";
    finish(JobState::failed, "the printer halted: " + reply.text + heater);
    return;
  }
  message("printer error: " + reply.text);
}

void Streamer::handle_action(const PrinterReply& reply) {
  switch (reply.action) {
    case ActionKind::pause:
      want_pause_ = true;
      break;
    case ActionKind::resume:
      want_resume_ = true;
      break;
    case ActionKind::cancel:
      want_cancel_ = true;
      break;
    case ActionKind::notification:
      message("printer: " + reply.action_arg);
      break;
    case ActionKind::prompt_begin:
      prompt_open_ = true;
      message("printer asks: " + reply.action_arg + " (resume answers it)");
      break;
    case ActionKind::prompt_end:
      prompt_open_ = false;
      break;
    default:
      break;
  }
}

void Streamer::check_timers(Clock::time_point now) {
  if (settling_) {
    if (now >= settle_deadline_) finish_settle();
    return;
  }
  if (!inflight_.empty() && !stalled_) {
    bool long_running = std::any_of(inflight_.begin(), inflight_.end(),
                                    [](const InFlight& f) { return f.long_command; });
    double limit = probes_sent_ > 0 ? options_.probe_timeout_s
                   : long_running   ? options_.long_command_timeout_s
                                    : options_.reply_timeout_s;
    if (now - last_heard_ >= seconds(limit)) {
      if (probes_sent_ == 0 && probe_rounds_ >= kLostOkProbeRounds) {
        resync_lost_oks();
      } else if (probes_sent_ < options_.probe_attempts) {
        ++probes_sent_;
        ++probe_rounds_;
        {
          std::lock_guard lock(mutex_);
          ++job_.timeouts;
        }
        last_heard_ = now;
        send_probe();
      } else if (phase_ == Phase::connecting) {
        finish(JobState::failed, "the printer stopped answering during the handshake");
      } else {
        stall(fmt::format("the printer is not responding (no reply to {} M105 probes)",
                          probes_sent_));
      }
    }
  }
  if (phase_ == Phase::paused && !stalled_ && idle() && now >= next_watch_) watch_pause(now);
  if (phase_ == Phase::streaming && !stalled_ && now >= next_temperature_poll_)
    poll_temperatures(now);
}

// Printing on a firmware without auto-report: an M105 every printing_poll_s, as an ordinary
// queued line, so that the temperatures shown are live (OctoPrint polls every 5 s too).
void Streamer::poll_temperatures(Clock::time_point now) {
  const bool auto_report =
      firmware_.capability("AUTOREPORT_TEMP") && options_.autoreport_interval_s > 0;
  if (auto_report || options_.printing_poll_s <= 0) {
    next_temperature_poll_ = Clock::time_point::max();
    return;
  }
  next_temperature_poll_ = now + seconds(options_.printing_poll_s);
  const bool pending =
      std::any_of(inflight_.begin(), inflight_.end(), [](const InFlight& f) { return f.m105; }) ||
      std::find(queue_.begin(), queue_.end(), "M105") != queue_.end();
  if (!pending) queue_.push_back("M105");
}

void Streamer::watch_pause(Clock::time_point now) {
  next_watch_ = now + seconds(pause_watch_.keepalive_interval_s(options_.paused_poll_s));
  // The keep-awake command goes whatever the auto-report: a report does not tell the firmware
  // that a host is there. Without auto-report, M105 also brings the temperatures to watch.
  if (!options_.keepalive_command.empty()) queue_.push_back(options_.keepalive_command);
  bool auto_report = firmware_.capability("AUTOREPORT_TEMP") && options_.autoreport_interval_s > 0;
  if (!auto_report && command_word(options_.keepalive_command) != "M105") queue_.push_back("M105");
  bool raised = false;
  {
    std::lock_guard lock(mutex_);
    raised = pause_watch_.check_temperatures(temps_, now);
  }
  if (raised) notify_attention();
  if (auto warning = pause_watch_.take_warning()) message(*warning);
}

void Streamer::notify_attention() {
  const auto& attention = pause_watch_.attention();
  if (!attention) return;
  {
    std::lock_guard lock(mutex_);
    job_.attention = attention->message;
  }
  set_state(JobState::paused, pause_reason_, attention->message);
  message("needs attention: " + attention->message);
  pause_event_.attention = attention;
  if (observer_) contained("streamer: on_paused", [&] { observer_->on_paused(pause_event_); });
}

void Streamer::stall(const std::string& why) {
  stalled_ = true;
  // Parked, nothing waits to be sent: the pause the operator answers stays the one that matters
  // (its resume() resumes it), and the stall ends when the printer answers again.
  if (phase_ == Phase::paused && !restoring_) {
    message(why + " while paused; " + where());
    return;
  }
  set_state(JobState::paused, PauseReason::not_responding,
            why + "; nothing is lost, " + where() + "; resume when it answers");
  message(job_.message);
  if (observer_) {
    PauseEvent event;
    event.reason = PauseReason::not_responding;
    event.message = job_.message;
    event.layer = job_.last_acked_layer;
    event.last_acked_file_line = job_.last_acked_file_line;
    contained("streamer: on_paused", [&] { observer_->on_paused(event); });
  }
}

// ---- operator requests and phases -------------------------------------------------------------

void Streamer::handle_requests() {
  if (restoring_) {
    // A restored pause keeps its requests until it is known to be parked (then they act on
    // it); only a stall during the check ends at once.
    if (stalled_ && want_resume_.exchange(false)) end_stall();
    return;
  }
  if (want_cancel_.exchange(false)) begin_cancel();
  if (want_pause_.exchange(false) && phase_ == Phase::streaming && !is_final(job_.state)) {
    begin_pause(PauseReason::operator_request, job_.last_acked_layer, 0, 0);
  }
  if (want_resume_.exchange(false)) {
    if (stalled_ && phase_ != Phase::paused) {
      end_stall();
    } else if (phase_ == Phase::paused) {
      if (stalled_) end_stall();  // silent while parked: the operator answered the pause
      begin_resume(want_resume_mode_.load());
    } else if (firmware_waits_user_ || prompt_open_) {
      if (firmware_.capability("EMERGENCY_PARSER")) {
        // Unnumbered: the emergency parser acts on it on arrival, even with a full queue.
        std::string command = prompt_open_ ? "M876 S0" : "M108";
        InFlight entry;
        entry.bytes = command.size() + 1;
        entry.command = command;
        write_line(command, std::move(entry));
        prompt_open_ = false;
      } else {
        message("the firmware has no emergency parser: confirm on the printer itself");
      }
      firmware_waits_user_ = false;
    }
  }
}

void Streamer::end_stall() {
  stalled_ = false;
  probes_sent_ = 0;
  last_heard_ = Clock::now();
  if (phase_ == Phase::paused || restoring_) {
    set_state(JobState::paused, pause_reason_, pause_event_.message);
  } else {
    set_state(JobState::printing);
  }
}

void Streamer::begin_pause(PauseReason reason, int layer, double marker_z,
                           std::uint64_t marker_file_line) {
  planner_watch_.interrupt();  // the planner drains on purpose now
  phase_ = Phase::recording;
  pause_reason_ = reason;
  pause_event_ = PauseEvent{};
  pause_event_.reason = reason;
  pause_event_.layer = layer;
  pause_event_.marker_z = marker_z;
  pause_event_.marker_file_line = marker_file_line;
  position_.reset();
  position_requests_ = 1;
  for (auto& command : HostPause::record_commands()) queue_.push_back(command);
  set_state(JobState::pausing, reason);
}

void Streamer::advance_phase() {
  if (!idle()) return;
  switch (phase_) {
    case Phase::recording: {
      if (!position_known()) return;
      PauseState state;
      // The G-code sent gives the position to its last digit; M114 (two decimals) fills in
      // what it does not determine (after homing, before the first move).
      state.x = modes_.x().value_or(position_->x);
      state.y = modes_.y().value_or(position_->y);
      state.z = modes_.z().value_or(position_->z);
      state.e = modes_.e().value_or(position_->e);
      state.relative_e = modes_.relative_e();
      state.feed_mm_s = modes_.feed_mm_min() / 60.0;
      double reheat_c = 0;
      {
        std::lock_guard lock(mutex_);
        reheat_c = temps_.hotend().target_c;
      }
      std::string mesh_name = settings_.get_string("mesh_name");
      pause_event_.recorded = state;
      pause_event_.reheat_c = reheat_c;
      pause_event_.relative_xyz = modes_.relative_xyz();
      pause_event_.message = HostPause::message_for(pause_reason_, mesh_name);
      plan_ = host_pause_.plan(state, reheat_c, modes_.relative_xyz(), pause_event_.message);
      for (auto& command : plan_.park) queue_.push_back(command);
      phase_ = Phase::parking;
      return;
    }
    case Phase::verifying:
      verify_parked();
      return;
    case Phase::parking:
      enter_paused();
      return;
    case Phase::resume_check:
      check_resume();
      return;
    case Phase::resuming: {
      phase_ = Phase::streaming;
      set_state(JobState::printing);
      ResumeEvent event{resume_mode_, host_pause_.options().restore_timers};
      if (observer_) contained("streamer: on_resumed", [&] { observer_->on_resumed(event); });
      return;
    }
    case Phase::cancelling:
      for (auto& command : host_pause_.cancel_commands()) queue_.push_back(command);
      phase_ = Phase::cancel_sequence;
      if (queue_.empty()) finish(JobState::cancelled, "cancelled by the operator");
      return;
    case Phase::cancel_sequence:
      finish(JobState::cancelled, "cancelled by the operator");
      return;
    case Phase::streaming:
      if (source_done_ && !lookahead_) finish(JobState::done, "every line acknowledged");
      return;
    case Phase::connecting:
    case Phase::paused:
      return;
  }
}

void Streamer::begin_verify() {
  if (firmware_announced_start_) {
    finish(JobState::interrupted,
           "the printer was reset while paused (it announced a restart): the parked position is "
           "lost");
    return;
  }
  phase_ = Phase::verifying;
  position_.reset();
  position_requests_ = 1;
  queue_.push_back("M114");
}

bool Streamer::position_known() {
  if (position_) return true;
  if (position_requests_ >= 3) {
    finish(JobState::failed, "the printer does not report its position (M114)");
  } else {
    ++position_requests_;
    queue_.push_back("M114");
  }
  return false;
}

void Streamer::verify_parked() {
  if (!position_known()) return;
  // Where the park sequence left the head (firmware_pause_sequence's lift).
  const auto& options = host_pause_.options();
  const auto& recorded = pause_event_.recorded;
  const double park_z = host_pause_.park_z(recorded.z);
  constexpr double kTolerance_mm = 0.1;
  bool parked = std::abs(position_->x - options.park_x) <= kTolerance_mm &&
                std::abs(position_->y - options.park_y) <= kTolerance_mm &&
                std::abs(position_->z - park_z) <= kTolerance_mm;
  if (!parked) {
    finish(JobState::interrupted,
           fmt::format("the printer was reset or moved while paused: it is at X{:.2f} Y{:.2f} "
                       "Z{:.2f}, not at the park position X{:.2f} Y{:.2f} Z{:.2f}; the parked "
                       "position is lost",
                       position_->x, position_->y, position_->z, options.park_x, options.park_y,
                       park_z));
    return;
  }
  restoring_ = false;
  enter_paused();
}

void Streamer::enter_paused() {
  phase_ = Phase::paused;
  const auto& options = host_pause_.options();
  PauseWatch::Expectations expect;
  {
    std::lock_guard lock(mutex_);
    expect.bed_target_c = temps_.bed().target_c;
    expect.hotend_target_c = temps_.hotend().target_c;
  }
  expect.park_x = options.park_x;
  expect.park_y = options.park_y;
  expect.park_z = host_pause_.park_z(pause_event_.recorded.z);
  expect.idle_timeout_s = idle_timeout_s_;
  expect.idle_timeout_stops_motors = idle_timeout_stops_motors_;
  expect.bed_tolerance_c = options_.bed_tolerance_c;
  pause_watch_.begin(expect);
  next_watch_ = Clock::now() + seconds(pause_watch_.keepalive_interval_s(options_.paused_poll_s));
  pause_event_.timers_disarmed = options.disarm_timers;
  pause_event_.attention.reset();
  pause_event_.last_acked_file_line = job_.last_acked_file_line;
  set_state(JobState::paused, pause_reason_, pause_event_.message);
  if (observer_) contained("streamer: on_paused", [&] { observer_->on_paused(pause_event_); });
}

void Streamer::begin_resume(ResumeMode mode) {
  if (const auto& attention = pause_watch_.attention()) {
    if (auto refusal = attention->refusal(mode)) {
      message(*refusal);
      return;  // still paused, still needing attention
    }
  }
  resume_mode_ = mode;
  if (mode == ResumeMode::rehome) {
    for (auto& command : host_pause_.rehome_commands(pause_watch_.expectations().park_z))
      queue_.push_back(command);
  }
  // Never onto a moved head: M114 first.
  position_.reset();
  position_requests_ = 1;
  queue_.push_back("M114");
  phase_ = Phase::resume_check;
  set_state(JobState::resuming, pause_reason_);
}

void Streamer::check_resume() {
  if (!position_known()) return;
  bool heaters_went_off = false;
  {
    std::lock_guard lock(mutex_);  // the last report before the resume counts too
    heaters_went_off = pause_watch_.check_temperatures(temps_);
  }
  const auto& raised = pause_watch_.attention();
  if ((heaters_went_off && raised && raised->refusal(resume_mode_)) ||
      pause_watch_.check_position(*position_)) {
    phase_ = Phase::paused;
    notify_attention();
    return;
  }
  if (resume_mode_ == ResumeMode::rehome) pause_watch_.position_restored();
  const auto& attention = pause_watch_.attention();
  if (attention && attention->heaters_off) {
    const double bed_c = pause_watch_.expectations().bed_target_c;
    if (bed_c > 0)
      for (auto& command : host_pause_.reheat_bed_commands(bed_c)) queue_.push_back(command);
    pause_watch_.heaters_restored();
  }
  pause_watch_.end();
  pause_event_.attention.reset();
  {
    std::lock_guard lock(mutex_);
    job_.attention.clear();
  }
  for (auto& command : plan_.resume) queue_.push_back(command);
  phase_ = Phase::resuming;
}

void Streamer::begin_cancel() {
  if (is_final(job_.state) || phase_ == Phase::cancelling || phase_ == Phase::cancel_sequence) {
    return;
  }
  if (phase_ == Phase::connecting) {
    finish(JobState::cancelled, "cancelled before printing");
    return;
  }
  queue_.clear();
  lookahead_.reset();
  source_done_ = true;
  // A heat wait or M0 in flight would hold the cancel back: the emergency parser breaks it.
  bool waiting = std::any_of(inflight_.begin(), inflight_.end(),
                             [](const InFlight& f) { return is_breakable_wait(f.command); });
  if (waiting && firmware_.capability("EMERGENCY_PARSER")) {
    InFlight entry;
    entry.bytes = 5;
    entry.command = "M108";
    write_line("M108", std::move(entry));
  }
  stalled_ = false;
  pause_watch_.end();
  {
    std::lock_guard lock(mutex_);
    job_.attention.clear();
  }
  phase_ = Phase::cancelling;
  set_state(JobState::cancelling);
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

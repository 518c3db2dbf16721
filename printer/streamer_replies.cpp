// Streamer: what the printer answers: oks, resends, errors, actions, stray acknowledgements.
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
    if (stalled_) answered_again();
  }
  if (settling_ && reply.kind != ReplyKind::temperature) {
    settle_deadline_ = now + settle_quiet_;
  }
  if (phases_.paused() && phases_.watch().check_text(line, now)) apply(phases_.attention_step());
  if (reply.kind != ReplyKind::temperature && reply.kind != ReplyKind::ok) {
    // Marlin answers an unnumbered tail that is no command with this, then its ok.
    bool unknown =
        reply.kind == ReplyKind::echo && reply.text.find("Unknown command") != std::string::npos;
    unknown_command_ = unknown ? reply.text : std::string();
  }
  dispatch_reply(reply);
}

void Streamer::answered_again() {
  if (options_.resume_when_responding || (phases_.paused() && !phases_.restoring())) {
    stalled_ = false;
    message(phases_.paused() ? "the printer answers again (still paused)"
                             : "the printer answers again: resuming");
    if (phases_.paused() || phases_.restoring()) {
      set_state(JobState::paused, phases_.reason(), phases_.event().message);
    } else {
      set_state(JobState::printing);
    }
  } else if (job_.message.find("answers again") == std::string::npos) {
    set_state(JobState::paused, PauseReason::not_responding,
              "the printer answers again: resume to continue; " + where());
    message(job_.message);
  }
}

void Streamer::dispatch_reply(const PrinterReply& reply) {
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
      if (reply.position && phases_.wants_position()) {
        phases_.note_position(*reply.position);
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
  InFlight entry = lines_.take_front();
  if (!entry.traits.m105) probe_rounds_ = 0;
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
  // An ok for a line no longer in flight (stale) covers nothing.
  for (std::size_t count = lines_.count_through(n); count > 0; --count) ack_front();
}

// A move of the file acknowledged while streaming tells how deep the planner is.
void Streamer::watch_planner(std::int64_t ok_line, int planner_free) {
  const auto& in_flight = lines_.in_flight();
  const auto entry = std::find_if(in_flight.begin(), in_flight.end(),
                                  [&](const InFlight& f) { return f.n && *f.n == ok_line; });
  bool move = false;
  if (entry != in_flight.end() && entry->source && phases_.streaming()) {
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
  bool unnumbered = lines_.any([](const InFlight& f) { return !f.n; });
  bool m110 = lines_.any([](const InFlight& f) { return LineProtocol::is_m110(f.command); });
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
    const bool matched = lines_.count_through(*reply.ok_line) > 0;
    if (reply.planner_free) watch_planner(*reply.ok_line, *reply.planner_free);
    ack_through_number(*reply.ok_line);
    lines_.note_queue(*reply.ok_line, matched, reply.buffer_free);
    return;
  }
  lines_.forget_queue();
  if (lines_.empty()) return;
  // M105's ok carries temperatures: it covers every line before the oldest M105 in flight.
  if (reply.temperatures) {
    const std::size_t count =
        lines_.count_through_first([](const InFlight& f) { return f.traits.m105; });
    if (count > 0) {
      for (std::size_t i = 0; i < count; ++i) ack_front();
      return;
    }
  }
  // With ADVANCED_OK every numbered line's ok names it: a bare ok is for the oldest unnumbered
  // line, and the firmware works in order, so it covers the numbered lines before that one.
  if (firmware_.advanced_ok && lines_.in_flight().front().n) {
    const std::size_t count = lines_.count_through_first([](const InFlight& f) { return !f.n; });
    if (count > 0) {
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
  for (const auto& f : lines_.in_flight()) {
    if (f.n) stray.lines_in_flight.push_back(*f.n);
    if (f.source) stray.file_lines_in_flight.push_back(f.source->file_line);
  }
  {
    std::lock_guard lock(mutex_);
    stray.count = ++job_.stray_acks;
    if (stray.ran_command) ++job_.stray_commands;
  }
  stray.pausing = stray.ran_command && options_.stray_command == StrayPolicy::pause &&
                  phases_.streaming() && !is_final(job_.state);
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
  const auto& in_flight = lines_.in_flight();
  const std::string lines =
      in_flight.front().n && in_flight.back().n
          ? fmt::format("lines {} to {}", *in_flight.front().n, *in_flight.back().n)
          : "the lines in flight";
  message("the printer answers, but the oks of " + lines +
          " never came (lost, or they carry no line number): taken as acknowledged");
  while (!lines_.empty()) ack_front();
  lines_.forget_queue();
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
  for (int earlier = 0; earlier < bare_oks_ - 1 && !lines_.empty(); ++earlier) ack_front();
  bare_oks_ = 0;
  return !lines_.empty();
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
    if (const HistoryEntry* entry = lines_.find_sent(line); entry && entry->source)
      file_line = fmt::format(" (file line {}: {})", entry->source->file_line, entry->command);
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
  auto front = [&]() -> const InFlight& { return lines_.in_flight().front(); };
  while (!lines_.empty() && front().n && *front().n < line) ack_front();
  while (!lines_.empty() && !front().n) ack_front();
  stale_expected_ = lines_.in_flight().size();
  lines_.forget_queue();
  settling_ = true;
  settle_line_ = line;
  // Stale replies come for as long as the bytes in flight take on the wire, and then some.
  double wire_s = options_.baud > 0 ? 3.0 * 10.0 * static_cast<double>(lines_.bytes_in_flight()) /
                                          static_cast<double>(options_.baud)
                                    : 0.0;
  settle_quiet_ = seconds(std::max(options_.resend_quiet_s, wire_s));
  settle_deadline_ = Clock::now() + settle_quiet_;
  if (stale_expected_ == 0) finish_settle();
}

void Streamer::finish_settle() {
  settling_ = false;
  lines_.clear_in_flight();  // rejected or flushed: none of them is in the firmware any more
  std::int64_t last = protocol_.last_line_number();
  if (settle_line_ == last + 1) return;  // it has everything we sent
  if (settle_line_ > last + 1 || settle_line_ < 1) {
    finish(JobState::failed,
           fmt::format("the printer asked for line {}, but the last line sent was {}", settle_line_,
                       last));
    return;
  }
  lines_.resend(settle_line_, last);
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

}  // namespace zipfab::printer

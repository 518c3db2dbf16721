// Streamer: the send side: the loop, the window, new lines, resends from the history.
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

// ---- the loop -------------------------------------------------------------------------------

void Streamer::loop_once() {
  handle_requests();
  if (is_final(job_.state)) return;
  pump();
  if (is_final(job_.state)) return;

  auto now = Clock::now();
  Clock::duration wait = std::chrono::milliseconds(250);
  if (settling_) wait = std::min(wait, settle_deadline_ - now);
  if (!lines_.empty() && !stalled_ && !settling_) {
    bool long_running = lines_.any([](const InFlight& f) { return f.traits.long_command; });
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
  return lines_.empty() && queue_.empty() && !settling_ && !lines_.resending();
}

void Streamer::pump() {
  while (!settling_ && !stalled_ && !is_final(job_.state)) {
    if (lines_.resending()) {
      if (!resend_next()) return;
    } else if (!queue_.empty()) {
      if (!window_takes(queue_.front())) return;
      std::string next = std::move(queue_.front());
      queue_.pop_front();
      send_new(next, std::nullopt);
    } else if (!phases_.streaming() || !source_ || source_done_ || !send_from_file()) {
      return;
    }
  }
}

bool Streamer::window_takes(const std::string& command) const {
  return lines_.allows(LineProtocol::framed_bytes(protocol_.next_line_number(), command),
                       window_.credit());
}

bool Streamer::resend_next() {
  const HistoryEntry* entry = lines_.next_resend();
  if (!entry) {
    finish(JobState::failed,
           fmt::format("the printer asked for line {}, which is no longer in the resend "
                       "history ({} lines)",
                       lines_.resend_next(), options_.history_lines));
    return false;
  }
  if (!lines_.allows(entry->framed.size() + 1, window_.credit())) return false;
  send_history(*entry);
  lines_.resent();
  return true;
}

bool Streamer::send_from_file() {
  if (!arc_lines_.empty()) {
    if (!window_takes(arc_lines_.front())) return false;
    std::string line = std::move(arc_lines_.front());
    arc_lines_.pop_front();
    send_new(line, arc_lines_.empty() ? arc_ref_ : std::nullopt);
    return true;
  }
  if (!lookahead_) {
    lookahead_ = source_->next();
    if (!lookahead_) {
      source_done_ = true;
      return false;
    }
  }
  if (lookahead_->kind == LineKind::host) {
    take_host_line();
    return true;
  }
  if (!window_takes(lookahead_->text)) return false;
  SourceRef ref{lookahead_->file_line, lookahead_->layer, lookahead_->end_offset};
  std::string text = std::move(lookahead_->text);
  lookahead_.reset();
  const GcodeCommand parsed = GcodeCommand::parse(text);
  if (arcs_as_lines() && is_arc(parsed.name)) return cut_arc(text, ref);
  send_new(text, parsed, ref);
  return true;
}

void Streamer::take_host_line() {
  auto where = fmt::format("{}:{}", source_->path().string(), lookahead_->file_line);
  auto host = HostCommand::parse(lookahead_->text, where);
  int layer = lookahead_->layer;
  if (auto it = host.arguments.find("layer"); it != host.arguments.end())
    layer = std::atoi(it->second.c_str());
  double z = 0;
  if (auto it = host.arguments.find("z"); it != host.arguments.end())
    z = std::atof(it->second.c_str());
  std::uint64_t marker_line = lookahead_->file_line;
  lookahead_.reset();
  begin_pause(host.word == "mesh" ? PauseReason::mesh : PauseReason::operator_request, layer, z,
              marker_line);
}

bool Streamer::cut_arc(const std::string& text, const SourceRef& ref) {
  std::string error;
  auto lines = arc_as_lines(text, modes_, error);
  if (!lines) {
    finish(JobState::failed, fmt::format("{}:{}: the printer has no arcs (Cap:ARCS:0) and "
                                         "this arc cannot be cut into lines: {}",
                                         source_->path().string(), ref.file_line, error));
    return false;
  }
  if (lines->empty()) return true;  // shorter than Marlin plans
  arc_lines_.assign(std::make_move_iterator(lines->begin()), std::make_move_iterator(lines->end()));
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
  return true;
}

void Streamer::send_new(const std::string& command, std::optional<SourceRef> source) {
  send_new(command, GcodeCommand::parse(command), source);
}

// The one place a line is read as it goes out: the modes, the temperature targets and the
// line's traits all come from this parse.
void Streamer::send_new(const std::string& command, const GcodeCommand& parsed,
                        std::optional<SourceRef> source) {
  std::int64_t n = protocol_.next_line_number();
  std::string framed = protocol_.frame_next(command);
  modes_.note(parsed);
  const LineTraits traits = LineTraits::of(parsed);
  {
    std::lock_guard lock(mutex_);
    temps_.note(parsed);
    if (source) job_.current_layer = source->layer;
  }
  lines_.remember(HistoryEntry{n, framed, command, traits, source});
  InFlight entry;
  entry.n = n;
  entry.bytes = framed.size() + 1;
  entry.traits = traits;
  entry.source = source;
  entry.command = command;
  write_line(framed, std::move(entry));
}

void Streamer::send_history(const HistoryEntry& history) {
  InFlight entry;
  entry.n = history.n;
  entry.bytes = history.framed.size() + 1;
  entry.traits = history.traits;
  entry.source = history.source;
  entry.command = history.command;
  {
    std::lock_guard lock(mutex_);
    ++job_.lines_resent;
  }
  write_line(history.framed, std::move(entry));
}

void Streamer::write_line(const std::string& framed, InFlight entry) {
  if (lines_.empty()) last_heard_ = Clock::now();  // the silence timer starts now
  lines_.sent(std::move(entry));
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
  if (!lines_.fits_ring(bytes)) return;  // never overfill the ring
  send_new("M105", std::nullopt);
}

}  // namespace zipfab::printer

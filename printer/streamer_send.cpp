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

}  // namespace zipfab::printer

#include "printer/send_window.hpp"

#include "printer/gcode_reader.hpp"
#include "printer/streamer_support.hpp"

namespace zipfab::printer {

LineTraits LineTraits::of(const GcodeCommand& command) {
  return {streamer_detail::is_long_command(command.name), command.name == "M105",
          streamer_detail::is_breakable_wait(command.name)};
}

bool SendWindow::allows(std::size_t bytes, bool credit) const {
  if (in_flight_.empty()) return true;
  if (!credit) return false;
  // Lines the last ok showed in the command queue have left the receive ring; every other
  // line in flight may still be in it (or on its way), and those must fit the ring and the
  // free queue slots.
  const std::size_t queued = std::min(queued_known_, in_flight_.size());
  std::size_t ring_bytes = bytes_;
  for (std::size_t i = 0; i < queued; ++i) ring_bytes -= in_flight_[i].bytes;
  const std::size_t ring_lines = in_flight_.size() - queued;
  if (ring_bytes + bytes + 1 > limits_.rx_buffer_bytes) return false;
  const int slots = free_slots_ >= 0 ? free_slots_ : limits_.command_buffer_lines;
  return static_cast<int>(ring_lines) < std::max(1, slots);
}

bool SendWindow::fits_ring(std::size_t bytes) const {
  return bytes_ + bytes + 1 <= limits_.rx_buffer_bytes;
}

void SendWindow::sent(Line line) {
  bytes_ += line.bytes;
  in_flight_.push_back(std::move(line));
}

void SendWindow::remember(Sent entry) {
  history_.push_back(std::move(entry));
  while (history_.size() > limits_.history_lines) history_.pop_front();
}

SendWindow::Line SendWindow::take_front() {
  Line line = std::move(in_flight_.front());
  in_flight_.pop_front();
  bytes_ -= std::min(bytes_, line.bytes);
  if (queued_known_ > 0) --queued_known_;
  return line;
}

std::size_t SendWindow::count_through(std::int64_t n) const {
  return count_through_first([&](const Line& line) { return line.n && *line.n == n; });
}

void SendWindow::clear_in_flight() {
  in_flight_.clear();
  bytes_ = 0;
  queued_known_ = 0;
}

void SendWindow::note_queue(std::int64_t ok_line, bool matched, std::optional<int> buffer_free) {
  queued_known_ = 0;
  if (!buffer_free) return;
  free_slots_ = *buffer_free;
  max_free_slots_ = std::max(max_free_slots_, free_slots_);
  const int size = std::min(limits_.command_buffer_lines, max_free_slots_ + 1);
  const int queued = size - free_slots_ - 1;
  if (!matched || queued <= 0) return;
  std::size_t count = 0;
  std::int64_t expect = ok_line + 1;
  for (const auto& line : in_flight_) {
    if (count == static_cast<std::size_t>(queued) || !line.n || *line.n != expect) break;
    ++count;
    ++expect;
  }
  queued_known_ = count;
}

void SendWindow::resend(std::int64_t from, std::int64_t to) {
  resend_next_ = from;
  resend_end_ = to;
}

const SendWindow::Sent* SendWindow::next_resend() const {
  return find_sent(resend_next_);
}

const SendWindow::Sent* SendWindow::find_sent(std::int64_t n) const {
  if (history_.empty() || n < history_.front().n || n > history_.back().n) return nullptr;
  return &history_[static_cast<std::size_t>(n - history_.front().n)];
}

}  // namespace zipfab::printer

// SimCable: bytes each way with their times, and the firmware fed in time order.
#include "printer/sim/sim_cable.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <limits>

#include "printer/sim/sim_firmware.hpp"

namespace zipfab::printer::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kWireBytes = 4096;      // what the "cable" holds before the host blocks
constexpr std::size_t kMaxTxBytes = 1 << 20;  // output kept while nobody reads the pty

}  // namespace

SimCable::SimCable(int master, long baud, double reply_latency_s)
    : master_(master),
      byte_s_(baud > 0 ? 10.0 / static_cast<double>(baud) : 0.0),
      reply_latency_s_(reply_latency_s) {}

void SimCable::read_host(double now_s) {
  if (wire_.size() >= kWireBytes) return;
  char buf[4096];
  const ssize_t n = ::read(master_, buf, std::min(sizeof buf, kWireBytes - wire_.size()));
  for (ssize_t i = 0; i < n; ++i) {
    last_arrival_s_ = std::max(last_arrival_s_, now_s) + byte_s_;
    wire_.emplace_back(byte_s_ > 0 ? last_arrival_s_ : now_s, buf[i]);
  }
}

void SimCable::feed(SimFirmware& firmware, double now_s) {
  int idle_spins = 0;
  for (int guard = 0; guard < 1000000; ++guard) {
    const double t_fw = firmware.next_wakeup_s(cursor_s_);
    const double t_byte = wire_.empty() ? kInf : wire_.front().first;
    if (std::min(t_fw, t_byte) > now_s) break;
    if (t_fw < t_byte) {
      cursor_s_ = std::max(cursor_s_, t_fw);
      firmware.run(cursor_s_);
      if (firmware.disconnect_requested()) return;
      if (++idle_spins > 1000) break;  // no progress: try again on the next turn
      continue;
    }
    idle_spins = 0;
    cursor_s_ = std::max(cursor_s_, t_byte);
    firmware.run(cursor_s_);  // drain the ring as of the byte's arrival
    const std::size_t room = std::max<std::size_t>(firmware.rx_free(), 1);
    const double limit = std::min(now_s, t_fw);
    std::string chunk;
    double t_last = t_byte;
    while (!wire_.empty() && chunk.size() < room &&
           (chunk.empty() || wire_.front().first <= limit)) {
      t_last = wire_.front().first;
      chunk += wire_.front().second;
      wire_.pop_front();
    }
    cursor_s_ = std::max(cursor_s_, t_last);
    firmware.receive(chunk, cursor_s_);
    firmware.run(cursor_s_);
    if (firmware.disconnect_requested()) return;
  }
  firmware.run(std::max(cursor_s_, now_s));
  cursor_s_ = std::max(cursor_s_, now_s);
}

void SimCable::send_output(std::string output, double now_s) {
  if (!output.empty()) delayed_.emplace_back(now_s + reply_latency_s_, std::move(output));
  while (!delayed_.empty() && delayed_.front().first <= now_s) {
    if (tx_.empty()) tx_next_s_ = std::max(tx_next_s_, delayed_.front().first);
    tx_ += delayed_.front().second;
    delayed_.pop_front();
    if (tx_.size() > kMaxTxBytes) tx_.erase(0, tx_.size() - kMaxTxBytes);
  }
  write_due(now_s);
}

void SimCable::write_due(double now_s) {
  if (tx_.empty()) return;
  std::size_t allowed = tx_.size();
  if (byte_s_ > 0) {
    if (now_s < tx_next_s_) return;
    allowed = std::min(tx_.size(), static_cast<std::size_t>((now_s - tx_next_s_) / byte_s_) + 1);
  }
  const ssize_t n = ::write(master_, tx_.data(), allowed);
  if (n > 0) {
    tx_.erase(0, static_cast<std::size_t>(n));
    tx_next_s_ += static_cast<double>(n) * byte_s_;
    tx_blocked_ = false;
  } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
    tx_blocked_ = true;
  }
}

double SimCable::next_event_s(const SimFirmware& firmware) const {
  double next = firmware.next_wakeup_s(cursor_s_);
  if (!wire_.empty()) {
    const std::size_t fill = firmware.rx_free();
    for (std::size_t i = 0; i < wire_.size(); ++i) {
      if (wire_[i].second == '\n' || wire_[i].second == '\r' || i >= fill) {
        next = std::min(next, wire_[i].first);
        break;
      }
    }
  }
  if (!tx_.empty() && !tx_blocked_) next = std::min(next, tx_next_s_);
  if (!delayed_.empty()) next = std::min(next, delayed_.front().first);
  return next;
}

short SimCable::poll_events() const {
  short events = 0;
  if (wire_.size() < kWireBytes) events |= POLLIN;
  if (!tx_.empty() && tx_blocked_) events |= POLLOUT;
  return events;
}

void SimCable::flush(SimFirmware& firmware) {
  std::string rest;
  for (auto& [due, text] : delayed_) rest += text;
  tx_ += rest;
  tx_ += firmware.take_output();
  if (!tx_.empty()) {
    [[maybe_unused]] const auto n = ::write(master_, tx_.data(), tx_.size());
  }
}

}  // namespace zipfab::printer::sim

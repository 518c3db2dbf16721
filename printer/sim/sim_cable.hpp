// SimCable: the serial cable between the pty and the simulated firmware, in firmware time.
#pragma once

#include <cstddef>
#include <deque>
#include <string>
#include <utility>

namespace zipfab::printer::sim {

class SimFirmware;

// Both directions of the wire: the bytes the host wrote on their way to the UART, each with its
// arrival time at the baud rate, and the firmware's output held back by the reply latency and
// paced at the baud rate on its way back. Times are seconds since the printer started.
class SimCable {
 public:
  // `master`: the pty's master side (non-blocking); `baud` 0 for an instant wire.
  SimCable(int master, long baud, double reply_latency_s);

  // What the host wrote, as long as the cable has room.
  void read_host(double now_s);
  // Every byte and every wakeup of the firmware up to `now_s`, in time order.
  void feed(SimFirmware& firmware, double now_s);
  // The firmware's new output, due after the reply latency; then what is due goes out.
  void send_output(std::string output, double now_s);
  // When something next happens: a firmware wakeup, a line end (or a full ring) arriving, a
  // byte due to go out. Bytes before a line end are delivered with it, with their own times.
  double next_event_s(const SimFirmware& firmware) const;
  // The pty events to wait for: POLLIN while the cable has room, POLLOUT while output waits
  // on a full pty.
  short poll_events() const;
  // Best effort at the end: every reply still held back, written at once.
  void flush(SimFirmware& firmware);

 private:
  void write_due(double now_s);

  int master_;
  double byte_s_;  // one byte's time on the wire (10 bits)
  double reply_latency_s_;
  std::deque<std::pair<double, char>> wire_;  // bytes on their way to the UART
  double last_arrival_s_ = 0;
  double cursor_s_ = 0;                                 // firmware time
  std::deque<std::pair<double, std::string>> delayed_;  // output not yet due (reply latency)
  std::string tx_;
  double tx_next_s_ = 0;
  bool tx_blocked_ = false;
};

}  // namespace zipfab::printer::sim

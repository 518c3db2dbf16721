// SendWindow: the lines between the host and the firmware, as the host keeps them: those in
// flight (sent, not yet acknowledged, oldest first), the history a Resend is answered from, what
// the last ok told of the firmware's command queue, and the resend cursor. Pure bookkeeping, no
// link and no clock: the Streamer decides when to send and what an ok means, and keeps the
// lines here (tests/printer/send_window_test.cpp drives it without a printer).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

namespace zipfab::printer {

struct GcodeCommand;

// Where a line of the file came from: acknowledging it moves the job's progress there.
struct SourceRef {
  std::uint64_t file_line = 0;
  int layer = -1;
  std::uint64_t end_offset = 0;
};

// What the streamer needs to know of a line, from its name, read once when it is first sent.
struct LineTraits {
  bool long_command = false;    // homing, heat waits, dwell...: the silence timeout does not apply
  bool m105 = false;            // its ok carries temperatures
  bool breakable_wait = false;  // M108 (the emergency parser) ends it
  static LineTraits of(const GcodeCommand& command);
};

class SendWindow {
 public:
  struct Limits {
    std::size_t rx_buffer_bytes = 128;  // Marlin RX_BUFFER_SIZE
    int command_buffer_lines = 4;       // Marlin BUFSIZE: slots before the first B report
    std::size_t history_lines = 512;    // lines kept for re-sending
  };
  struct Line {                     // in flight
    std::optional<std::int64_t> n;  // none: an unnumbered emergency command (M108)
    std::size_t bytes = 0;          // on the wire, with the newline
    LineTraits traits;
    std::optional<SourceRef> source;
    std::string command;
  };
  struct Sent {  // in the history
    std::int64_t n = 0;
    std::string framed;
    std::string command;
    LineTraits traits;
    std::optional<SourceRef> source;
  };

  explicit SendWindow(Limits limits) : limits_(limits) {}

  // ---- sending ---------------------------------------------------------------------------
  // May a line of `bytes` go now? With nothing in flight, always; in ping-pong, never more;
  // with credit, only while the lines that may still sit in the receive ring fit it (a ring of
  // N bytes holds N - 1, as in Marlin) and the free queue slots the last ok reported.
  bool allows(std::size_t bytes, bool credit) const;
  // Would `bytes` more fit the receive ring with everything in flight still in it?
  bool fits_ring(std::size_t bytes) const;
  void sent(Line line);
  // A numbered line into the history (the oldest beyond history_lines dropped).
  void remember(Sent entry);

  // ---- acknowledging ---------------------------------------------------------------------
  const std::deque<Line>& in_flight() const { return in_flight_; }
  bool empty() const { return in_flight_.empty(); }
  std::size_t bytes_in_flight() const { return bytes_; }
  Line take_front();  // the oldest line, acknowledged
  // How many lines from the front an ok naming line `n` covers (the firmware works in order);
  // 0 when no line in flight has that number (a stale ok).
  std::size_t count_through(std::int64_t n) const;
  // How many lines from the front up to the first that `pred` holds for; 0 if none does.
  template <class Pred>
  std::size_t count_through_first(Pred pred) const {
    auto it = std::find_if(in_flight_.begin(), in_flight_.end(), pred);
    return it == in_flight_.end() ? 0 : static_cast<std::size_t>(it - in_flight_.begin()) + 1;
  }
  template <class Pred>
  bool any(Pred pred) const {
    return std::any_of(in_flight_.begin(), in_flight_.end(), pred);
  }
  // Rejected or flushed after a Resend: none of them is in the firmware any more.
  void clear_in_flight();

  // ---- the firmware's queue (ADVANCED_OK's B) ---------------------------------------------
  // An ok naming line `ok_line` reported `buffer_free` free slots. When the ok was sent its
  // own line still held a slot: the queue held that line and `queued` more, the next ones
  // sent (the firmware reads in order). Trusted only when the ok was for a line in flight and
  // the next ones follow it without a gap; they have left the receive ring.
  void note_queue(std::int64_t ok_line, bool matched, std::optional<int> buffer_free);
  void forget_queue() { queued_known_ = 0; }             // nothing known to have left the ring
  void set_free_slots(int free) { free_slots_ = free; }  // the handshake's ok
  int free_slots() const { return free_slots_; }
  std::size_t queued_known() const { return queued_known_; }

  // ---- resending -------------------------------------------------------------------------
  // Lines `from` to `to` are to be sent again from the history, in order.
  void resend(std::int64_t from, std::int64_t to);
  bool resending() const { return resend_next_ <= resend_end_; }
  std::int64_t resend_next() const { return resend_next_; }
  // The next line to re-send; nullptr when it is no longer in the history (the job cannot go
  // on). resent() moves past it once it went.
  const Sent* next_resend() const;
  void resent() { ++resend_next_; }
  const Sent* find_sent(std::int64_t n) const;  // in the history, or nullptr

 private:
  Limits limits_;
  std::deque<Line> in_flight_;
  std::size_t bytes_ = 0;
  int free_slots_ = -1;           // B of the last ok; -1 before the first
  int max_free_slots_ = -1;       // largest B seen: the queue holds that + 1 when idle
  std::size_t queued_known_ = 0;  // oldest lines in flight known to sit in the queue
  std::deque<Sent> history_;
  std::int64_t resend_next_ = 1;  // re-send cursor: [resend_next_, resend_end_]
  std::int64_t resend_end_ = 0;
};

}  // namespace zipfab::printer

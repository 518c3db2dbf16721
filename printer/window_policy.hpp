// WindowPolicy: when the streamer keeps several lines in flight (the credit window) and when it
// sends one at a time, and which oks show that the firmware ran a line the host never numbered.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "printer/printer_reply.hpp"

namespace zipfab::printer {

// How many lines may be in flight.
enum class WindowMode {
  automatic,  // credit while the line is clean (ADVANCED_OK only), ping-pong after a line error
  ping_pong,  // one line, wait for its ok
  credit,     // up to the free buffer slots the oks report, within the receive buffer
};

// What a firmware that ran a line the host did not number gets (stray_command).
enum class StrayPolicy {
  pause,  // park as for an operator pause: the operator looks at the part, resumes or cancels
  warn,   // a message and the count only
};

// The window changed, and why (journalled by the daemon, printed by `zipfab stream`).
struct WindowChange {
  bool credit = false;
  std::string reason;
};

class WindowPolicy {
 public:
  // `clean_lines`: under `automatic`, lines acknowledged without a line error before the credit
  // window comes back after one (0: never).
  WindowPolicy(WindowMode mode, std::uint64_t clean_lines);

  // After the handshake: the window the job starts with.
  WindowChange start(bool advanced_ok);
  bool credit() const { return credit_; }
  WindowMode mode() const { return mode_; }

  // A refused line (Resend) or a stray acknowledgement. Under `automatic` the credit window
  // ends: with one line in flight no half line can sit behind a refused one in the firmware's
  // receive ring, so no tail of one can run unchecked.
  std::optional<WindowChange> line_error(const std::string& what);
  // One line acknowledged without error: counts the clean stretch.
  std::optional<WindowChange> acknowledged();
  // The oks stopped naming their lines: one line at a time for the rest of the job.
  std::optional<WindowChange> plain_oks();

  // ---- stray acknowledgements (ADVANCED_OK only) -------------------------------------------
  // Marlin's ok for a command it ran names the command's own N and always carries P and B; the
  // ok after a refused line is a bare "ok". So an ok with P or B and no N, while no unnumbered
  // line of the host is in flight, is the ok of a line the host never numbered: the tail of a
  // line cut by a flush. An ok that names a line at or before the last one named (its N does
  // not advance, no M110 in flight) is the same from a firmware that reports its last N.
  enum class OkKind { normal, stray_unnumbered, stray_repeated };
  OkKind classify(const PrinterReply& ok, bool unnumbered_in_flight, bool m110_in_flight) const;
  // Every ok that names a line (after classify() said normal).
  void note_ok_line(std::int64_t n) { last_ok_line_ = n; }
  // The handshake's M110 N0: line numbers start again.
  void numbering_reset() { last_ok_line_.reset(); }

 private:
  WindowMode mode_;
  std::uint64_t clean_lines_;
  bool advanced_ok_ = false;
  bool credit_ = false;
  bool plain_oks_ = false;
  std::uint64_t clean_run_ = 0;  // lines acknowledged since the last line error
  std::optional<std::int64_t> last_ok_line_;
};

std::string_view to_string(WindowMode mode);     // "auto", "ping-pong", "credit"
std::string_view to_string(StrayPolicy policy);  // "pause", "warn"

}  // namespace zipfab::printer

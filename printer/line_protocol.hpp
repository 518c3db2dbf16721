// LineProtocol: Marlin's host line framing (N<n> <cmd>*<xor>), comment stripping and line limits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/input_error.hpp"

namespace zipfab::printer {

// A G-code line that cannot be sent: its framed form is longer than the firmware accepts.
// Raised before streaming starts; the message names the source line number.
class LineTooLongError : public InputError {
 public:
  LineTooLongError(const std::string& message, std::size_t source_line, std::size_t framed_bytes)
      : InputError(message), source_line_(source_line), framed_bytes_(framed_bytes) {}
  std::size_t source_line() const { return source_line_; }    // 1-based line in the G-code file
  std::size_t framed_bytes() const { return framed_bytes_; }  // incl. the trailing '\n'

 private:
  std::size_t source_line_;
  std::size_t framed_bytes_;
};

// What one source line of a G-code file is, once comments and whitespace are gone.
enum class LineKind {
  empty,    // blank or comment only: nothing is sent
  command,  // a G/M/T... command: framed and sent
  host,     // starts with '@' (e.g. "@pause mesh ..."): executed by the host, never sent
};

struct PreparedLine {
  LineKind kind = LineKind::empty;
  // command: the command without comment and surrounding whitespace ("G1 X5 Y3").
  // host: the whole trimmed line including the leading '@' ("@pause mesh layer=3").
  // empty: "".
  std::string text;
};

// A line as the firmware sees it (the parse the simulated printer uses; also handy in tests).
struct UnframedLine {
  std::optional<std::int64_t> line_number;  // from a leading "N<n>"
  std::optional<int> checksum;              // the decimal after the last '*'
  std::uint8_t computed_checksum = 0;       // XOR of every byte before the last '*'
  std::string command;                      // between "N<n> " and '*', trimmed ("G1 X5")
  bool has_checksum() const { return checksum.has_value(); }
  bool checksum_ok() const { return checksum && *checksum == computed_checksum; }
};

// Numbers and frames lines for the wire. Pure: no I/O, no clock. The only state is the next
// line number. Framed lines are returned without the newline; the caller appends '\n'.
//
// Numbering follows Marlin: after "N<k> M110 N<k>" the firmware's last line number is k, so the
// next line must be N<k+1>. reset() therefore frames "N0 M110 N0" and the next command is N1.
class LineProtocol {
 public:
  // Marlin's MAX_CMD_SIZE: its line buffer holds MAX_CMD_SIZE - 1 characters (the newline is
  // not stored, the terminating NUL is); further characters are silently dropped, so the
  // checksum would fail. A framed line fits when its text plus '\n' is <= max_line_bytes.
  static constexpr std::size_t kMarlinMaxCmdSize = 96;

  explicit LineProtocol(std::size_t max_line_bytes = kMarlinMaxCmdSize);

  // ---- pure helpers --------------------------------------------------------------------------

  // XOR of every byte (Marlin's checksum of the bytes before '*').
  static std::uint8_t checksum(std::string_view bytes);

  // Removes a ';' comment, '\r'/'\n', and leading/trailing spaces and tabs.
  static std::string strip(std::string_view raw);

  // Classifies one raw source line (see LineKind). Host lines are recognised after stripping.
  static PreparedLine prepare(std::string_view raw);

  // True when the stripped line starts with '@'.
  static bool is_host_line(std::string_view raw);

  // "N<n> <cmd>*<xor>" (no newline). `cmd` must already be stripped.
  static std::string frame(std::int64_t n, std::string_view cmd);

  // Bytes the framed line takes on the wire, including the trailing '\n'.
  static std::size_t framed_bytes(std::int64_t n, std::string_view cmd);

  // Parses a received line (without its newline) as Marlin does: optional leading spaces,
  // "N<n>" only at the start, checksum after the LAST '*'.
  static UnframedLine unframe(std::string_view line);

  // True for an M110 command ("M110", "M110 N5"); its N parameter in `param_n` if present.
  static bool is_m110(std::string_view cmd, std::optional<std::int64_t>* param_n = nullptr);

  // ---- limits ---------------------------------------------------------------------------------

  std::size_t max_line_bytes() const { return max_line_bytes_; }
  bool fits(std::int64_t n, std::string_view cmd) const;

  // Throws LineTooLongError naming `source_line` when `cmd` framed with number `n` does not fit.
  // Callers that check a whole file before streaming pass the number the line will get (or an
  // upper bound on the line numbers, which only ever makes the check stricter).
  void check_fits(std::int64_t n, std::string_view cmd, std::size_t source_line) const;

  // ---- numbering ------------------------------------------------------------------------------

  // The number the next framed command gets.
  std::int64_t next_line_number() const { return next_; }
  // The number of the last framed command (next_line_number() - 1).
  std::int64_t last_line_number() const { return next_ - 1; }

  // Frames `cmd` with the next number and advances. An M110 with an N parameter (e.g. "M110 N7")
  // is framed with that number ("N7 M110 N7*..") and sets the next number to N+1, as in Marlin.
  // Throws LineTooLongError (source line 0) if it does not fit; check files beforehand.
  std::string frame_next(std::string_view cmd);

  // "N<n> M110 N<n>*<xor>": the line that resets the firmware's numbering; next number n+1.
  std::string reset(std::int64_t n = 0);

 private:
  std::size_t max_line_bytes_;
  std::int64_t next_ = 1;  // Marlin boots with last_N = 0, so N1 is accepted without M110
};

}  // namespace zipfab::printer

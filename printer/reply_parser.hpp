// ReplyParser: classifies each line a Marlin-like firmware sends into a PrinterReply.
#pragma once

#include <optional>
#include <string_view>

#include "printer/printer_reply.hpp"

namespace zipfab::printer {

// Stateless: every line is classified on its own. Sequences (an Error: line followed by
// "Resend: n" and "ok") are for the streamer to interpret. Accepts "\r\n", "\n" or no line end.
//
// Order of recognition (first match wins): ok, Resend/rs, Error:, //action:, start, wait,
// echo:busy:, echo:, Cap:, FIRMWARE_NAME:, temperature report, M114 position, unknown.
class ReplyParser {
 public:
  static PrinterReply parse(std::string_view line);

  // Parses a temperature report body (" T:210.00 /210.00 B:60.00 /60.00 @:127 B@:0 W:?").
  // std::nullopt when it does not start with a heater reading.
  static std::optional<Temperatures> parse_temperatures(std::string_view text);

  // Parses "X:10.00 Y:20.00 Z:0.30 E:1.23 Count X:..."; std::nullopt if X, Y, Z or E is missing.
  static std::optional<Position> parse_position(std::string_view text);
};

}  // namespace zipfab::printer

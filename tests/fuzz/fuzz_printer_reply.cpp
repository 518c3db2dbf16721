// Fuzz target: the lines a printer sends (USB serial bytes are untrusted), classified by
// ReplyParser, and the temperature and position parsers on their own.
#include <cstddef>
#include <cstdint>

#include "printer/reply_parser.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using zipfab::printer::ReplyParser;
  for (const auto& line : zipfab::fuzz::lines_of(zipfab::fuzz::as_text(data, size))) {
    // Each is total: a classification for any bytes, never an exception.
    (void)ReplyParser::parse(line);
    (void)ReplyParser::parse_temperatures(line);
    (void)ReplyParser::parse_position(line);
  }
  return 0;
}

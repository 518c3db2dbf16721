#include "printer/embed_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <optional>
#include <stdexcept>

#include "core/input_error.hpp"
#include "printer/gcode_text.hpp"

namespace zipfab::printer::embed {

namespace {

// Where the number of `letter`'s word is in a move line: [begin, end) into the line.
struct Span {
  std::size_t begin = 0, end = 0;
};

std::optional<Span> number_span(const std::string& line, char letter) {
  // Bounded as GcodeReader reads the line: the comment, then the last '*' before it.
  std::size_t end = std::min(line.find(';'), line.size());
  if (const auto star = line.rfind('*', end); star != std::string::npos && star < end) end = star;
  std::size_t i = 0;
  auto skip_spaces = [&] {
    while (i < end && is_space(line[i])) ++i;
  };
  skip_spaces();
  if (i + 1 < end && upper(line[i]) == 'N' && (is_digit(line[i + 1]) || line[i + 1] == '-')) {
    while (i < end && !is_space(line[i])) ++i;  // "N12 "
    skip_spaces();
  }
  if (i < end) ++i;  // the command word: "G1", "G01"
  while (i < end && (is_digit(line[i]) || line[i] == '.')) ++i;
  for (; i < end; ++i) {
    if (upper(line[i]) != letter) continue;
    std::size_t j = i + 1;
    while (j < end && (is_digit(line[j]) || line[j] == '.' || line[j] == '-' || line[j] == '+'))
      ++j;
    if (j > i + 1) return Span{i + 1, j};
    // A bare flag ("G1 X5 E"), which the reader takes as 0: the number goes right after it.
    if (j == end || is_space(line[j])) return Span{j, j};
  }
  return std::nullopt;
}

// "N12 G1 X5*71": the checksum is the XOR of every byte before '*'.
void fix_checksum(std::string& line) {
  const auto semicolon = line.find(';');
  const auto star = line.rfind('*', semicolon);
  const auto first = line.find_first_not_of(" \t");
  if (star == std::string::npos || first == std::string::npos || upper(line[first]) != 'N') return;
  if (semicolon < star) return;
  unsigned checksum = 0;
  for (std::size_t i = 0; i < star; ++i) checksum ^= static_cast<unsigned char>(line[i]);
  std::size_t end = star + 1;
  while (end < line.size() && is_digit(line[end])) ++end;
  line.replace(star + 1, end - star - 1, std::to_string(checksum));
}

}  // namespace

bool parse_int(std::string_view text, int& value) {
  text = trim(text);
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end != text.data();
}

bool parse_real(std::string_view text, double& value) {
  text = trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  auto [end, error] =
      std::from_chars(text.data(), text.data() + text.size(), value, std::chars_format::fixed);
  return error == std::errc() && end != text.data();
}

bool is_move_command(std::string_view name) {
  return name == "G0" || name == "G1" || name == "G2" || name == "G3";
}

bool is_pause_command(std::string_view name) {
  return name == "M0" || name == "M1" || name == "M25" || name == "M125" || name == "M226" ||
         name == "M600" || name == "M601" || name == "PAUSE";
}

std::string xyz_text(double mm) {
  std::string text;
  append_xyz(text, mm);
  return text;
}

std::string e_steps_text(std::int64_t steps) {
  std::string text;
  append_fixed(text, steps, GcodeFormat::e_decimals);
  return text;
}

std::string percent_text(double flow) {
  std::string text;
  append_number(text, flow * 100, 1);
  return text + " %";
}

void replace_number(std::string& line, char letter, const std::string& text) {
  const auto span = number_span(line, letter);
  if (!span)
    throw std::logic_error("mesh embedder: no " + std::string(1, letter) + " word in \"" + line +
                           "\"");
  line.replace(span->begin, span->end - span->begin, text);
  fix_checksum(line);
}

std::string same_ending(const std::string& original, std::string replacement) {
  if (!original.empty() && original.back() == '\r') replacement += '\r';
  return replacement;
}

void check_text(const std::string& line, std::size_t number) {
  for (unsigned char c : line)
    if (c == 0 || (c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f)
      throw InputError(fmt::format("line {}: not G-code text (binary data)", number));
}

}  // namespace zipfab::printer::embed

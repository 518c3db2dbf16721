#include "printer/gcode_format.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace zipfab::printer {

namespace {

constexpr std::int64_t powers[] = {1,      10,      100,      1000,      10000,
                                   100000, 1000000, 10000000, 100000000, 1000000000};

void append_unsigned(std::string& out, std::uint64_t value) {
  char digits[24];
  auto result = std::to_chars(digits, digits + sizeof digits, value);
  out.append(digits, result.ptr);
}

void append_fraction(std::string& out, std::uint64_t fraction, int decimals, bool trim) {
  char digits[16];
  for (int i = decimals - 1; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + fraction % 10);
    fraction /= 10;
  }
  int length = decimals;
  if (trim)
    while (length > 0 && digits[length - 1] == '0') --length;
  if (length == 0) return;
  out.push_back('.');
  out.append(digits, static_cast<std::size_t>(length));
}

void append_scaled(std::string& out, std::int64_t scaled, int decimals, bool trim) {
  if (decimals < 0 || decimals > 9) throw std::invalid_argument("G-code precision out of range");
  if (scaled < 0) out.push_back('-');
  // Magnitude as unsigned so INT64_MIN cannot overflow.
  const std::uint64_t magnitude =
      scaled < 0 ? 0 - static_cast<std::uint64_t>(scaled) : static_cast<std::uint64_t>(scaled);
  const auto power = static_cast<std::uint64_t>(powers[decimals]);
  append_unsigned(out, magnitude / power);
  if (decimals > 0) append_fraction(out, magnitude % power, decimals, trim);
}

}  // namespace

std::int64_t pow10_int(int decimals) {
  if (decimals < 0 || decimals > 9) throw std::invalid_argument("G-code precision out of range");
  return powers[decimals];
}

std::int64_t to_scaled(double value, int decimals) {
  const double scaled = value * static_cast<double>(pow10_int(decimals));
  // 1e15 steps is far beyond any machine; it keeps llround well inside int64.
  if (!std::isfinite(scaled) || std::fabs(scaled) > 1e15)
    throw std::invalid_argument("G-code number is not finite or too large");
  return std::llround(scaled);
}

void append_fixed(std::string& out, std::int64_t scaled, int decimals) {
  append_scaled(out, scaled, decimals, true);
}

void append_fixed_untrimmed(std::string& out, std::int64_t scaled, int decimals) {
  append_scaled(out, scaled, decimals, false);
}

void append_integer(std::string& out, std::int64_t value) {
  if (value < 0) out.push_back('-');
  append_unsigned(
      out, value < 0 ? 0 - static_cast<std::uint64_t>(value) : static_cast<std::uint64_t>(value));
}

std::string format_xyz(double mm) {
  std::string out;
  append_xyz(out, mm);
  return out;
}

std::string format_e(double mm) {
  std::string out;
  append_e(out, mm);
  return out;
}

}  // namespace zipfab::printer

// GcodeFormat: the only number formatting of G-code: fixed precisions, no locale, trailing zeros
// trimmed.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace zipfab::printer {

// Precisions of every number zipfab writes into G-code (docs/gcode.md):
//   X Y Z (and ;Z: comments, I J)   3 decimals, mm
//   E                              5 decimals, mm of filament
//   F                              integer, mm/min
//   S of temperatures (M104 ...)   integer, °C
//   S of the fan (M106)            integer 0..255
// A value is rounded to the nearest step (ties away from zero) and written with its trailing
// zeros and a bare decimal point trimmed: 12.5 -> "12.5", 3.000 -> "3", 0.0004 -> "0" (never
// "-0"), -0.25 -> "-0.25". Digits come from std::to_chars: no locale, no iostream.
// Shorter lines matter: at 115200 baud every byte is ~87 µs of link time.
struct GcodeFormat {
  static constexpr int xyz_decimals = 3;
  static constexpr int e_decimals = 5;
  static constexpr std::int64_t xyz_scale = 1000;  // steps per mm for X Y Z
  static constexpr std::int64_t e_scale = 100000;  // steps per mm for E
};

// 10^decimals for decimals 0..9.
std::int64_t pow10_int(int decimals);

// value * 10^decimals rounded to the nearest integer (ties away from zero). Throws
// std::invalid_argument for NaN, infinity or a value too large for G-code.
std::int64_t to_scaled(double value, int decimals);

// Appends scaled / 10^decimals, trailing zeros trimmed.
void append_fixed(std::string& out, std::int64_t scaled, int decimals);
// Appends scaled / 10^decimals with exactly `decimals` digits after the point (no trimming),
// for host marker lines whose format is fixed ("z=0.900").
void append_fixed_untrimmed(std::string& out, std::int64_t scaled, int decimals);
void append_integer(std::string& out, std::int64_t value);

inline void append_number(std::string& out, double value, int decimals) {
  append_fixed(out, to_scaled(value, decimals), decimals);
}
inline void append_xyz(std::string& out, double mm) {
  append_number(out, mm, GcodeFormat::xyz_decimals);
}
inline void append_e(std::string& out, double mm) {
  append_number(out, mm, GcodeFormat::e_decimals);
}
// Feed rate: speed in mm/s written as integer mm/min.
inline void append_feed(std::string& out, double speed_mm_s) {
  append_integer(out, to_scaled(speed_mm_s * 60.0, 0));
}
inline void append_temperature(std::string& out, double celsius) {
  append_integer(out, to_scaled(celsius, 0));
}

// Convenience for tests and messages.
std::string format_xyz(double mm);
std::string format_e(double mm);

}  // namespace zipfab::printer

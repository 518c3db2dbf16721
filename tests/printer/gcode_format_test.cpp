#include <gtest/gtest.h>

#include <clocale>
#include <stdexcept>

#include "printer/gcode_format.hpp"

namespace zipfab::printer {
namespace {

std::string number(double value, int decimals) {
  std::string out;
  append_number(out, value, decimals);
  return out;
}

TEST(GcodeFormat, CoordinatesHaveThreeDecimalsTrimmed) {
  EXPECT_EQ(format_xyz(12.5), "12.5");
  EXPECT_EQ(format_xyz(3.0), "3");
  EXPECT_EQ(format_xyz(0.3), "0.3");
  EXPECT_EQ(format_xyz(100.123456), "100.123");
  EXPECT_EQ(format_xyz(100.1236), "100.124");  // nearest step
  EXPECT_EQ(format_xyz(-0.25), "-0.25");
  EXPECT_EQ(format_xyz(0.0004), "0");
  EXPECT_EQ(format_xyz(-0.0004), "0");  // never "-0"
  EXPECT_EQ(format_xyz(-0.0006), "-0.001");
  EXPECT_EQ(format_xyz(199.9999), "200");
  EXPECT_EQ(format_xyz(0.05), "0.05");
}

TEST(GcodeFormat, ExtrusionHasFiveDecimals) {
  EXPECT_EQ(format_e(0.4989020256921454), "0.4989");
  EXPECT_EQ(format_e(0.29934121), "0.29934");
  EXPECT_EQ(format_e(1234.567891), "1234.56789");
  EXPECT_EQ(format_e(-1.0), "-1");
  EXPECT_EQ(format_e(0.000004), "0");
  EXPECT_EQ(format_e(0.000005), "0.00001");
}

TEST(GcodeFormat, FeedAndTemperatureAreIntegers) {
  std::string out;
  append_feed(out, 25);  // mm/s -> mm/min
  out += ' ';
  append_feed(out, 33.3333);
  out += ' ';
  append_temperature(out, 209.6);
  out += ' ';
  append_temperature(out, 0);
  EXPECT_EQ(out, "1500 2000 210 0");
}

TEST(GcodeFormat, FixedScaledValues) {
  std::string out;
  append_fixed(out, 12300, 3);
  out += ' ';
  append_fixed(out, -5, 3);
  out += ' ';
  append_fixed(out, 0, 5);
  out += ' ';
  append_fixed_untrimmed(out, 900, 3);
  out += ' ';
  append_fixed_untrimmed(out, 12000, 3);
  out += ' ';
  append_integer(out, -42);
  EXPECT_EQ(out, "12.3 -0.005 0 0.900 12.000 -42");
}

TEST(GcodeFormat, RejectsNonFiniteNumbers) {
  EXPECT_THROW(format_xyz(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(format_e(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(format_xyz(1e20), std::invalid_argument);
}

TEST(GcodeFormat, IgnoresTheLocale) {
  // A locale with a decimal comma must not change G-code. Not every machine has de_DE; the C
  // library's "C" fallback then makes the test a plain repeat, which is still correct.
  const char* previous = std::setlocale(LC_ALL, nullptr);
  std::string saved = previous ? previous : "C";
  std::setlocale(LC_ALL, "de_DE.UTF-8");
  EXPECT_EQ(number(1.5, 3), "1.5");
  EXPECT_EQ(number(1234.5, 5), "1234.5");
  std::setlocale(LC_ALL, saved.c_str());
}

}  // namespace
}  // namespace zipfab::printer

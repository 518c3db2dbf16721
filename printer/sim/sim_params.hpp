// SimParams: a command's parameters as Marlin's parser reads them (GCodeParser): a letter and
// the number after it, loosely. This is the simulated firmware's own reading, deliberately not
// the host's GcodeReader: a firmware takes "X5Q" as X5 and ignores what it does not know, where
// the host refuses a malformed move.
#pragma once

#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

namespace zipfab::printer::sim {

// has(k) is Marlin's seenval (a number was given); seen(k) also counts a bare letter ("G28 X").
struct SimParams {
  std::array<std::optional<double>, 26> value{};
  std::array<bool, 26> present{};

  static SimParams parse(std::string_view args) {
    SimParams p;
    std::size_t i = 0;
    while (i < args.size()) {
      const unsigned char ch = static_cast<unsigned char>(args[i]);
      if (!std::isalpha(ch)) {
        ++i;
        continue;
      }
      const int k = std::toupper(ch) - 'A';
      std::size_t j = i + 1;
      while (j < args.size() && !std::isalpha(static_cast<unsigned char>(args[j])) &&
             args[j] != ' ')
        ++j;
      const std::string number(args.substr(i + 1, j - i - 1));
      char* end = nullptr;
      const double v = std::strtod(number.c_str(), &end);
      p.present[k] = true;
      if (!number.empty() && end == number.c_str() + number.size()) p.value[k] = v;
      i = j;
    }
    return p;
  }
  bool has(char k) const { return value[k - 'A'].has_value(); }
  bool seen(char k) const { return present[k - 'A']; }
  double get(char k, double fallback = 0) const { return value[k - 'A'].value_or(fallback); }
};

// The arguments after the command word ("G1 X5 Y3" -> "X5 Y3").
inline std::string_view args_of(std::string_view cmd) {
  std::size_t i = 1;
  while (i < cmd.size() && (std::isdigit(static_cast<unsigned char>(cmd[i])) || cmd[i] == '.')) ++i;
  cmd.remove_prefix(i);
  while (!cmd.empty() && cmd.front() == ' ') cmd.remove_prefix(1);
  return cmd;
}

// A number as Marlin prints positions and temperatures ("%.2f").
inline std::string fixed2(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// Marlin's busy text while a command works (Marlin/src/core/language.h).
inline constexpr const char* kBusyProcessing = "busy: processing";

}  // namespace zipfab::printer::sim

#include "printer/reply_parser.hpp"

#include <cctype>
#include <charconv>
#include <string>
#include <vector>

#include "printer/gcode_text.hpp"

namespace zipfab::printer {

namespace {

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

bool starts_with_nocase(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) !=
        std::tolower(static_cast<unsigned char>(prefix[i])))
      return false;
  return true;
}

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    std::size_t j = i;
    while (j < s.size() && !is_space(s[j])) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

template <typename T>
std::optional<T> to_number(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  T value{};
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return value;
}

// Leading integer like strtol, ignoring what follows ("12, foo" -> 12).
std::optional<std::int64_t> leading_int(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  std::int64_t value = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr == s.data()) return std::nullopt;
  return value;
}

bool is_heater_name(std::string_view name) {
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name.front()))) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) return false;
  return true;
}

// The letters a temperature report may start with: hotend, bed, chamber.
bool is_report_start(std::string_view name) {
  if (name.empty() || (name[0] != 'T' && name[0] != 'B' && name[0] != 'C')) return false;
  for (std::size_t i = 1; i < name.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return false;
  return true;
}

ErrorKind classify_error(std::string_view text) {
  if (starts_with_nocase(text, "checksum mismatch")) return ErrorKind::checksum_mismatch;
  if (starts_with_nocase(text, "Line Number is not Last Line Number+1"))
    return ErrorKind::line_number;
  if (starts_with_nocase(text, "No Checksum with line number")) return ErrorKind::no_checksum;
  if (starts_with_nocase(text, "No Line Number with checksum")) return ErrorKind::no_line_number;
  if (starts_with_nocase(text, "Printer halted")) return ErrorKind::halted;
  if (starts_with_nocase(text, "Printer stopped due to errors")) return ErrorKind::stopped;
  if (starts_with_nocase(text, "Thermal Runaway")) return ErrorKind::thermal_runaway;
  if (starts_with_nocase(text, "Heating failed")) return ErrorKind::heating_failed;
  if (starts_with_nocase(text, "Thermal Malfunction")) return ErrorKind::thermal_malfunction;
  if (text.find("MINTEMP") != std::string_view::npos) return ErrorKind::mintemp;
  if (text.find("MAXTEMP") != std::string_view::npos) return ErrorKind::maxtemp;
  return ErrorKind::other;
}

ActionKind classify_action(std::string_view word) {
  static const std::pair<std::string_view, ActionKind> kinds[] = {
      {"pause", ActionKind::pause},
      {"resume", ActionKind::resume},
      {"cancel", ActionKind::cancel},
      {"paused", ActionKind::paused},
      {"resumed", ActionKind::resumed},
      {"start", ActionKind::start},
      {"disconnect", ActionKind::disconnect},
      {"notification", ActionKind::notification},
      {"prompt_begin", ActionKind::prompt_begin},
      {"prompt_choice", ActionKind::prompt_choice},
      {"prompt_button", ActionKind::prompt_choice},
      {"prompt_show", ActionKind::prompt_show},
      {"prompt_end", ActionKind::prompt_end},
  };
  for (const auto& [name, kind] : kinds)
    if (word == name) return kind;
  return ActionKind::other;
}

// "FIRMWARE_NAME:Marlin 2.1.2 (...) SOURCE_CODE_URL:... EXTRUDER_COUNT:1": a key is
// [A-Z][A-Z0-9_]* followed by ':' at the start or after a space.
std::map<std::string, std::string> parse_firmware_fields(std::string_view text) {
  struct Key {
    std::size_t begin, colon;
  };
  std::vector<Key> keys;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i > 0 && text[i - 1] != ' ') continue;
    if (!std::isupper(static_cast<unsigned char>(text[i]))) continue;
    std::size_t j = i;
    while (j < text.size() && (std::isupper(static_cast<unsigned char>(text[j])) ||
                               std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '_'))
      ++j;
    if (j < text.size() && text[j] == ':') keys.push_back({i, j});
  }
  std::map<std::string, std::string> fields;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::size_t value_begin = keys[k].colon + 1;
    const std::size_t value_end = k + 1 < keys.size() ? keys[k + 1].begin : text.size();
    fields[std::string(text.substr(keys[k].begin, keys[k].colon - keys[k].begin))] =
        std::string(trim(text.substr(value_begin, value_end - value_begin)));
  }
  return fields;
}

}  // namespace

// ---- Temperatures / PrinterReply helpers --------------------------------------------------------

const HeaterReading* Temperatures::find(const std::string& name) const {
  for (const auto& h : heaters)
    if (h.name == name) return &h;
  return nullptr;
}

const HeaterReading* Temperatures::hotend(int index) const {
  if (index < 0) {
    if (const auto* h = find("T")) return h;
    return find("T0");
  }
  if (const auto* h = find("T" + std::to_string(index))) return h;
  return index == 0 ? find("T") : nullptr;
}

const HeaterReading* Temperatures::bed() const {
  return find("B");
}

bool PrinterReply::is_fatal_error() const {
  if (kind != ReplyKind::error) return false;
  switch (error) {
    case ErrorKind::halted:
    case ErrorKind::stopped:
    case ErrorKind::thermal_runaway:
    case ErrorKind::heating_failed:
    case ErrorKind::thermal_malfunction:
    case ErrorKind::mintemp:
    case ErrorKind::maxtemp:
      return true;
    default:
      return false;
  }
}

bool PrinterReply::is_protocol_error() const {
  if (kind != ReplyKind::error) return false;
  switch (error) {
    case ErrorKind::checksum_mismatch:
    case ErrorKind::line_number:
    case ErrorKind::no_checksum:
    case ErrorKind::no_line_number:
      return true;
    default:
      return false;
  }
}

// ---- ReplyParser
// ---------------------------------------------------------------------------------

std::optional<Temperatures> ReplyParser::parse_temperatures(std::string_view text) {
  const auto tokens = split_ws(text);
  Temperatures temps;
  bool first = true;
  HeaterReading* last = nullptr;  // the reading a following "/target" belongs to
  for (std::string_view token : tokens) {
    if (token.front() == '/') {
      if (last) {
        if (auto v = to_number<double>(token.substr(1))) last->target_c = *v;
      }
      last = nullptr;
      continue;
    }
    const auto colon = token.find(':');
    if (colon == std::string_view::npos || colon == 0) {
      if (first) return std::nullopt;
      last = nullptr;
      continue;
    }
    const std::string_view name = token.substr(0, colon);
    std::string_view value = token.substr(colon + 1);
    last = nullptr;
    if (name.find('@') != std::string_view::npos) {  // "@:127", "B@:0", "@0:127"
      if (first) return std::nullopt;
      if (auto v = leading_int(value)) temps.power[std::string(name)] = static_cast<int>(*v);
      continue;
    }
    if (name == "W") {  // residency countdown, "?" before the window is reached
      if (first) return std::nullopt;
      if (auto v = to_number<int>(value)) temps.wait_s = *v;
      continue;
    }
    if (first && !is_report_start(name)) return std::nullopt;
    if (!is_heater_name(name)) {
      if (first) return std::nullopt;
      continue;
    }
    std::optional<double> target;
    if (const auto slash = value.find('/'); slash != std::string_view::npos) {
      target = to_number<double>(value.substr(slash + 1));
      value = value.substr(0, slash);
    }
    const auto current = to_number<double>(value);
    if (!current) {
      if (first) return std::nullopt;
      continue;
    }
    temps.heaters.push_back({std::string(name), *current, target});
    if (!target) last = &temps.heaters.back();
    first = false;
  }
  if (temps.heaters.empty()) return std::nullopt;
  return temps;
}

std::optional<Position> ReplyParser::parse_position(std::string_view text) {
  Position pos;
  bool seen[4] = {false, false, false, false};
  for (std::string_view token : split_ws(text)) {
    if (token == "Count") break;
    if (token.size() < 3 || token[1] != ':') return std::nullopt;
    const auto v = to_number<double>(token.substr(2));
    if (!v) return std::nullopt;
    switch (token[0]) {
      case 'X':
        pos.x = *v;
        seen[0] = true;
        break;
      case 'Y':
        pos.y = *v;
        seen[1] = true;
        break;
      case 'Z':
        pos.z = *v;
        seen[2] = true;
        break;
      case 'E':
        pos.e = *v;
        seen[3] = true;
        break;
      default:
        break;  // other axes (A, B, C, U...) are accepted and ignored
    }
  }
  if (!(seen[0] && seen[1] && seen[2] && seen[3])) return std::nullopt;
  return pos;
}

namespace {

// Each kind of reply from its trimmed text `t`, into `reply` (raw already set).

// ok, ok N12 P15 B3, ok T:...
void parse_ok(std::string_view t, PrinterReply& reply) {
  reply.kind = ReplyKind::ok;
  const std::string_view rest = trim(t.substr(2));
  for (std::string_view token : split_ws(rest)) {
    if (token.size() < 2) continue;
    const char key = token[0];
    if (key != 'N' && key != 'P' && key != 'B') continue;
    const auto v = to_number<std::int64_t>(token.substr(1));
    if (!v) continue;  // "B:60.0" is a temperature, not a buffer count
    if (key == 'N') reply.ok_line = *v;
    if (key == 'P') reply.planner_free = static_cast<int>(*v);
    if (key == 'B') reply.buffer_free = static_cast<int>(*v);
  }
  if (rest.find("T:") != std::string_view::npos || rest.find("B:") != std::string_view::npos)
    reply.temperatures = ReplyParser::parse_temperatures(rest);
}

// Resend: 13 / Resend:13 / rs 13 / rs N13
void parse_resend(std::string_view t, PrinterReply& reply) {
  std::string_view rest = trim(t.substr(starts_with_nocase(t, "resend") ? 6 : 2));
  if (!rest.empty() && rest.front() == ':') rest = trim(rest.substr(1));
  if (!rest.empty() && (rest.front() == 'N' || rest.front() == 'n')) {
    rest.remove_prefix(1);
    if (!rest.empty() && rest.front() == ':') rest.remove_prefix(1);
  }
  reply.kind = ReplyKind::resend;
  reply.line = leading_int(rest);
  reply.text = std::string(t);
}

void parse_error(std::string_view t, PrinterReply& reply) {
  reply.kind = ReplyKind::error;
  const std::string_view text = trim(t.substr(6));
  reply.text = std::string(text);
  reply.error = classify_error(text);
  if (const auto ll = text.find("Last Line:"); ll != std::string_view::npos)
    reply.line = leading_int(text.substr(ll + 10));
  if (const auto id = text.find("Heater_ID:"); id != std::string_view::npos)
    reply.heater_id = std::string(trim(text.substr(id + 10)));
}

void parse_action(std::string_view t, PrinterReply& reply) {
  reply.kind = ReplyKind::action;
  const std::string_view rest = trim(t.substr(9));
  const auto space = rest.find(' ');
  const std::string_view word = rest.substr(0, space);
  reply.action = classify_action(word);
  if (reply.action == ActionKind::other)
    reply.action_arg = std::string(rest);
  else if (space != std::string_view::npos)
    reply.action_arg = std::string(trim(rest.substr(space)));
  reply.text = std::string(rest);
}

// echo:..., and echo:busy: processing / paused for user / paused for input
void parse_echo(std::string_view t, PrinterReply& reply) {
  const std::string_view text = trim(t.substr(5));
  reply.text = std::string(text);
  if (!starts_with(text, "busy:")) {
    reply.kind = ReplyKind::echo;
    return;
  }
  reply.kind = ReplyKind::busy;
  const std::string_view what = trim(text.substr(5));
  if (what == "processing")
    reply.busy = BusyKind::processing;
  else if (what == "paused for user")
    reply.busy = BusyKind::paused_for_user;
  else if (what == "paused for input")
    reply.busy = BusyKind::paused_for_input;
  else
    reply.busy = BusyKind::other;
}

// Cap:NAME:0|1; false when it has no value.
bool parse_capability(std::string_view t, PrinterReply& reply) {
  const std::string_view rest = t.substr(4);
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos || colon == 0) return false;
  reply.kind = ReplyKind::capability;
  reply.capability = std::string(rest.substr(0, colon));
  reply.capability_enabled = trim(rest.substr(colon + 1)) == "1";
  return true;
}

}  // namespace

PrinterReply ReplyParser::parse(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  PrinterReply reply;
  reply.raw = std::string(line);
  const std::string_view t = trim(line);

  if (t == "ok" || (starts_with(t, "ok") && t.size() > 2 && is_space(t[2]))) {
    parse_ok(t, reply);
  } else if (starts_with_nocase(t, "resend") ||
             (starts_with(t, "rs") && (t.size() == 2 || t[2] == ' ' || t[2] == ':'))) {
    parse_resend(t, reply);
  } else if (starts_with(t, "Error:") || starts_with(t, "error:")) {
    parse_error(t, reply);
  } else if (starts_with(t, "//action:")) {
    parse_action(t, reply);
  } else if (t == "start") {
    reply.kind = ReplyKind::start;
  } else if (t == "wait") {
    reply.kind = ReplyKind::wait;
  } else if (starts_with(t, "echo:")) {
    parse_echo(t, reply);
  } else if (starts_with(t, "Cap:") && parse_capability(t, reply)) {
    // Cap:NAME:1 (one without a value reads on as anything else)
  } else if (starts_with(t, "FIRMWARE_NAME:")) {
    reply.kind = ReplyKind::firmware_info;
    reply.firmware = parse_firmware_fields(t);
  } else if (auto temps = parse_temperatures(t)) {
    reply.kind = ReplyKind::temperature;
    reply.temperatures = std::move(temps);
  } else if (auto pos = parse_position(t)) {
    reply.kind = ReplyKind::position;
    reply.position = pos;
  } else {
    reply.kind = ReplyKind::unknown;
    reply.text = std::string(t);
  }
  return reply;
}

}  // namespace zipfab::printer

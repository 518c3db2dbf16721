#include "printer/line_protocol.hpp"

#include <charconv>
#include <string>

#include "printer/gcode_text.hpp"

namespace zipfab::printer {

namespace {

// Like strtol: optional sign then digits; nullopt when there are no digits.
std::optional<std::int64_t> leading_integer(std::string_view s) {
  std::int64_t value = 0;
  const char* begin = s.data();
  const char* end = s.data() + s.size();
  if (begin != end && *begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin) return std::nullopt;
  return value;
}

}  // namespace

LineProtocol::LineProtocol(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}

std::uint8_t LineProtocol::checksum(std::string_view bytes) {
  std::uint8_t sum = 0;
  for (char c : bytes) sum ^= static_cast<std::uint8_t>(c);
  return sum;
}

std::string LineProtocol::strip(std::string_view raw) {
  const auto semicolon = raw.find(';');
  if (semicolon != std::string_view::npos) raw = raw.substr(0, semicolon);
  return std::string(trim(raw));
}

PreparedLine LineProtocol::prepare(std::string_view raw) {
  PreparedLine line;
  line.text = strip(raw);
  if (line.text.empty())
    line.kind = LineKind::empty;
  else if (line.text.front() == '@')
    line.kind = LineKind::host;
  else
    line.kind = LineKind::command;
  return line;
}

bool LineProtocol::is_host_line(std::string_view raw) {
  return prepare(raw).kind == LineKind::host;
}

std::string LineProtocol::frame(std::int64_t n, std::string_view cmd) {
  std::string line = "N" + std::to_string(n) + " ";
  line.append(cmd);
  const unsigned sum = checksum(line);
  line += '*';
  line += std::to_string(sum);
  return line;
}

std::size_t LineProtocol::framed_bytes(std::int64_t n, std::string_view cmd) {
  return frame(n, cmd).size() + 1;  // + '\n'
}

UnframedLine LineProtocol::unframe(std::string_view line) {
  UnframedLine out;
  while (!line.empty() && line.front() == ' ') line.remove_prefix(1);
  std::string_view body = line;
  const auto star = line.rfind('*');
  if (star != std::string_view::npos) {
    out.computed_checksum = checksum(line.substr(0, star));
    if (auto v = leading_integer(line.substr(star + 1)))
      out.checksum = static_cast<int>(*v);
    else
      out.checksum = 0;  // Marlin's strtol gives 0 for "*" without digits
    body = line.substr(0, star);
  }
  if (!body.empty() && body.front() == 'N') {
    std::size_t i = 1;
    if (i < body.size() && (body[i] == '-' || body[i] == '+')) ++i;
    while (i < body.size() && body[i] >= '0' && body[i] <= '9') ++i;
    out.line_number = leading_integer(body.substr(1, i - 1)).value_or(0);
    body.remove_prefix(i);
  }
  out.command = std::string(trim(body));
  return out;
}

bool LineProtocol::is_m110(std::string_view cmd, std::optional<std::int64_t>* param_n) {
  cmd = trim(cmd);
  if (cmd.size() < 4 || (cmd[0] != 'M' && cmd[0] != 'm') || cmd.substr(1, 3) != "110") return false;
  if (cmd.size() > 4 && cmd[4] >= '0' && cmd[4] <= '9') return false;  // M1100...
  if (param_n) {
    param_n->reset();
    const auto n = cmd.find_first_of("Nn", 4);
    if (n != std::string_view::npos) *param_n = leading_integer(cmd.substr(n + 1));
  }
  return true;
}

bool LineProtocol::fits(std::int64_t n, std::string_view cmd) const {
  return framed_bytes(n, cmd) <= max_line_bytes_;
}

void LineProtocol::check_fits(std::int64_t n, std::string_view cmd, std::size_t source_line) const {
  const std::size_t bytes = framed_bytes(n, cmd);
  if (bytes <= max_line_bytes_) return;
  std::string shown(cmd.substr(0, 40));
  if (cmd.size() > 40) shown += "...";
  throw LineTooLongError("line " + std::to_string(source_line) + ": \"" + shown + "\" is " +
                             std::to_string(bytes) + " bytes when sent as line N" +
                             std::to_string(n) + ", the firmware accepts at most " +
                             std::to_string(max_line_bytes_) + " (max_line_bytes, incl. newline)",
                         source_line, bytes);
}

std::string LineProtocol::frame_next(std::string_view cmd) {
  std::int64_t n = next_;
  std::optional<std::int64_t> param;
  if (is_m110(cmd, &param) && param) n = *param;
  check_fits(n, cmd, 0);
  next_ = n + 1;
  return frame(n, cmd);
}

std::string LineProtocol::reset(std::int64_t n) {
  const std::string cmd = "M110 N" + std::to_string(n);
  next_ = n + 1;
  return frame(n, cmd);
}

}  // namespace zipfab::printer

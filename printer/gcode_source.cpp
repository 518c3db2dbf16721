#include "printer/gcode_source.hpp"

#include <fmt/format.h>

#include <charconv>

#include "printer/gcode_reader.hpp"
#include "printer/host_pause_modes.hpp"
#include "printer/marlin_arc.hpp"

namespace zipfab::printer {

namespace {

// ";LAYER:12" -> 12, as the G-code writer (and Cura, PrusaSlicer with that option) marks layers.
std::optional<int> layer_marker(std::string_view raw) {
  auto start = raw.find_first_not_of(" \t");
  if (start == std::string_view::npos) return std::nullopt;
  raw.remove_prefix(start);
  constexpr std::string_view marker = ";LAYER:";
  if (!raw.starts_with(marker)) return std::nullopt;
  raw.remove_prefix(marker.size());
  int value = 0;
  auto [end, error] = std::from_chars(raw.data(), raw.data() + raw.size(), value);
  if (error != std::errc() || end == raw.data()) return std::nullopt;
  return value;
}

}  // namespace

HostCommand HostCommand::parse(std::string_view text, const std::string& where) {
  HostCommand command;
  auto trimmed = LineProtocol::strip(text);
  if (trimmed.empty() || trimmed.front() != '@') {
    throw InputError(fmt::format("{}: not a host command: '{}'", where, trimmed));
  }
  std::string_view rest(trimmed);
  rest.remove_prefix(1);
  bool first = true;
  while (!rest.empty()) {
    auto start = rest.find_first_not_of(" \t");
    if (start == std::string_view::npos) break;
    rest.remove_prefix(start);
    auto end = rest.find_first_of(" \t");
    std::string_view token = rest.substr(0, end);
    rest.remove_prefix(end == std::string_view::npos ? rest.size() : end);
    if (first) {
      command.name = token;
      first = false;
    } else if (auto equals = token.find('='); equals != std::string_view::npos) {
      command.arguments[std::string(token.substr(0, equals))] = token.substr(equals + 1);
    } else if (command.word.empty()) {
      command.word = token;
    } else {
      throw InputError(fmt::format("{}: unexpected word '{}' in '{}'", where, token, trimmed));
    }
  }
  if (command.name != "pause") {
    throw InputError(
        fmt::format("{}: unknown host command '@{}' (known: @pause)", where, command.name));
  }
  if (!command.word.empty() && command.word != "mesh" && command.word != "operator") {
    throw InputError(fmt::format("{}: unknown pause kind '{}' in '{}' (known: mesh, operator)",
                                 where, command.word, trimmed));
  }
  return command;
}

namespace {

// An arc the firmware (or the streamer, for a firmware without arcs) could not run: no centre, a
// number out of range, more segments than Marlin counts. Its start must be known to check the
// length; where it is not (right after G28), what can be checked without it is.
void check_arc(const std::string& text, const MotionModes& modes, const std::string& where) {
  const std::string name = GcodeCommand::parse(text).name;
  if (name != "G2" && name != "G3") return;
  MotionModes known = modes;
  std::string origin = "G92";  // an axis not known yet counts from 0
  if (!modes.x()) origin += " X0";
  if (!modes.y()) origin += " Y0";
  if (!modes.z()) origin += " Z0";
  if (!modes.e()) origin += " E0";
  if (origin.size() > 3) known.note_command(origin);
  std::string error;
  if (!MarlinArc::from_command(text, known, error)) throw InputError(where + ": " + error);
}

}  // namespace

GcodeSource::GcodeSource(const std::filesystem::path& path) : path_(path) {
  in_.open(path, std::ios::binary);
  if (!in_) throw InputError(fmt::format("{}: cannot open the G-code file", path.string()));
  std::error_code error;
  size_ = std::filesystem::file_size(path, error);
  if (error) size_ = 0;
}

std::optional<SourceCommand> GcodeSource::next() {
  while (std::getline(in_, raw_)) {
    ++line_;
    offset_ += raw_.size() + (in_.eof() ? 0 : 1);
    if (auto layer = layer_marker(raw_)) {
      layer_ = *layer;
      continue;
    }
    PreparedLine prepared = LineProtocol::prepare(raw_);
    if (prepared.kind == LineKind::empty) continue;
    SourceCommand command;
    command.file_line = line_;
    command.layer = layer_;
    command.kind = prepared.kind;
    command.text = std::move(prepared.text);
    command.end_offset = offset_;
    return command;
  }
  return std::nullopt;
}

GcodeScan GcodeSource::scan(const std::filesystem::path& path, const LineProtocol& protocol,
                            std::int64_t number_bound) {
  GcodeSource source(path);
  GcodeScan scan;
  scan.bytes = source.size_bytes();
  MotionModes modes;  // where each arc starts, to check it before anything is sent
  while (auto command = source.next()) {
    std::string where = fmt::format("{}:{}", path.string(), command->file_line);
    if (command->kind == LineKind::host) {
      ++scan.host_commands;
      if (HostCommand::parse(command->text, where).word == "mesh") ++scan.mesh_pauses;
    } else {
      ++scan.commands;
      auto n = static_cast<std::int64_t>(scan.commands) + number_bound;
      if (!protocol.fits(n, command->text)) {
        auto bytes = LineProtocol::framed_bytes(n, command->text);
        throw LineTooLongError(
            fmt::format("{}: line too long for the printer: {} bytes framed, the firmware "
                        "accepts {} (max_line_bytes): '{}'",
                        where, bytes, protocol.max_line_bytes(), command->text),
            command->file_line, bytes);
      }
      check_arc(command->text, modes, where);
      modes.note_command(command->text);
    }
    if (command->layer + 1 > scan.layers) scan.layers = command->layer + 1;
  }
  scan.file_lines = source.line_;
  return scan;
}

}  // namespace zipfab::printer

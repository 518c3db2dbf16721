#include "printer/gcode_reader.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

#include "printer/gcode_text.hpp"

namespace zipfab::printer {

namespace {

constexpr double e_epsilon = 1e-9;
constexpr double xy_epsilon = 1e-9;

// Parses a G-code number (no exponent: "E" is an axis) at the start of text; returns the
// characters used, 0 if there is no number.
std::size_t parse_number(std::string_view text, double& value) {
  std::size_t skip = 0;
  if (!text.empty() && text.front() == '+') skip = 1;
  const char* first = text.data() + skip;
  auto result = std::from_chars(first, text.data() + text.size(), value, std::chars_format::fixed);
  if (result.ec != std::errc()) return 0;
  return static_cast<std::size_t>(result.ptr - text.data());
}

bool parse_int(std::string_view text, int& value) {
  text = trim(text);
  auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  return result.ec == std::errc();
}

bool parse_real(std::string_view text, double& value) {
  text = trim(text);
  return !text.empty() && parse_number(text, value) > 0;
}

bool starts_with(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

// Commands whose text after the name is a message or file name, not parameters.
bool takes_text(std::string_view name) {
  return name == "M0" || name == "M1" || name == "M23" || name == "M28" || name == "M30" ||
         name == "M32" || name == "M117" || name == "M118" || name == "M291";
}

bool is_strict(std::string_view name) {
  return name == "G0" || name == "G1" || name == "G2" || name == "G3" || name == "G92";
}

// The command part of a line: the comment (after ';', returned in `comment`), a line number
// ("N12 ") and a checksum ("*71") dropped, trimmed.
std::string_view command_text(std::string_view line, std::string_view* comment) {
  std::string_view code = trim(line);
  if (auto semicolon = code.find(';'); semicolon != std::string_view::npos) {
    if (comment != nullptr) *comment = trim(code.substr(semicolon + 1));
    code = code.substr(0, semicolon);
  }
  code = trim(code);
  if (code.empty()) return code;
  // "N<n> ... *<checksum>" as a host sends it.
  if (upper(code.front()) == 'N' && code.size() > 1 && (is_digit(code[1]) || code[1] == '-')) {
    std::size_t i = 1;
    while (i < code.size() && !is_space(code[i])) ++i;
    code = trim(code.substr(i));
  }
  if (auto star = code.rfind('*'); star != std::string_view::npos)
    code = trim(code.substr(0, star));
  return code;
}

// The name and parameters of a command's text into `out`; false when a move has a malformed
// number (what could be read is kept).
bool parse_fields(std::string_view text, GcodeCommand& out) {
  std::size_t i = 0;
  const char letter = upper(text[0]);
  const bool word_command =
      (letter == 'G' || letter == 'M' || letter == 'T') && text.size() > 1 && is_digit(text[1]);
  if (!word_command) {
    // Klipper-style extended command: NAME [KEY=VALUE ...]; the parameters stay text.
    while (i < text.size() && !is_space(text[i])) out.name += upper(text[i++]);
    out.rest = trim(text.substr(i));
    return true;
  }
  out.name += letter;
  i = 1;
  while (i + 1 < text.size() && text[i] == '0' && is_digit(text[i + 1])) ++i;  // G01 -> G1
  while (i < text.size() && is_digit(text[i])) out.name += text[i++];
  if (i + 1 < text.size() && text[i] == '.' && is_digit(text[i + 1])) {
    out.name += text[i++];
    while (i < text.size() && is_digit(text[i])) out.name += text[i++];
  }
  const std::string_view params = trim(text.substr(i));
  out.rest = params;
  if (takes_text(out.name)) return true;
  const bool strict = is_strict(out.name);
  bool ok = true;
  std::size_t p = 0;
  while (p < params.size()) {
    if (is_space(params[p])) {
      ++p;
      continue;
    }
    const char c = params[p];
    double value = 0;
    std::size_t used = is_alpha(c) ? parse_number(params.substr(p + 1), value) : 0;
    if (used > 0) {
      out.set(upper(c), value);
      p += 1 + used;
      continue;
    }
    if (strict && is_alpha(c) && p + 1 < params.size() && !is_space(params[p + 1])) ok = false;
    // A flag without value ("G28 X") or text: skip the word, keep the flag.
    if (is_alpha(c) && (p + 1 >= params.size() || is_space(params[p + 1]))) out.set_flag(upper(c));
    while (p < params.size() && !is_space(params[p])) ++p;
  }
  return ok;
}

}  // namespace

std::string_view to_string(MoveKind kind) {
  switch (kind) {
    case MoveKind::travel:
      return "travel";
    case MoveKind::extrusion:
      return "extrusion";
    case MoveKind::retraction:
      return "retraction";
    case MoveKind::unretraction:
      return "unretraction";
    case MoveKind::wipe:
      return "wipe";
  }
  return "?";
}

double GcodeMove::length_xy() const {
  return std::hypot(to.x - from.x, to.y - from.y);
}

GcodeCommand GcodeCommand::parse(std::string_view line) {
  GcodeCommand command;
  const std::string_view code = command_text(line, nullptr);
  if (!code.empty() && code.front() != '@') command.malformed_ = !parse_fields(code, command);
  return command;
}

bool GcodeCommand::axes_given() const {
  return has('X') || has('Y') || has('Z') || has('E');
}

const GcodeMove* GcodeReader::read_line(std::string_view line) {
  ++line_number_;
  command_.clear();
  comment_.clear();
  layer_started_ = false;
  dwell_s_ = 0;
  std::string_view text = trim(line);
  if (text.empty()) return nullptr;
  if (text.front() == '@') {
    host_lines_.push_back({line_number_, std::string(trim(text.substr(1))), layer_});
    return nullptr;
  }
  std::string_view comment;
  const std::string_view code = command_text(text, &comment);
  if (!comment.empty() || text.find(';') != std::string_view::npos) {
    comment_ = comment;
    parse_comment(comment_);
  }
  if (code.empty()) return nullptr;
  parse_command(code);
  ++command_count_;
  return execute();
}

void GcodeReader::parse_comment(std::string_view comment) {
  if (starts_with(comment, "LAYER:")) {
    int index = 0;
    if (parse_int(comment.substr(6), index)) {
      layer_ = index;
      layer_started_ = true;
      layer_z_known_ = false;
      layer_height_ = 0;
    }
  } else if (comment == "LAYER_CHANGE") {
    layer_ = layer_ < 0 ? 0 : layer_ + 1;
    layer_started_ = true;
    layer_z_known_ = false;
    layer_height_ = 0;
  } else if (starts_with(comment, "Z:")) {
    double z = 0;
    if (parse_real(comment.substr(2), z)) {
      layer_z_ = z;
      layer_z_known_ = true;
    }
  } else if (starts_with(comment, "HEIGHT:")) {
    double height = 0;
    if (parse_real(comment.substr(7), height)) layer_height_ = height;
  } else if (starts_with(comment, "TYPE:")) {
    feature_ = trim(comment.substr(5));
  } else if (starts_with(comment, "REGION:")) {
    region_ = trim(comment.substr(7));
  }
}

void GcodeReader::parse_command(std::string_view text) {
  if (!parse_fields(text, command_))
    throw GcodeError(
        "line " + std::to_string(line_number_) + ": bad number in `" + std::string(text) + "`",
        line_number_);
}

const GcodeMove* GcodeReader::execute() {
  const std::string& name = command_.name;
  if (name == "G0" || name == "G1") return linear_move(false, false);
  if (name == "G2" || name == "G3") return linear_move(true, name == "G2");
  if (name == "G4") {
    dwell_s_ = command_.has('S') ? command_.get('S') : command_.get('P') / 1000.0;
    return nullptr;
  }
  if (name == "G10" || name == "G11") {
    // G10 with P or L sets tool offsets/temperatures (RepRapFirmware), not a retraction.
    if (command_.has('P') || command_.has('L')) return nullptr;
    const bool retract = name == "G10";
    if (retract == firmware_retracted_) return nullptr;
    firmware_retracted_ = retract;
    move_ = GcodeMove{};
    move_.line = line_number_;
    move_.from = move_.to = position_;
    move_.feed_mm_min = feed_mm_min_;
    move_.layer = layer_;
    move_.feature = feature_;
    move_.region = region_;
    move_.kind = retract ? MoveKind::retraction : MoveKind::unretraction;
    move_.firmware_retraction = true;
    return &move_;
  }
  if (name == "G20")
    unit_ = 25.4;
  else if (name == "G21")
    unit_ = 1;
  else if (name == "G28") {
    const bool any = command_.has('X') || command_.has('Y') || command_.has('Z');
    if (!any || command_.has('X')) position_.x = 0;
    if (!any || command_.has('Y')) position_.y = 0;
    if (!any || command_.has('Z')) position_.z = 0;
  } else if (name == "G90")
    relative_xyz_ = false;
  else if (name == "G91")
    relative_xyz_ = true;
  else if (name == "M82")
    relative_e_ = false;
  else if (name == "M83")
    relative_e_ = true;
  else if (name == "G92") {
    if (!command_.axes_given()) {
      position_ = {};
      e_ = 0;
    } else {
      if (command_.has('X')) position_.x = command_.get('X') * unit_;
      if (command_.has('Y')) position_.y = command_.get('Y') * unit_;
      if (command_.has('Z')) position_.z = command_.get('Z') * unit_;
      if (command_.has('E')) e_ = command_.get('E') * unit_;
    }
  }
  return nullptr;
}

const GcodeMove* GcodeReader::linear_move(bool arc, bool clockwise) {
  if (command_.has('F')) feed_mm_min_ = command_.get('F') * unit_;
  if (!command_.axes_given()) return nullptr;
  GcodePoint target = position_;
  auto axis = [&](char letter, double current) {
    if (!command_.has(letter)) return current;
    const double value = command_.get(letter) * unit_;
    return relative_xyz_ ? current + value : value;
  };
  target.x = axis('X', position_.x);
  target.y = axis('Y', position_.y);
  target.z = axis('Z', position_.z);
  double e = e_;
  if (command_.has('E')) {
    const double value = command_.get('E') * unit_;
    e = relative_e() ? e_ + value : value;
  }
  move_ = GcodeMove{};
  move_.line = line_number_;
  move_.from = position_;
  move_.to = target;
  move_.delta_e = e - e_;
  move_.feed_mm_min = feed_mm_min_;
  move_.layer = layer_;
  move_.feature = feature_;
  move_.region = region_;
  move_.arc = arc;
  const double dx = target.x - position_.x, dy = target.y - position_.y,
               dz = target.z - position_.z;
  double xy = std::hypot(dx, dy);
  if (arc) {
    double cx = 0, cy = 0, radius = 0;
    bool have_center = true;
    if (command_.has('I') || command_.has('J')) {
      cx = position_.x + command_.get('I') * unit_;
      cy = position_.y + command_.get('J') * unit_;
      radius = std::hypot(cx - position_.x, cy - position_.y);
    } else if (command_.has('R') && xy > 0) {
      const double r = command_.get('R') * unit_;
      radius = std::fabs(r);
      const double h = std::sqrt(std::max(radius * radius - xy * xy / 4, 0.0));
      const double nx = -dy / xy, ny = dx / xy;  // left of the chord
      // Counter-clockwise short arcs have their centre on the left; R < 0 asks for the long arc.
      const double side = (clockwise ? -1.0 : 1.0) * (r < 0 ? -1.0 : 1.0);
      cx = position_.x + dx / 2 + side * h * nx;
      cy = position_.y + dy / 2 + side * h * ny;
    } else {
      have_center = false;
    }
    if (have_center && radius > 0) {
      const double a0 = std::atan2(position_.y - cy, position_.x - cx);
      const double a1 = std::atan2(target.y - cy, target.x - cx);
      double sweep = clockwise ? a0 - a1 : a1 - a0;
      if (sweep <= 1e-12) sweep += 2 * std::numbers::pi;
      xy = radius * sweep;
    }
  }
  move_.length = std::hypot(xy, dz);
  const bool moves_xy = xy > xy_epsilon;
  if (move_.delta_e > e_epsilon)
    move_.kind = moves_xy ? MoveKind::extrusion : MoveKind::unretraction;
  else if (move_.delta_e < -e_epsilon)
    move_.kind = moves_xy ? MoveKind::wipe : MoveKind::retraction;
  else
    move_.kind = MoveKind::travel;
  position_ = target;
  e_ = e;
  return &move_;
}

}  // namespace zipfab::printer

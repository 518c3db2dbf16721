#include "printer/marlin_arc.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "printer/gcode_format.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/host_pause_modes.hpp"

namespace zipfab::printer {

namespace {

constexpr double two_pi = 2 * std::numbers::pi;

bool near(double a, double b) {
  return std::fabs(a - b) < 1e-6;
}  // Marlin's NEAR

// The command as the host reads it (a malformed number refused, with the reader's words).
std::optional<GcodeCommand> read_command(std::string_view command, std::string& error) {
  GcodeReader reader;
  try {
    reader.read_line(command);
  } catch (const GcodeError& e) {
    error = e.what();
    return std::nullopt;
  }
  return reader.command();
}

}  // namespace

std::optional<MarlinArc> MarlinArc::from_radius(const ArcAxes& start, const ArcAxes& target,
                                                double r, bool clockwise) {
  if (near(start.x, target.x) && near(start.y, target.y)) return std::nullopt;
  const double dx = (target.x - start.x) / 2, dy = (target.y - start.y) / 2;
  const double sign = (clockwise != (r < 0)) ? -1 : 1;
  const double half = std::hypot(dx, dy);
  const double h2 = (r - half) * (r + half);
  const double h = h2 >= 0 ? std::sqrt(h2) : 0;
  MarlinArc arc;
  arc.start = start;
  arc.target = target;
  arc.clockwise = clockwise;
  arc.i = dx - dy / half * sign * h;
  arc.j = dy + dx / half * sign * h;
  return arc;
}

double MarlinArc::radius() const {
  return std::hypot(i, j);
}

double MarlinArc::sweep_rad() const {
  if (near(start.x, target.x) && near(start.y, target.y)) return two_pi;
  const double ra = -i, rb = -j;
  const double cx = start.x + i, cy = start.y + j;
  const double tx = target.x - cx, ty = target.y - cy;
  double travel = std::atan2(ra * ty - rb * tx, ra * tx + rb * ty);
  if (travel == 0) return 0;
  if (travel >= 0 && clockwise) travel -= two_pi;  // positive but clockwise: the long way
  if (travel < 0 && !clockwise) travel += two_pi;
  return std::fabs(travel);
}

double MarlinArc::segment_count(const MarlinArcOptions& options) const {
  const double sweep = sweep_rad();
  const double r = radius();
  const bool whole = near(start.x, target.x) && near(start.y, target.y);
  const double linear = target.z - start.z;
  const double flat = r * sweep;
  const double travel = linear != 0 ? std::hypot(flat, linear) : flat;
  if (!std::isfinite(travel)) return std::numeric_limits<double>::infinity();
  if (sweep == 0 || travel < 0.001) return 0;
  const double min_segments =
      whole ? options.min_circle_segments
            : std::max(1.0, std::ceil(options.min_circle_segments * sweep / two_pi));
  return std::max(std::round(travel / options.max_segment_mm), min_segments);
}

std::vector<ArcAxes> MarlinArc::segments(const MarlinArcOptions& options) const {
  const double count = segment_count(options);
  if (count <= 0 || !(count <= max_segments)) return {};
  const auto n = static_cast<std::size_t>(count);
  const double theta = (clockwise ? -sweep_rad() : sweep_rad()) / count;
  const double cx = start.x + i, cy = start.y + j;
  const double linear = target.z - start.z;
  std::vector<ArcAxes> out;
  out.reserve(n);
  for (std::size_t k = 1; k < n; ++k) {
    const double c = std::cos(theta * static_cast<double>(k));
    const double s = std::sin(theta * static_cast<double>(k));
    const double f = static_cast<double>(k) / count;
    out.push_back({cx - i * c + j * s, cy - i * s - j * c, start.z + linear * f,
                   start.e + (target.e - start.e) * f});
  }
  out.push_back(target);
  return out;
}

std::optional<MarlinArc> MarlinArc::from_command(std::string_view command, const MotionModes& modes,
                                                 std::string& error) {
  const auto parsed = read_command(command, error);
  if (!parsed) return std::nullopt;
  return from_command(*parsed, command, modes, error);
}

std::optional<MarlinArc> MarlinArc::from_command(const GcodeCommand& c, std::string_view command,
                                                 const MotionModes& modes, std::string& error) {
  if (c.name != "G2" && c.name != "G3") {
    error = "not an arc: `" + std::string(command) + "`";
    return std::nullopt;
  }
  if (!modes.x() || !modes.y() || !modes.z() || (c.has('E') && !modes.e())) {
    error = "the position before the arc is not known (after homing, before the first move)";
    return std::nullopt;
  }
  const bool rel = modes.relative_xyz(), rel_e = modes.relative_e();
  const ArcAxes start{*modes.x(), *modes.y(), *modes.z(), modes.e().value_or(0)};
  auto axis = [&](char letter, double from, bool relative) {
    if (!c.has(letter)) return from;
    return relative ? from + c.get(letter) : c.get(letter);
  };
  const ArcAxes target{axis('X', start.x, rel), axis('Y', start.y, rel), axis('Z', start.z, rel),
                       axis('E', start.e, rel_e)};
  const auto arc = from_words(start, target, c.name == "G2", c);
  if (!arc) {
    error = "an arc needs I and J, or R with an end other than its start: `" +
            std::string(command) + "`";
    return std::nullopt;
  }
  // A kilometre is beyond any bed; beyond it the numbers would not survive the format's steps.
  for (const double v : {start.x, start.y, start.z, start.e, target.x, target.y, target.z, target.e,
                         arc->i, arc->j}) {
    if (!(std::fabs(v) <= 1e6)) {
      error = "an arc with a number out of range: `" + std::string(command) + "`";
      return std::nullopt;
    }
  }
  if (!arc->fits_firmware()) {
    error = "an arc too long for the firmware (more than 65535 segments of 1 mm): `" +
            std::string(command) + "`";
    return std::nullopt;
  }
  return arc;
}

std::optional<std::vector<std::string>> arc_as_lines(std::string_view command,
                                                     const MotionModes& modes, std::string& error) {
  const auto parsed = read_command(command, error);
  if (!parsed) return std::nullopt;
  const GcodeCommand& c = *parsed;
  const auto arc = MarlinArc::from_command(c, command, modes, error);
  if (!arc) return std::nullopt;
  const bool rel = modes.relative_xyz(), rel_e = modes.relative_e();
  const ArcAxes& start = arc->start;
  // Written in steps of the format; relative moves are the differences of the rounded
  // positions, so rounding does not add up along the arc.
  auto xyz = [](double mm) { return to_scaled(mm, GcodeFormat::xyz_decimals); };
  auto e_steps = [](double mm) { return to_scaled(mm, GcodeFormat::e_decimals); };
  std::int64_t at[4] = {xyz(start.x), xyz(start.y), xyz(start.z), e_steps(start.e)};
  std::vector<std::string> lines;
  bool first = true;
  for (const ArcAxes& p : arc->segments()) {
    const std::int64_t to[4] = {xyz(p.x), xyz(p.y), xyz(p.z), e_steps(p.e)};
    std::string line = "G1";
    for (int k = 0; k < 4; ++k) {
      if (k == 2 && to[k] == at[k]) continue;
      if (k == 3 && !c.has('E')) continue;
      line += ' ';
      line += "XYZE"[k];
      const bool relative = k == 3 ? rel_e : rel;
      append_fixed(line, relative ? to[k] - at[k] : to[k],
                   k == 3 ? GcodeFormat::e_decimals : GcodeFormat::xyz_decimals);
      at[k] = to[k];
    }
    if (first && c.has('F')) {
      line += " F";
      append_number(line, c.get('F'), 0);
    }
    first = false;
    lines.push_back(std::move(line));
  }
  return lines;
}

}  // namespace zipfab::printer

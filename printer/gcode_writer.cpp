#include "printer/gcode_writer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <ostream>
#include <stdexcept>

#include "core/input_error.hpp"
#include "printer/gcode_format.hpp"
#include "printer/gcode_time_estimate.hpp"
#include "printer/layer_slowdown.hpp"
#include "printer/marlin_arc.hpp"
#include "printer/print_version.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

namespace key = profiles::key;

namespace {

using profiles::Feature;

// The first word of every command line of a G-code text, upper-cased ("M109", "PRINT_START").
std::vector<std::string> command_words(std::string_view text) {
  std::vector<std::string> words;
  std::size_t start = 0;
  while (start <= text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    line = line.substr(0, line.find(';'));
    std::size_t i = 0;
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    std::string word;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i])))
      word += static_cast<char>(std::toupper(static_cast<unsigned char>(line[i++])));
    if (!word.empty()) words.push_back(std::move(word));
    start = end + 1;
  }
  return words;
}

void append_block(std::string& out, std::string_view text) {
  if (text.empty()) return;
  out += text;
  if (text.back() != '\n') out += '\n';
}

}  // namespace

GcodeWriter::GcodeWriter(const profiles::Settings& settings) {
  const auto& flavour = settings.get(key::gcode_flavour);
  auto parsed = gcode_flavour_from_string(flavour);
  if (!parsed) throw InputError("gcode_flavour: unknown flavour `" + flavour + "`");
  flavour_ = *parsed;
  relative_e_ = settings.get(key::relative_e);
  start_gcode_ = settings.expand_template(settings.get(key::start_gcode), "start_gcode");
  end_gcode_ = settings.expand_template(settings.get(key::end_gcode), "end_gcode");
  const GcodeDialect dialect(flavour_);
  for (const auto& word : command_words(start_gcode_)) {
    start_waits_hotend_ = start_waits_hotend_ || dialect.waits_for_hotend(word);
    start_waits_bed_ = start_waits_bed_ || dialect.waits_for_bed(word);
    start_sets_hotend_ = start_sets_hotend_ || dialect.sets_hotend(word);
    start_sets_bed_ = start_sets_bed_ || dialect.sets_bed(word);
  }
  printer_name_ = settings.get(key::printer_name);
  material_name_ = settings.get(key::material_name);
  mesh_name_ = settings.get(key::mesh_name);
  layer_height_ = settings.get(key::layer_height);
  first_layer_height_ = settings.get(key::first_layer_height);
  line_width_ = settings.get(key::line_width);
  nozzle_diameter_ = settings.get(key::nozzle_diameter);
  filament_diameter_ = settings.get(key::filament_diameter);
  filament_area_mm2_ = std::numbers::pi * filament_diameter_ * filament_diameter_ / 4.0;
  filament_density_g_cm3_ = settings.get(key::filament_density_g_cm3);
  extrusion_multiplier_ = settings.get(key::extrusion_multiplier);
  first_hotend_c_ = settings.get(key::first_layer_hotend_temperature_c);
  hotend_c_ = settings.get(key::hotend_temperature_c);
  first_bed_c_ = settings.get(key::first_layer_bed_temperature_c);
  bed_c_ = settings.get(key::bed_temperature_c);
  fan_percent_ = settings.get(key::fan_speed_percent);
  fan_start_layer_ = static_cast<int>(settings.get(key::fan_start_layer));
  retract_length_ = settings.get(key::retract_length);
  retract_speed_mm_s_ = settings.get(key::retract_speed_mm_s);
  retract_min_travel_ = settings.get(key::retract_min_travel);
  travel_lift_ = settings.get(key::travel_lift);
  feature_speed_mm_s_[static_cast<int>(Feature::outer_wall)] =
      settings.get(key::outer_wall_speed_mm_s);
  feature_speed_mm_s_[static_cast<int>(Feature::inner_wall)] =
      settings.get(key::inner_wall_speed_mm_s);
  feature_speed_mm_s_[static_cast<int>(Feature::skin)] = settings.get(key::skin_speed_mm_s);
  feature_speed_mm_s_[static_cast<int>(Feature::infill)] = settings.get(key::infill_speed_mm_s);
  first_layer_speed_mm_s_ = settings.get(key::first_layer_speed_mm_s);
  min_layer_time_s_ = settings.get(key::min_layer_time_s);
  min_print_speed_mm_s_ = settings.get(key::min_print_speed_mm_s);
  // The line rate the writer keeps each layer under: a share of what the printer's link
  // carries one line at a time, for lines of a typical 30 bytes.
  link_lines_s_ = settings.get(key::link_line_rate_percent) / 100 *
                  LinkBudget::ping_pong_lines_s(static_cast<double>(settings.get(key::serial_baud)),
                                                30, settings.get(key::link_reply_latency_ms));
  arc_fitting_ = settings.get(key::arc_fitting);
  geometry::ArcFitOptions arcs;
  arcs.deviation_mm = settings.get(key::path_deviation_mm);
  arc_fitter_ = geometry::ArcFitter(arcs);
  travel_speed_mm_s_ = settings.get(key::travel_speed_mm_s);
  z_speed_mm_s_ = settings.get(key::max_z_speed_mm_s);
  acceleration_mm_s2_ = settings.get(key::max_acceleration_mm_s2);
  pause_ = FirmwarePauseOptions::from_settings(settings);
}

double GcodeWriter::e_per_mm(double width, double layer_height, double flow) const {
  return flow * extrusion_multiplier_ * width * layer_height / filament_area_mm2_;
}

// The state of one write: position as written (integer steps of the format), E, feeds.
class GcodeWriteSession {
 public:
  GcodeWriteSession(const GcodeWriter& writer, std::ostream& out)
      : w_(writer), out_(out), dialect_(writer.flavour_), estimate_(writer.acceleration_mm_s2_) {
    buffer_.reserve(flush_bytes + 4096);
    retract_steps_ = to_scaled(w_.retract_length_, GcodeFormat::e_decimals);
    retract_feed_ = feed_of(w_.retract_speed_mm_s_);
    travel_feed_ = feed_of(w_.travel_speed_mm_s_);
    z_feed_ = feed_of(w_.z_speed_mm_s_);
    lift_steps_ = to_scaled(w_.travel_lift_, GcodeFormat::xyz_decimals);
  }

  GcodeSummary run(const geometry::LayerStack& stack) {
    validate(stack);
    w_.write_header(stack, buffer_);
    preamble(stack);
    bool region_known = false;
    profiles::Region region = profiles::Region::plain;
    for (const auto& layer : stack.layers) {
      count_lines();
      const std::size_t commands_before = commands_, bytes_before = command_bytes_;
      const double time_before = estimate_.total_s();
      layer_begin(layer, !region_known || layer.region != region);
      region_known = true;
      region = layer.region;
      write_layer(layer);
      count_lines();
      summary_.layer_loads.push_back({layer.index, commands_ - commands_before,
                                      command_bytes_ - bytes_before,
                                      estimate_.total_s() - time_before});
      if (stack.mesh_pause && stack.mesh_pause->after_layer == layer.index)
        pause(*stack.mesh_pause);
    }
    finish();
    return summary_;
  }

 private:
  static constexpr std::size_t flush_bytes = 1 << 20;

  static std::int64_t feed_of(double speed_mm_s) { return to_scaled(speed_mm_s * 60.0, 0); }

  void validate(const geometry::LayerStack& stack) const {
    if (!stack.mesh_pause) return;
    for (const auto& layer : stack.layers)
      if (layer.index == stack.mesh_pause->after_layer) return;
    throw std::invalid_argument("mesh pause after layer " +
                                std::to_string(stack.mesh_pause->after_layer) +
                                ", which the layer stack does not have");
  }

  // --- output ---
  void flush_if_full() {
    if (buffer_.size() >= flush_bytes) flush();
  }
  void flush() {
    count_lines();
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    summary_.bytes += buffer_.size();
    buffer_.clear();
    counted_ = 0;
  }
  // 1-based number of the next line to be written.
  std::size_t next_line() {
    count_lines();
    return lines_ + 1;
  }
  // Counts the lines of the buffer not yet counted, and among them the commands a host sends
  // (not comments, not '@' host lines) with their bytes.
  void count_lines() {
    for (std::size_t i = counted_; i < buffer_.size(); ++i) {
      const char c = buffer_[i];
      if (line_start_) in_command_ = c != ';' && c != '@' && c != '\n';
      if (in_command_) {
        ++command_bytes_;
        if (line_start_) ++commands_;
      }
      line_start_ = c == '\n';
      if (line_start_) ++lines_;
    }
    counted_ = buffer_.size();
  }

  void feed_word(std::int64_t feed, bool g0) {
    std::int64_t& kind = g0 ? last_g0_feed_ : last_g1_feed_;
    if (feed != last_feed_ || feed != kind) {
      buffer_ += " F";
      append_integer(buffer_, feed);
    }
    last_feed_ = kind = feed;
  }
  void forget_feed() { last_feed_ = last_g0_feed_ = last_g1_feed_ = -1; }

  // --- header and start ---
  void preamble(const geometry::LayerStack& stack) {
    // Heating starts before the start G-code (homing, levelling) unless it heats by itself.
    if (!w_.start_sets_bed_) dialect_.set_bed(buffer_, w_.first_bed_c_);
    if (!w_.start_sets_hotend_) dialect_.set_hotend(buffer_, w_.first_hotend_c_);
    append_block(buffer_, w_.start_gcode_);
    if (!w_.start_waits_bed_) dialect_.wait_bed(buffer_, w_.first_bed_c_);
    if (!w_.start_waits_hotend_) dialect_.wait_hotend(buffer_, w_.first_hotend_c_);
    buffer_ += "G90\n";
    buffer_ += w_.relative_e_ ? "M83\n" : "M82\n";
    buffer_ += "G92 E0\n";
    buffer_ += "M107\n";
    dialect_.total_layers(buffer_, static_cast<int>(stack.layers.size()));
    e_ = 0;
  }

  // --- layers ---
  void layer_begin(const geometry::LayerToolpaths& layer, bool region_changed) {
    summary_.layer_lines.push_back(next_line());
    buffer_ += ";LAYER:";
    append_integer(buffer_, layer.index);
    buffer_ += "\n;Z:";
    append_xyz(buffer_, layer.z);
    buffer_ += '\n';
    if (region_changed) {
      buffer_ += ";REGION:";
      buffer_ += profiles::to_string(layer.region);
      buffer_ += '\n';
    }
    dialect_.layer_start(buffer_, layer.index);
    if (layer.index == 1) {
      if (w_.hotend_c_ != w_.first_hotend_c_) dialect_.set_hotend(buffer_, w_.hotend_c_);
      if (w_.bed_c_ != w_.first_bed_c_) dialect_.set_bed(buffer_, w_.bed_c_);
    }
    if (layer.index == w_.fan_start_layer_) {
      const auto fan = to_scaled(w_.fan_percent_ * 255.0 / 100.0, 0);
      if (fan > 0) {
        buffer_ += "M106 S";
        append_integer(buffer_, fan);
        buffer_ += '\n';
      } else {
        buffer_ += "M107\n";
      }
    }
    ++summary_.layer_count;
    feature_known_ = false;
  }

  void write_layer(const geometry::LayerToolpaths& layer) {
    const bool has_paths = std::any_of(layer.paths.begin(), layer.paths.end(),
                                       [](const auto& path) { return path.points.size() >= 2; });
    if (!has_paths) return;
    if (!w_.relative_e_ && e_ != 0) {
      buffer_ += "G92 E0\n";
      e_ = 0;
    }
    layer_z_ = to_scaled(layer.z, GcodeFormat::xyz_decimals);
    move_z(layer_z_);
    const bool first = layer.index == 0;
    // With arcs, each path is fitted first, so the link slow-down counts the lines written.
    fitted_.resize(layer.paths.size());
    if (w_.arc_fitting_)
      for (std::size_t i = 0; i < layer.paths.size(); ++i) fit_path(layer.paths[i], fitted_[i]);
    const LayerSlowdown slow = LayerSlowdown::of(
        layer, [&](std::size_t index) { return speed_of(layer.paths[index], first); },
        [&](std::size_t index) {
          return w_.arc_fitting_ ? fitted_[index].size() : layer.paths[index].points.size();
        },
        {w_.min_layer_time_s_, w_.travel_speed_mm_s_, w_.link_lines_s_});
    for (std::size_t index = 0; index < layer.paths.size(); ++index) {
      const auto& path = layer.paths[index];
      if (path.points.size() < 2) continue;
      const int feature = static_cast<int>(path.feature);
      if (!feature_known_ || feature != feature_) {
        feature_known_ = true;
        feature_ = feature;
        buffer_ += ";TYPE:";
        buffer_ += profiles::to_string(path.feature);
        buffer_ += '\n';
      }
      const double speed = speed_of(path, first);
      const std::int64_t feed = feed_of(slow.speed(speed, w_.min_print_speed_mm_s_));
      const double e_per_mm = w_.e_per_mm(path.width, layer.height, path.flow);
      travel_to(path.points.front(), path.travel_inside);
      if (w_.arc_fitting_) {
        for (const auto& move : fitted_[index]) {
          if (move.arc)
            extrude_arc(move, e_per_mm, feed);
          else
            extrude_to(move.end, e_per_mm, feed);
        }
      } else {
        for (std::size_t i = 1; i < path.points.size(); ++i)
          extrude_to(path.points[i], e_per_mm, feed);
        if (path.closed && path.points.size() >= 3) extrude_to(path.points.front(), e_per_mm, feed);
      }
      flush_if_full();
    }
  }

  double speed_of(const geometry::ExtrusionPath& path, bool first) const {
    return first ? w_.first_layer_speed_mm_s_
                 : w_.feature_speed_mm_s_[static_cast<int>(path.feature)];
  }

  // --- moves ---
  void move_z(std::int64_t z) {
    if (z_known_ && z == z_) return;
    buffer_ += "G1 Z";
    append_fixed(buffer_, z, GcodeFormat::xyz_decimals);
    feed_word(z_feed_, false);
    buffer_ += '\n';
    estimate_.add_move(
        0, 0, z_known_ ? static_cast<double>(z - z_) / 1000.0 : static_cast<double>(z) / 1000.0, 0,
        static_cast<double>(z_feed_) / 60.0);
    z_ = z;
    z_known_ = true;
  }

  void move_e(std::int64_t de, std::int64_t feed) {
    e_ += de;
    buffer_ += "G1 E";
    append_fixed(buffer_, w_.relative_e_ ? de : e_, GcodeFormat::e_decimals);
    feed_word(feed, false);
    buffer_ += '\n';
    estimate_.add_move(0, 0, 0, static_cast<double>(de) / 1e5, static_cast<double>(feed) / 60.0);
  }

  // `inside`: the travel stays over the part (PathOrder decides), so it is not retracted.
  void travel_to(const geometry::Point2& point, bool inside) {
    const auto x = to_scaled(point.x, GcodeFormat::xyz_decimals);
    const auto y = to_scaled(point.y, GcodeFormat::xyz_decimals);
    if (xy_known_ && x == x_ && y == y_) return;
    const double dx = static_cast<double>(x - x_) / 1000.0;
    const double dy = static_cast<double>(y - y_) / 1000.0;
    const double distance = std::hypot(dx, dy);
    bool lifted = false;
    if (xy_known_ && !inside && retract_steps_ > 0 && distance > w_.retract_min_travel_) {
      if (!retracted_) {
        move_e(-retract_steps_, retract_feed_);
        retracted_ = true;
      }
      if (lift_steps_ > 0) {
        move_z(layer_z_ + lift_steps_);
        lifted = true;
      }
    }
    buffer_ += "G0 X";
    append_fixed(buffer_, x, GcodeFormat::xyz_decimals);
    buffer_ += " Y";
    append_fixed(buffer_, y, GcodeFormat::xyz_decimals);
    feed_word(travel_feed_, true);
    buffer_ += '\n';
    estimate_.add_move(dx, dy, 0, 0, static_cast<double>(travel_feed_) / 60.0);
    x_ = x;
    y_ = y;
    xy_known_ = true;
    if (lifted) move_z(layer_z_);
  }

  void extrude_to(const geometry::Point2& point, double e_per_mm, std::int64_t feed) {
    const auto x = to_scaled(point.x, GcodeFormat::xyz_decimals);
    const auto y = to_scaled(point.y, GcodeFormat::xyz_decimals);
    if (x == x_ && y == y_) return;
    if (retracted_) {
      move_e(retract_steps_, retract_feed_);
      retracted_ = false;
    }
    const double dx = static_cast<double>(x - x_) / 1000.0;
    const double dy = static_cast<double>(y - y_) / 1000.0;
    const double length = std::hypot(dx, dy);
    const auto de = to_scaled(length * e_per_mm, GcodeFormat::e_decimals);
    buffer_ += "G1 X";
    append_fixed(buffer_, x, GcodeFormat::xyz_decimals);
    buffer_ += " Y";
    append_fixed(buffer_, y, GcodeFormat::xyz_decimals);
    if (de != 0) {
      e_ += de;
      filament_steps_ += de;
      buffer_ += " E";
      append_fixed(buffer_, w_.relative_e_ ? de : e_, GcodeFormat::e_decimals);
      grow_box(x_, y_);
      grow_box(x, y);
    }
    feed_word(feed, false);
    buffer_ += '\n';
    estimate_.add_move(dx, dy, 0, static_cast<double>(de) / 1e5, static_cast<double>(feed) / 60.0);
    x_ = x;
    y_ = y;
  }

  // The path as it will be written (rounded to the format's steps, repeats dropped; the travel
  // before it ends on its first point), with the runs that lie on a circle as arcs: the fit is
  // checked on the very numbers written.
  void fit_path(const geometry::ExtrusionPath& path, std::vector<geometry::FittedMove>& out) {
    out.clear();
    if (path.points.size() < 2) return;
    fit_points_.clear();
    auto add = [&](const geometry::Point2& p) {
      const geometry::Point2 q{
          static_cast<double>(to_scaled(p.x, GcodeFormat::xyz_decimals)) / 1000.0,
          static_cast<double>(to_scaled(p.y, GcodeFormat::xyz_decimals)) / 1000.0};
      if (fit_points_.empty() || q.x != fit_points_.back().x || q.y != fit_points_.back().y)
        fit_points_.push_back(q);
    };
    for (const auto& p : path.points) add(p);
    if (path.closed && path.points.size() >= 3) add(path.points.front());
    out = w_.arc_fitter_.fit(fit_points_);
  }

  void extrude_arc(const geometry::FittedMove& move, double e_per_mm, std::int64_t feed) {
    const auto x = to_scaled(move.end.x, GcodeFormat::xyz_decimals);
    const auto y = to_scaled(move.end.y, GcodeFormat::xyz_decimals);
    const auto i = to_scaled(move.centre.x, GcodeFormat::xyz_decimals) - x_;
    const auto j = to_scaled(move.centre.y, GcodeFormat::xyz_decimals) - y_;
    if (retracted_) {
      move_e(retract_steps_, retract_feed_);
      retracted_ = false;
    }
    // The length a reader and the firmware take: from the start, the centre and the end.
    const MarlinArc arc{{static_cast<double>(x_) / 1000.0, static_cast<double>(y_) / 1000.0},
                        {static_cast<double>(x) / 1000.0, static_cast<double>(y) / 1000.0},
                        static_cast<double>(i) / 1000.0,
                        static_cast<double>(j) / 1000.0,
                        move.clockwise};
    const double length = arc.radius() * arc.sweep_rad();
    const auto de = to_scaled(length * e_per_mm, GcodeFormat::e_decimals);
    buffer_ += move.clockwise ? "G2 X" : "G3 X";
    append_fixed(buffer_, x, GcodeFormat::xyz_decimals);
    buffer_ += " Y";
    append_fixed(buffer_, y, GcodeFormat::xyz_decimals);
    buffer_ += " I";
    append_fixed(buffer_, i, GcodeFormat::xyz_decimals);
    buffer_ += " J";
    append_fixed(buffer_, j, GcodeFormat::xyz_decimals);
    e_ += de;
    filament_steps_ += de;
    buffer_ += " E";
    append_fixed(buffer_, w_.relative_e_ ? de : e_, GcodeFormat::e_decimals);
    feed_word(feed, false);
    buffer_ += '\n';
    grow_box_arc(arc);
    // As the firmware plans it: segment by segment, each junction nearly straight.
    double at_x = arc.start.x, at_y = arc.start.y;
    const auto segments = arc.segments();
    const double de_mm = static_cast<double>(de) / 1e5 /
                         static_cast<double>(std::max<std::size_t>(segments.size(), 1));
    for (const auto& p : segments) {
      estimate_.add_move(p.x - at_x, p.y - at_y, 0, de_mm, static_cast<double>(feed) / 60.0);
      at_x = p.x;
      at_y = p.y;
    }
    x_ = x;
    y_ = y;
  }

  // The ends of the arc and every point of it furthest along an axis.
  void grow_box_arc(const MarlinArc& arc) {
    auto grow = [&](double px, double py) {
      grow_box(to_scaled(px, GcodeFormat::xyz_decimals), to_scaled(py, GcodeFormat::xyz_decimals));
    };
    grow(arc.start.x, arc.start.y);
    grow(arc.target.x, arc.target.y);
    const double cx = arc.start.x + arc.i, cy = arc.start.y + arc.j, r = arc.radius();
    const double start = std::atan2(-arc.j, -arc.i), sweep = arc.sweep_rad();
    for (int quarter = 0; quarter < 4; ++quarter) {
      const double angle = quarter * std::numbers::pi / 2;
      double turn = arc.clockwise ? start - angle : angle - start;
      turn = std::fmod(turn + 4 * std::numbers::pi, 2 * std::numbers::pi);
      if (turn < sweep) grow(cx + r * std::cos(angle), cy + r * std::sin(angle));
    }
  }

  void grow_box(std::int64_t x_steps, std::int64_t y_steps) {
    const double x = static_cast<double>(x_steps) / 1000.0;
    const double y = static_cast<double>(y_steps) / 1000.0;
    const double z = static_cast<double>(z_) / 1000.0;
    auto& box = summary_.extrusion_box;
    if (!summary_.has_extrusion) {
      summary_.has_extrusion = true;
      box = {x, y, z, x, y, z};
      return;
    }
    box.include(x, y, z);
  }

  // --- pause and end ---
  void pause(const geometry::PausePoint& point) {
    summary_.pauses.push_back(point);
    summary_.pause_lines.push_back(next_line());
    if (w_.pause_.mode == PauseMode::host) {
      buffer_ += "@pause ";
      buffer_ += point.reason;
      buffer_ += " layer=";
      append_integer(buffer_, point.after_layer);
      buffer_ += " z=";
      append_fixed_untrimmed(buffer_, to_scaled(point.z, 3), 3);
      buffer_ += '\n';
      // The host's resume restores the feed rate, but the next move need not rely on it.
      forget_feed();
      return;
    }
    PauseState state;
    state.x = static_cast<double>(x_) / 1000.0;
    state.y = static_cast<double>(y_) / 1000.0;
    state.z = static_cast<double>(z_) / 1000.0;
    state.e = static_cast<double>(e_) / 1e5;
    state.relative_e = w_.relative_e_;
    buffer_ += ";PAUSE:";
    buffer_ += point.reason;
    buffer_ += " after_layer=";
    append_integer(buffer_, point.after_layer);
    buffer_ += " z=";
    append_xyz(buffer_, point.z);
    buffer_ += " mode=";
    buffer_ += to_string(w_.pause_.mode);
    buffer_ += '\n';
    buffer_ += firmware_pause_sequence(w_.pause_, state).text();
    forget_feed();
  }

  void finish() {
    buffer_ += "M107\n";
    append_block(buffer_, w_.end_gcode_);
    const double filament_mm = static_cast<double>(filament_steps_) / 1e5;
    summary_.filament_mm = filament_mm;
    summary_.filament_g = filament_mm * w_.filament_area_mm2_ * w_.filament_density_g_cm3_ / 1000.0;
    summary_.estimated_time_s = estimate_.total_s();
    buffer_ += "; filament used [mm]: ";
    append_number(buffer_, filament_mm, 2);
    buffer_ += "\n; filament used [g]: ";
    append_number(buffer_, summary_.filament_g, 2);
    buffer_ += "\n; estimated printing time [s]: ";
    append_number(buffer_, summary_.estimated_time_s, 0);
    buffer_ += '\n';
    flush();
    summary_.lines = lines_;
    out_.flush();
  }

  const GcodeWriter& w_;
  std::ostream& out_;
  GcodeDialect dialect_;
  GcodeTimeEstimate estimate_;
  GcodeSummary summary_;
  std::string buffer_;
  std::size_t counted_ = 0;  // bytes of buffer_ whose newlines are in lines_
  std::size_t lines_ = 0;
  std::size_t commands_ = 0, command_bytes_ = 0;
  bool line_start_ = true, in_command_ = false;

  // Position as written, in steps of 0.001 mm; E in steps of 0.00001 mm (absolute E counter).
  std::int64_t x_ = 0, y_ = 0, z_ = 0, layer_z_ = 0, e_ = 0;
  bool xy_known_ = false, z_known_ = false, retracted_ = false;
  std::int64_t filament_steps_ = 0;
  std::int64_t retract_steps_ = 0, lift_steps_ = 0;
  std::int64_t retract_feed_ = 0, travel_feed_ = 0, z_feed_ = 0;
  std::int64_t last_feed_ = -1, last_g0_feed_ = -1, last_g1_feed_ = -1;
  bool feature_known_ = false;
  int feature_ = 0;
  std::vector<geometry::Point2> fit_points_;
  std::vector<std::vector<geometry::FittedMove>> fitted_;  // of each path of the layer
};

GcodeSummary GcodeWriter::write(const geometry::LayerStack& stack, std::ostream& out) const {
  GcodeWriteSession session(*this, out);
  return session.run(stack);
}

}  // namespace zipfab::printer

// Helpers for the printer tests: settings for hand-checked output, small layer stacks, sections.
#pragma once

#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "geometry/toolpath.hpp"
#include "printer/gcode_writer.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer::test {

// Defaults with one-line start/end G-code, so that expected output is short.
inline profiles::Settings plain_settings() {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("start_gcode", "G28", "test");
  settings.set_from_text("end_gcode", "M84", "test");
  // The layout tests write tiny layers at the features' own speeds; the slow-downs have theirs.
  settings.set_from_text("min_layer_time_s", "0", "test");
  settings.set_from_text("link_line_rate_percent", "0", "test");
  return settings;
}

inline geometry::ExtrusionPath path(profiles::Feature feature, std::vector<geometry::Point2> points,
                                    bool closed, double width = 0.4, double flow = 1.0) {
  geometry::ExtrusionPath p;
  p.feature = feature;
  p.points = std::move(points);
  p.closed = closed;
  p.width = width;
  p.flow = flow;
  return p;
}

inline geometry::LayerToolpaths layer(int index, double z, double height, profiles::Region region,
                                      int region_layer,
                                      std::vector<geometry::ExtrusionPath> paths) {
  geometry::LayerToolpaths l;
  l.index = index;
  l.z = z;
  l.height = height;
  l.region = region;
  l.region_layer = region_layer;
  l.paths = std::move(paths);
  return l;
}

inline std::string write(const profiles::Settings& settings, const geometry::LayerStack& stack,
                         GcodeSummary* summary = nullptr) {
  std::ostringstream out;
  GcodeWriter writer(settings);
  auto result = writer.write(stack, out);
  if (summary) *summary = result;
  return out.str();
}

// The text from the first line starting with `from` up to (not including) the first later line
// starting with `to` ("" = to the end).
inline std::string section(const std::string& text, const std::string& from,
                           const std::string& to) {
  auto begin = text.find("\n" + from);
  if (begin == std::string::npos) return "<missing " + from + ">";
  ++begin;
  auto end = to.empty() ? std::string::npos : text.find("\n" + to, begin);
  return end == std::string::npos ? text.substr(begin) : text.substr(begin, end + 1 - begin);
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// A mesh print: 3 lower layers, a placeholder of one layer without paths, 3 upper layers; each
// printed layer has an outer wall square, an inner wall square, a skin line and an infill zigzag.
// Upper layer 0 has `bond` flow on every feature but the outer wall.
inline geometry::LayerStack mesh_stack(double bond = 2.2) {
  using profiles::Feature;
  using profiles::Region;
  geometry::LayerStack stack;
  auto printed = [&](int index, double z, Region region, int region_layer, double flow) {
    std::vector<geometry::ExtrusionPath> paths;
    paths.push_back(
        path(Feature::outer_wall, {{50, 50}, {70, 50}, {70, 60}, {50, 60}}, true, 0.45));
    paths.push_back(path(Feature::inner_wall,
                         {{50.4, 50.4}, {69.6, 50.4}, {69.6, 59.6}, {50.4, 59.6}}, true, 0.4,
                         flow));
    paths.push_back(path(Feature::skin, {{52, 52}, {68, 52}}, false, 0.4, flow));
    paths.push_back(
        path(Feature::infill, {{52, 55}, {68, 55}, {68, 58}, {52, 58}}, false, 0.42, flow));
    stack.layers.push_back(layer(index, z, 0.3, region, region_layer, std::move(paths)));
  };
  printed(0, 0.3, Region::lower, 0, 1.0);
  printed(1, 0.6, Region::lower, 1, 1.0);
  printed(2, 0.9, Region::lower, 2, 1.0);
  stack.layers.push_back(layer(3, 1.2, 0.3, Region::placeholder, 0, {}));
  printed(4, 1.5, Region::upper, 0, bond);
  printed(5, 1.8, Region::upper, 1, 1.0);
  printed(6, 2.1, Region::upper, 2, 1.0);
  stack.mesh_pause = geometry::PausePoint{2, 0.9, "mesh"};
  stack.bonding_flow = bond;
  stack.part_box = {50, 50, 0, 70, 60, 2.1};
  return stack;
}

}  // namespace zipfab::printer::test

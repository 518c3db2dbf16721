// The walls of a sliced print read back from its G-code, by layer and feature, with every arc
// cut into the segments Marlin plans for it: for the tests that compare two prints' walls.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "printer/gcode_reader.hpp"
#include "printer/marlin_arc.hpp"

namespace zipfab::test {

struct WallSegment {
  printer::GcodePoint from, to;
};

struct SlicedWalls {
  std::map<std::pair<int, std::string>, std::vector<WallSegment>> walls;  // by layer and feature
  std::size_t extrusions = 0;  // extrusion moves (an arc is one)
  std::size_t arcs = 0;
  double filament_mm = 0;
};

inline SlicedWalls read_walls(const std::filesystem::path& gcode) {
  SlicedWalls sliced;
  std::ifstream in(gcode);
  printer::GcodeReader reader;
  reader.read(in, [&](const printer::GcodeMove& move) {
    if (move.kind != printer::MoveKind::extrusion) return;
    ++sliced.extrusions;
    sliced.filament_mm += move.delta_e;
    const std::string feature(move.feature);
    if (feature != "outer_wall" && feature != "inner_wall") return;
    auto& walls = sliced.walls[{move.layer, feature}];
    if (!move.arc) {
      walls.push_back({move.from, move.to});
      return;
    }
    ++sliced.arcs;
    const auto& c = reader.command();
    const printer::MarlinArc arc{{move.from.x, move.from.y, move.from.z},
                                 {move.to.x, move.to.y, move.to.z},
                                 c.get('I'),
                                 c.get('J'),
                                 c.name == "G2"};
    printer::GcodePoint at = move.from;
    for (const auto& p : arc.segments()) {
      const printer::GcodePoint next{p.x, p.y, p.z};
      walls.push_back({at, next});
      at = next;
    }
  });
  return sliced;
}

inline double distance_to(const printer::GcodePoint& p, const WallSegment& s) {
  const double dx = s.to.x - s.from.x, dy = s.to.y - s.from.y, l2 = dx * dx + dy * dy;
  const double t =
      l2 > 0 ? std::clamp(((p.x - s.from.x) * dx + (p.y - s.from.y) * dy) / l2, 0.0, 1.0) : 0;
  return std::hypot(p.x - s.from.x - t * dx, p.y - s.from.y - t * dy);
}

// The largest distance from a point of `from`'s walls (ends and midpoints of each segment) to
// the nearest segment of `to`'s walls of the same layer and feature.
inline double farthest_wall_point(const SlicedWalls& from, const SlicedWalls& to) {
  double worst = 0;
  for (const auto& [key, segments] : from.walls) {
    const auto other = to.walls.find(key);
    if (other == to.walls.end()) return 1e300;  // a wall that the other print lacks
    for (const auto& s : segments) {
      const printer::GcodePoint mid{(s.from.x + s.to.x) / 2, (s.from.y + s.to.y) / 2, s.to.z};
      for (const auto& p : {s.from, mid, s.to}) {
        double nearest = 1e300;
        for (const auto& o : other->second) nearest = std::min(nearest, distance_to(p, o));
        worst = std::max(worst, nearest);
      }
    }
  }
  return worst;
}

}  // namespace zipfab::test

#include "geometry/path_order.hpp"

#include "geometry/travel_area.hpp"

#include <algorithm>
#include <functional>
#include <limits>

namespace zipfab::geometry {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

double distance2(const Point2& a, const Point2& b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return dx * dx + dy * dy;
}

struct Box2 {
  double min_x = infinity, min_y = infinity;
  double max_x = -infinity, max_y = -infinity;
  void add(const Point2& p) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  void add(const Box2& b) {
    min_x = std::min(min_x, b.min_x);
    min_y = std::min(min_y, b.min_y);
    max_x = std::max(max_x, b.max_x);
    max_y = std::max(max_y, b.max_y);
  }
  double distance2_to(const Point2& p) const {
    const double dx = std::max({min_x - p.x, 0.0, p.x - max_x});
    const double dy = std::max({min_y - p.y, 0.0, p.y - max_y});
    return dx * dx + dy * dy;
  }
};

Box2 box_of(const ExtrusionPath& path) {
  Box2 box;
  for (const auto& p : path.points) box.add(p);
  return box;
}

double nearest2(const ExtrusionPath& path, const Point2& from) {
  double best = infinity;
  for (const auto& p : path.points) best = std::min(best, distance2(p, from));
  return best;
}

// Index of the candidate nearest to `from`: boxes give lower bounds, `exact` is called only
// for candidates whose box could still beat the best found.
std::size_t pick_nearest(const std::vector<std::size_t>& candidates, const std::vector<Box2>& boxes,
                         const Point2& from, const std::function<double(std::size_t)>& exact) {
  std::vector<std::pair<double, std::size_t>> bounds;
  bounds.reserve(candidates.size());
  for (auto i : candidates) bounds.emplace_back(boxes[i].distance2_to(from), i);
  std::sort(bounds.begin(), bounds.end());
  std::size_t best_index = bounds.front().second;
  double best = infinity;
  for (const auto& [bound, i] : bounds) {
    if (bound > best) break;
    const double d = exact(i);
    if (d < best) {
      best = d;
      best_index = i;
    }
  }
  return best_index;
}

void emit_loop(ExtrusionPath&& loop, Point2& position, std::vector<ExtrusionPath>& out) {
  if (loop.points.empty()) return;
  std::size_t start = 0;
  double best = infinity;
  for (std::size_t j = 0; j < loop.points.size(); ++j) {
    const double d = distance2(loop.points[j], position);
    if (d < best) {
      best = d;
      start = j;
    }
  }
  std::rotate(loop.points.begin(), loop.points.begin() + static_cast<std::ptrdiff_t>(start),
              loop.points.end());
  position = loop.closed ? loop.points.front() : loop.points.back();
  out.push_back(std::move(loop));
}

// The walls of one island as trees: each loop hangs under the loop one level further out that
// lies nearest to it, so every hole and the outline get their walls inner-to-outer in one go.
class WallForest {
 public:
  explicit WallForest(std::vector<std::vector<ExtrusionPath>>& levels) {
    for (std::size_t level = 0; level < levels.size(); ++level)
      for (auto& loop : levels[level]) {
        nodes_.push_back({&loop, static_cast<int>(level), -1, {}});
        boxes_.push_back(box_of(loop));
      }
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (nodes_[i].level == 0) {
        roots_.push_back(i);
        continue;
      }
      std::vector<std::size_t> parents;
      for (std::size_t j = 0; j < nodes_.size(); ++j)
        if (nodes_[j].level == nodes_[i].level - 1) parents.push_back(j);
      if (parents.empty()) {
        roots_.push_back(i);
        continue;
      }
      const Point2 probe = nodes_[i].loop->points.front();
      const auto parent = pick_nearest(parents, boxes_, probe, [&](std::size_t j) {
        return segment_distance2(*nodes_[j].loop, probe);
      });
      nodes_[i].parent = static_cast<int>(parent);
      nodes_[parent].children.push_back(i);
    }
    // Subtree boxes, deepest levels first.
    subtree_boxes_ = boxes_;
    std::vector<std::size_t> by_level(nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) by_level[i] = i;
    std::sort(by_level.begin(), by_level.end(),
              [&](auto a, auto b) { return nodes_[a].level > nodes_[b].level; });
    for (auto i : by_level)
      if (nodes_[i].parent >= 0) subtree_boxes_[nodes_[i].parent].add(subtree_boxes_[i]);
  }

  void emit(Point2& position, std::vector<ExtrusionPath>& out) {
    std::vector<std::size_t> open = roots_;
    while (!open.empty()) {
      const auto next = pick_nearest(open, subtree_boxes_, position,
                                     [&](std::size_t i) { return subtree_nearest2(i, position); });
      open.erase(std::find(open.begin(), open.end(), next));
      emit_subtree(next, position, out);
    }
  }

 private:
  struct Node {
    ExtrusionPath* loop;
    int level;
    int parent;
    std::vector<std::size_t> children;
  };

  static double segment_distance2(const ExtrusionPath& loop, const Point2& p) {
    const auto& pts = loop.points;
    double best = infinity;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Point2& a = pts[k];
      const Point2& b = pts[(k + 1) % pts.size()];
      const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
      const double t =
          l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
      best = std::min(best, distance2(p, {a.x + t * dx, a.y + t * dy}));
    }
    return best;
  }

  double subtree_nearest2(std::size_t i, const Point2& from) const {
    double best = nearest2(*nodes_[i].loop, from);
    for (auto child : nodes_[i].children) best = std::min(best, subtree_nearest2(child, from));
    return best;
  }

  // Children (the inner walls) first, each nearest-first, then the loop itself.
  void emit_subtree(std::size_t i, Point2& position, std::vector<ExtrusionPath>& out) {
    std::vector<std::size_t> open = nodes_[i].children;
    while (!open.empty()) {
      const auto next = pick_nearest(open, subtree_boxes_, position,
                                     [&](std::size_t j) { return subtree_nearest2(j, position); });
      open.erase(std::find(open.begin(), open.end(), next));
      emit_subtree(next, position, out);
    }
    emit_loop(std::move(*nodes_[i].loop), position, out);
  }

  std::vector<Node> nodes_;
  std::vector<Box2> boxes_;
  std::vector<Box2> subtree_boxes_;
  std::vector<std::size_t> roots_;
};

template <typename F>
void for_each_path(const IslandToolpaths& island, F&& f) {
  for (const auto& level : island.walls)
    for (const auto& path : level) f(path);
  for (const auto* group : {&island.gap_fill, &island.skin, &island.infill})
    for (const auto& path : *group) f(path);
}

}  // namespace

void PathOrder::order_loops(std::vector<ExtrusionPath>& loops, Point2& position,
                            std::vector<ExtrusionPath>& out) {
  std::vector<Box2> boxes;
  std::vector<std::size_t> open;
  for (std::size_t i = 0; i < loops.size(); ++i) {
    boxes.push_back(box_of(loops[i]));
    open.push_back(i);
  }
  while (!open.empty()) {
    const auto next = pick_nearest(open, boxes, position,
                                   [&](std::size_t i) { return nearest2(loops[i], position); });
    open.erase(std::find(open.begin(), open.end(), next));
    emit_loop(std::move(loops[next]), position, out);
  }
}

void PathOrder::order_lines(std::vector<ExtrusionPath>& lines, Point2& position,
                            std::vector<ExtrusionPath>& out) {
  // Greedy nearest end; lines arrive sorted by scan line, so for large sets a window after the
  // first unprinted line keeps the search short without losing the back-and-forth pattern.
  const std::size_t n = lines.size();
  std::vector<bool> done(n, false);
  std::size_t first_open = 0;
  for (std::size_t step = 0; step < n; ++step) {
    while (first_open < n && done[first_open]) ++first_open;
    std::size_t best_line = first_open;
    bool reverse = false;
    double best = infinity;
    const std::size_t window_end = n > 2000 ? std::min(n, first_open + 400) : n;
    for (std::size_t i = first_open; i < window_end; ++i) {
      if (done[i] || lines[i].points.empty()) continue;
      if (lines[i].closed) {  // a gap-fill loop among lines: entered at its nearest vertex
        const double d = nearest2(lines[i], position);
        if (d < best) {
          best = d;
          best_line = i;
        }
        continue;
      }
      const double a = distance2(lines[i].points.front(), position);
      const double b = distance2(lines[i].points.back(), position);
      if (a < best) {
        best = a;
        best_line = i;
        reverse = false;
      }
      if (b < best) {
        best = b;
        best_line = i;
        reverse = true;
      }
    }
    done[best_line] = true;
    ExtrusionPath& line = lines[best_line];
    if (line.closed) {
      emit_loop(std::move(line), position, out);
      continue;
    }
    if (reverse) std::reverse(line.points.begin(), line.points.end());
    if (!line.points.empty()) position = line.points.back();
    out.push_back(std::move(line));
  }
}

std::vector<ExtrusionPath> PathOrder::order(std::vector<IslandToolpaths>&& islands,
                                            Point2& position) {
  std::vector<ExtrusionPath> out;
  std::vector<Box2> boxes(islands.size());
  std::vector<std::size_t> open;
  for (std::size_t i = 0; i < islands.size(); ++i) {
    for_each_path(islands[i], [&](const ExtrusionPath& path) { boxes[i].add(box_of(path)); });
    open.push_back(i);
  }
  while (!open.empty()) {
    const auto next = pick_nearest(open, boxes, position, [&](std::size_t i) {
      double best = infinity;
      for_each_path(islands[i], [&](const ExtrusionPath& path) {
        best = std::min(best, nearest2(path, position));
      });
      return best;
    });
    open.erase(std::find(open.begin(), open.end(), next));
    IslandToolpaths& island = islands[next];
    const std::size_t first = out.size();
    WallForest(island.walls).emit(position, out);
    order_lines(island.gap_fill, position, out);
    order_lines(island.skin, position, out);
    order_lines(island.infill, position, out);
    // Travel between the paths of one island that stays over it needs no retraction.
    const TravelArea area(island.outline);
    for (std::size_t i = first + 1; i < out.size(); ++i) {
      const auto& from = out[i - 1];
      const Point2& end = from.closed ? from.points.front() : from.points.back();
      out[i].travel_inside = area.contains_segment(end, out[i].points.front());
    }
  }
  return out;
}

}  // namespace zipfab::geometry

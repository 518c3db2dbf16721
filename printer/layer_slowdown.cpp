#include "printer/layer_slowdown.hpp"

#include <algorithm>
#include <cmath>

namespace zipfab::printer {

double LayerSlowdown::speed(double feature_mm_s, double min_mm_s) const {
  return std::min(std::max(feature_mm_s * cooling, std::min(feature_mm_s, min_mm_s)),
                  feature_mm_s * link);
}

LayerSlowdown LayerSlowdown::of(const geometry::LayerToolpaths& layer,
                                const std::function<double(std::size_t)>& speed_of,
                                const std::function<std::size_t(std::size_t)>& moves_of,
                                const Rules& rules) {
  double extrude_s = 0, travel_mm = 0, lines = 3;  // Z move, G92 E0, fan or temperature
  const geometry::Point2* end = nullptr;
  for (std::size_t index = 0; index < layer.paths.size(); ++index) {
    const auto& path = layer.paths[index];
    const auto& points = path.points;
    if (points.size() < 2) continue;
    double length = 0;
    for (std::size_t i = 1; i < points.size(); ++i)
      length += std::hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
    if (path.closed && points.size() >= 3)
      length += std::hypot(points.front().x - points.back().x, points.front().y - points.back().y);
    extrude_s += length / speed_of(index);
    lines += static_cast<double>(moves_of(index)) + 3;  // moves, travel, retract, unretract
    if (end != nullptr)
      travel_mm += std::hypot(points.front().x - end->x, points.front().y - end->y);
    end = path.closed ? &points.front() : &points.back();
  }
  LayerSlowdown out;
  if (extrude_s <= 0) return out;
  const double travel_s = travel_mm / rules.travel_speed_mm_s;
  if (rules.min_layer_time_s > 0 && extrude_s + travel_s < rules.min_layer_time_s)
    out.cooling = extrude_s / (rules.min_layer_time_s - travel_s);
  if (rules.link_lines_s > 0) {
    const double link_s = lines / rules.link_lines_s;
    if (extrude_s + travel_s < link_s) out.link = extrude_s / std::max(link_s - travel_s, 1e-9);
  }
  return out;
}

}  // namespace zipfab::printer

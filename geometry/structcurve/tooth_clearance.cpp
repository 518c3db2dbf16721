#include "geometry/structcurve/tooth_clearance.hpp"

#include <cmath>
#include <limits>

namespace zipfab::geometry::structcurve {

using ClipperLib::Paths;

void ToothClearance::apply(FlatChain& flat, double tolerance, int window) {
  auto& teeth = flat.teeth();
  // A hair over the tolerance: round offsets are polygons inside the true circle.
  const double grow = tolerance + 0.005;
  const std::size_t slabs = teeth.empty() ? 0 : teeth.front().slabs.size();
  std::vector<std::vector<Paths>> grown(teeth.size());
  std::vector<Box2> boxes(teeth.size());
  for (std::size_t i = 0; i < teeth.size(); ++i) {
    boxes[i] = poly::bounds(teeth[i].footprint());
    for (std::size_t k = 0; k < slabs; ++k) {
      std::vector<Paths> cut;
      for (std::size_t j = i >= static_cast<std::size_t>(window) ? i - window : 0; j < i; ++j)
        if (boxes[j].overlaps(boxes[i], grow + 0.01)) cut.push_back(grown[j][k]);
      Paths mine = poly::to_paths(teeth[i].slabs[k]);
      if (!cut.empty()) mine = poly::simplified(poly::subtract(mine, poly::unite_all(cut)), 0.001);
      teeth[i].slabs[k] = poly::to_polygons(mine);
    }
    teeth[i].update_outline();
    for (std::size_t k = 0; k < slabs; ++k)
      grown[i].push_back(poly::offset(poly::to_paths(teeth[i].slabs[k]), grow));
    boxes[i] = poly::bounds(teeth[i].footprint());
  }
}

double ToothClearance::min_neighbour_distance(const std::vector<const FlatTooth*>& teeth,
                                              int window) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < teeth.size(); ++a)
    for (std::size_t b = a + 1; b < teeth.size(); ++b) {
      if (std::abs(teeth[a]->index - teeth[b]->index) > window) continue;
      for (std::size_t k = 0; k < teeth[a]->slabs.size(); ++k)
        best = std::min(best, poly::distance(teeth[a]->slabs[k], teeth[b]->slabs[k]));
    }
  return best;
}

}  // namespace zipfab::geometry::structcurve

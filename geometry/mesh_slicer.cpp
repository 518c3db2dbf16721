#include "geometry/mesh_slicer.hpp"

#include <algorithm>
#include <numeric>

namespace zipfab::geometry {

namespace {

// Points closer than this to the line through their neighbours are dropped (fine tessellation).
constexpr double clean_distance_mm = 0.002;
// Loops of smaller area are noise of the cut (mm²).
constexpr double min_loop_area_mm2 = 1e-6;

void collect_islands(const ClipperLib::PolyNode& node, std::vector<Island>& out) {
  for (const ClipperLib::PolyNode* child : node.Childs) {
    // Children of the root and of holes are outer contours.
    Island island{child->Contour};
    for (const ClipperLib::PolyNode* hole : child->Childs) island.push_back(hole->Contour);
    out.push_back(std::move(island));
    for (const ClipperLib::PolyNode* hole : child->Childs) collect_islands(*hole, out);
  }
}

}  // namespace

std::vector<Island> islands_of(const ClipperLib::Paths& contours) {
  ClipperLib::Clipper clipper;
  clipper.AddPaths(contours, ClipperLib::ptSubject, true);
  ClipperLib::PolyTree tree;
  clipper.Execute(ClipperLib::ctUnion, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  std::vector<Island> islands;
  collect_islands(tree, islands);
  return islands;
}

ClipperLib::Paths flatten(const std::vector<Island>& islands) {
  ClipperLib::Paths out;
  for (const auto& island : islands) out.insert(out.end(), island.begin(), island.end());
  return out;
}

MeshSlicer::PlaneBuckets MeshSlicer::bucket_triangles(const std::vector<double>& z_sorted) const {
  const auto& vertices = mesh_.vertices();
  const auto& triangles = mesh_.triangles();
  const std::size_t plane_count = z_sorted.size();
  auto plane_range = [&](const Triangle& tri) {
    const double a = vertices[tri[0]].z, b = vertices[tri[1]].z, c = vertices[tri[2]].z;
    const double lo = std::min({a, b, c}), hi = std::max({a, b, c});
    const auto first = std::upper_bound(z_sorted.begin(), z_sorted.end(), lo) - z_sorted.begin();
    const auto last = std::upper_bound(z_sorted.begin(), z_sorted.end(), hi) - z_sorted.begin();
    return std::pair<std::size_t, std::size_t>(first, last);  // planes [first, last)
  };
  PlaneBuckets buckets;
  buckets.start.assign(plane_count + 1, 0);
  for (const auto& tri : triangles) {
    const auto [first, last] = plane_range(tri);
    for (auto p = first; p < last; ++p) ++buckets.start[p + 1];
  }
  for (std::size_t p = 0; p < plane_count; ++p) buckets.start[p + 1] += buckets.start[p];
  buckets.triangles.resize(buckets.start.back());
  std::vector<std::uint32_t> fill(buckets.start.begin(), buckets.start.end() - 1);
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    const auto [first, last] = plane_range(triangles[t]);
    for (auto p = first; p < last; ++p) buckets.triangles[fill[p]++] = t;
  }
  return buckets;
}

bool MeshSlicer::walk_loop(std::uint32_t first, double z, std::uint32_t mark,
                           std::vector<std::uint32_t>& stamp, double dx, double dy,
                           ClipperLib::Path& loop) const {
  const auto& vertices = mesh_.vertices();
  const auto& triangles = mesh_.triangles();
  loop.clear();
  std::uint32_t current = first;
  for (;;) {
    stamp[current] = mark;
    const Triangle& tri = triangles[current];
    // The exit edge runs from a vertex below the plane to one on or above it; the walk follows
    // the mesh's orientation, so outer contours come out counter-clockwise.
    int k = 0;
    for (; k < 3; ++k)
      if (vertices[tri[k]].z < z && vertices[tri[(k + 1) % 3]].z >= z) break;
    if (k == 3) return false;  // cannot happen for a crossing triangle
    const Vec3& a = vertices[tri[k]];
    const Vec3& b = vertices[tri[(k + 1) % 3]];
    const double s = (z - a.z) / (b.z - a.z);
    loop.emplace_back(to_units(a.x + s * (b.x - a.x) + dx), to_units(a.y + s * (b.y - a.y) + dy));
    const std::int32_t next = topology_.neighbour(current, k);
    if (next == MeshTopology::none) return false;
    current = static_cast<std::uint32_t>(next);
    if (current == first) return true;
    if (stamp[current] == mark) return false;  // joined another loop: the mesh is broken here
  }
}

std::vector<std::vector<Island>> MeshSlicer::slice(const std::vector<double>& heights, double dx,
                                                   double dy) const {
  const std::size_t plane_count = heights.size();
  std::vector<std::vector<Island>> result(plane_count);
  if (plane_count == 0) return result;

  std::vector<std::size_t> order(plane_count);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return heights[a] < heights[b]; });
  std::vector<double> z_sorted(plane_count);
  for (std::size_t i = 0; i < plane_count; ++i) z_sorted[i] = heights[order[i]];
  const PlaneBuckets buckets = bucket_triangles(z_sorted);

  std::vector<std::uint32_t> stamp(mesh_.triangles().size(), 0);  // plane + 1 once cut there
  ClipperLib::Path loop;
  ClipperLib::Paths loops;
  const double clean_units = clean_distance_mm * units_per_mm;
  const double min_area_units = min_loop_area_mm2 * units_per_mm * units_per_mm;
  for (std::size_t p = 0; p < plane_count; ++p) {
    const auto mark = static_cast<std::uint32_t>(p + 1);
    loops.clear();
    for (std::uint32_t i = buckets.start[p]; i < buckets.start[p + 1]; ++i) {
      const std::uint32_t first = buckets.triangles[i];
      if (stamp[first] == mark) continue;
      if (!walk_loop(first, z_sorted[p], mark, stamp, dx, dy, loop) || loop.size() < 3) continue;
      ClipperLib::CleanPolygon(loop, clean_units);
      if (loop.size() < 3 || std::abs(ClipperLib::Area(loop)) < min_area_units) continue;
      loops.push_back(loop);
    }
    result[order[p]] = islands_of(loops);
  }
  return result;
}

ClipperLib::Paths MeshSlicer::slice_at(double height, double dx, double dy) const {
  return flatten(slice({height}, dx, dy).front());
}

}  // namespace zipfab::geometry

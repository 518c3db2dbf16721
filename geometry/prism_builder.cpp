#include "geometry/prism_builder.hpp"

#include "geometry/polygon_triangulator.hpp"

namespace zipfab::geometry {

namespace {

void add_shell(TriangleMesh& mesh, const Polygon2& outer, const std::vector<Polygon2>& holes,
               double w0, double w1, const PrismBuilder::Map& map) {
  std::vector<const Polygon2*> contours = {&outer};
  for (const auto& hole : holes) contours.push_back(&hole);
  std::size_t count = 0;
  for (const auto* c : contours) count += c->size();
  const auto base = static_cast<std::uint32_t>(mesh.vertex_count());
  for (const auto* c : contours)
    for (const auto& p : *c) mesh.add_vertex(map(p, w0));
  for (const auto* c : contours)
    for (const auto& p : *c) mesh.add_vertex(map(p, w1));
  const auto top = static_cast<std::uint32_t>(count);
  for (const auto& t : PolygonTriangulator::triangulate(outer, holes)) {
    mesh.add_triangle(base + t[0], base + t[2], base + t[1]);  // bottom faces down
    mesh.add_triangle(base + top + t[0], base + top + t[1], base + top + t[2]);
  }
  std::uint32_t start = 0;
  for (const auto* c : contours) {
    const auto n = static_cast<std::uint32_t>(c->size());
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t a = base + start + k, b = base + start + (k + 1) % n;
      mesh.add_triangle(a, b, b + top);
      mesh.add_triangle(a, b + top, a + top);
    }
    start += n;
  }
}

}  // namespace

void PrismBuilder::add(TriangleMesh& mesh, const Polygons2& polygons, double w0, double w1,
                       const Map& map) {
  if (polygons.empty()) return;
  ClipperLib::Clipper clipper;
  clipper.AddPaths(poly::to_paths(polygons), ClipperLib::ptSubject, true);
  ClipperLib::PolyTree tree;
  clipper.Execute(ClipperLib::ctUnion, tree, ClipperLib::pftNonZero, ClipperLib::pftNonZero);
  // Walk outers (and islands inside holes, which are outers again).
  std::vector<const ClipperLib::PolyNode*> stack;
  for (const auto* child : tree.Childs) stack.push_back(child);
  while (!stack.empty()) {
    const ClipperLib::PolyNode* node = stack.back();
    stack.pop_back();
    if (node->IsHole()) continue;
    if (node->Contour.size() < 3) continue;
    const Polygon2 outer = poly::to_polygons({node->Contour}).front();
    std::vector<Polygon2> holes;
    for (const auto* hole : node->Childs) {
      if (hole->Contour.size() >= 3) holes.push_back(poly::to_polygons({hole->Contour}).front());
      for (const auto* island : hole->Childs) stack.push_back(island);
    }
    add_shell(mesh, outer, holes, w0, w1, map);
  }
}

void PrismBuilder::add_flat(TriangleMesh& mesh, const Polygons2& polygons, double z0, double z1) {
  add(mesh, polygons, z0, z1, [](Point2 p, double w) { return Vec3{p.x, p.y, w}; });
}

}  // namespace zipfab::geometry

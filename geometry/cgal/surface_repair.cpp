// One of the few translation units that include CGAL (geometry/CMakeLists.txt): the repair steps
// that need connectivity. MeshRepair has welded the soup and removed degenerate and duplicate
// facets before it comes here.
#include "geometry/cgal/surface_repair.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "geometry/mesh_check.hpp"

namespace zipfab::geometry {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Surface = CGAL::Surface_mesh<Point>;
using Face = Surface::Face_index;
using Halfedge = Surface::Halfedge_index;
using Polygon = std::array<std::size_t, 3>;
namespace pmp = CGAL::Polygon_mesh_processing;

constexpr double pi = 3.14159265358979323846;
// Filling searches a triangulation of the hole's border: fast for the holes a tessellation
// leaves (a few edges), cubic in the worst case, so a border of thousands of tiny edges is
// refused rather than filled for minutes.
constexpr std::size_t max_hole_edges = 1000;

std::string name_of(const TriangleMesh& mesh) {
  return mesh.source().empty() ? std::string("mesh") : mesh.source();
}

// Facets whose winding at the end differs from the file's, by the positions of their corners
// (orientation appends copies of points at non-manifold vertices, stitching merges them, so
// indices do not tell). Face i of the surface is polygon i of the soup; filled holes come after.
std::size_t facets_turned(const Surface& surface, const std::vector<Point>& points,
                          const std::vector<Polygon>& as_read) {
  std::size_t turned = 0;
  for (std::size_t i = 0; i < as_read.size(); ++i) {
    const Face f(static_cast<Surface::size_type>(i));
    if (surface.is_removed(f)) continue;
    std::array<Point, 3> p;
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(surface.halfedge(f), surface))
      p[k++] = surface.point(v);
    for (k = 0; k < 3; ++k) {
      if (p[k] != points[as_read[i][0]]) continue;
      turned += p[(k + 1) % 3] != points[as_read[i][1]];
      break;
    }
  }
  return turned;
}

struct Hole {
  Halfedge border;
  double perimeter_mm = 0;
  std::size_t edges = 0;
};

std::vector<Hole> holes_of(Surface& surface) {
  std::vector<Halfedge> cycles;
  pmp::extract_boundary_cycles(surface, std::back_inserter(cycles));
  std::vector<Hole> holes;
  for (const Halfedge h : cycles) {
    Hole hole{h};
    for (const Halfedge e : CGAL::halfedges_around_face(h, surface)) {
      hole.perimeter_mm += std::sqrt(CGAL::squared_distance(surface.point(surface.source(e)),
                                                            surface.point(surface.target(e))));
      ++hole.edges;
    }
    holes.push_back(hole);
  }
  return holes;
}

// Refuses what cannot be closed safely; fills the rest.
void fill_holes(Surface& surface, const TriangleMesh& soup, bool soup_was_manifold,
                double max_hole_perimeter_mm, SurfaceRepairResult& result) {
  const auto holes = holes_of(surface);
  if (holes.empty()) return;
  std::size_t border_edges = 0;
  const Hole* largest = &holes.front();
  std::size_t largest_edges = 0;
  for (const auto& hole : holes) {
    border_edges += hole.edges;
    if (hole.perimeter_mm > largest->perimeter_mm) largest = &hole;
    largest_edges = std::max(largest_edges, hole.edges);
  }
  if (largest->perimeter_mm <= max_hole_perimeter_mm && largest_edges > max_hole_edges)
    throw MeshError(fmt::format(
        "{}: open mesh: a hole of {} edges is more than the {} zipfab fills (its perimeter is "
        "{:.2f} mm)",
        name_of(soup), largest_edges, max_hole_edges, largest->perimeter_mm));
  if (largest->perimeter_mm > max_hole_perimeter_mm) {
    if (!soup_was_manifold)
      throw MeshError(fmt::format(
          "{}: non-manifold mesh: edges shared by more than two triangles, which orientation "
          "cannot resolve, leave the surface open ({} border edges after stitching; largest "
          "opening {:.2f} mm around)",
          name_of(soup), border_edges, largest->perimeter_mm));
    throw MeshError(fmt::format(
        "{}: open mesh: a hole of {:.2f} mm perimeter ({} edges) is larger than "
        "repair_max_hole_perimeter ({:g} mm); {} hole{} in all, the surface must be closed",
        name_of(soup), largest->perimeter_mm, largest->edges, max_hole_perimeter_mm, holes.size(),
        holes.size() == 1 ? "" : "s"));
  }
  for (const auto& hole : holes) {
    std::vector<Face> patch;
    std::vector<Surface::Vertex_index> added;
    pmp::triangulate_refine_and_fair_hole(surface, hole.border, std::back_inserter(patch),
                                          std::back_inserter(added));
    if (patch.empty())
      throw MeshError(
          fmt::format("{}: open mesh: a hole of {:.2f} mm perimeter ({} edges) "
                      "cannot be filled (it crosses itself)",
                      name_of(soup), hole.perimeter_mm, hole.edges));
    ++result.holes_filled;
    result.hole_facets += patch.size();
  }
}

// One connected piece of the surface: its facets, signed volume and box.
struct Body {
  std::vector<Face> faces;
  double volume_mm3 = 0;
  CGAL::Bbox_3 box;
  Point probe;  // a corner, to ask which bodies contain this one
};

std::vector<Body> bodies_of(Surface& surface) {
  auto piece = surface.add_property_map<Face, std::size_t>("f:piece").first;
  const std::size_t count = pmp::connected_components(surface, piece);
  std::vector<Body> bodies(count);
  for (const Face f : surface.faces()) {
    Body& body = bodies[piece[f]];
    std::array<Point, 3> p;
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(surface.halfedge(f), surface))
      p[k++] = surface.point(v);
    if (body.faces.empty()) body.probe = p[0];
    body.faces.push_back(f);
    body.volume_mm3 +=
        CGAL::scalar_product(p[0] - CGAL::ORIGIN,
                             CGAL::cross_product(p[1] - CGAL::ORIGIN, p[2] - CGAL::ORIGIN)) /
        6;
    body.box += p[0].bbox() + p[1].bbox() + p[2].bbox();
  }
  surface.remove_property_map(piece);
  return bodies;
}

// The winding number of a closed body around p: ±1 inside, 0 outside (the sum of the solid
// angles of its facets, Van Oosterom and Strackee's formula).
double winding_number(const Surface& surface, const Body& body, const Point& p) {
  double solid_angle = 0;
  for (const Face f : body.faces) {
    std::array<Kernel::Vector_3, 3> r;
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(surface.halfedge(f), surface))
      r[k++] = surface.point(v) - p;
    const double la = std::sqrt(r[0].squared_length()), lb = std::sqrt(r[1].squared_length()),
                 lc = std::sqrt(r[2].squared_length());
    const double numerator = CGAL::scalar_product(r[0], CGAL::cross_product(r[1], r[2]));
    const double denominator =
        la * lb * lc + (r[0] * r[1]) * lc + (r[0] * r[2]) * lb + (r[1] * r[2]) * la;
    solid_angle += 2 * std::atan2(numerator, denominator);
  }
  return solid_angle / (4 * pi);
}

bool box_inside(const CGAL::Bbox_3& inner, const CGAL::Bbox_3& outer) {
  return inner.xmin() >= outer.xmin() && inner.ymin() >= outer.ymin() &&
         inner.zmin() >= outer.zmin() && inner.xmax() <= outer.xmax() &&
         inner.ymax() <= outer.ymax() && inner.zmax() <= outer.zmax();
}

// Turns out every outermost body that faces in, with the bodies inside it: the file's own
// orientation of a nested body against its container (cavity or overlap) is kept.
void orient_bodies(Surface& surface) {
  auto bodies = bodies_of(surface);
  const bool any_inward =
      std::any_of(bodies.begin(), bodies.end(), [](const Body& b) { return b.volume_mm3 < 0; });
  if (!any_inward) return;
  const std::size_t n = bodies.size();
  std::vector<std::vector<std::size_t>> containers(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i != j && box_inside(bodies[i].box, bodies[j].box) &&
          std::abs(winding_number(surface, bodies[j], bodies[i].probe)) > 0.5)
        containers[i].push_back(j);
  std::vector<bool> flip(n, false);
  for (std::size_t j = 0; j < n; ++j) {
    if (!containers[j].empty() || bodies[j].volume_mm3 >= 0) continue;
    flip[j] = true;
    for (std::size_t i = 0; i < n; ++i)
      if (std::find(containers[i].begin(), containers[i].end(), j) != containers[i].end())
        flip[i] = true;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (flip[i]) pmp::reverse_face_orientations(bodies[i].faces, surface);
}

TriangleMesh to_triangle_mesh(const Surface& surface, const std::string& source) {
  TriangleMesh mesh(source);
  mesh.reserve(surface.number_of_vertices(), surface.number_of_faces());
  std::vector<std::uint32_t> index(surface.num_vertices(), UINT32_MAX);
  for (const Face f : surface.faces()) {
    std::array<std::uint32_t, 3> corner{};
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(surface.halfedge(f), surface)) {
      if (index[v] == UINT32_MAX) {
        const Point& p = surface.point(v);
        index[v] = mesh.add_vertex({p.x(), p.y(), p.z()});
      }
      corner[k++] = index[v];
    }
    mesh.add_triangle(corner[0], corner[1], corner[2]);
  }
  return mesh;
}

}  // namespace

SurfaceRepairResult SurfaceRepair::repair(const TriangleMesh& soup, double max_hole_perimeter_mm) {
  try {
    return repair_soup(soup, max_hole_perimeter_mm);
  } catch (const CGAL::Failure_exception& failure) {
    // A soup CGAL's preconditions refuse is a mesh that cannot be repaired, not a crash.
    throw MeshError(
        fmt::format("{}: cannot be repaired: CGAL refused it ({})", name_of(soup),
                    failure.message().empty() ? failure.expression() : failure.message()));
  }
}

SurfaceRepairResult SurfaceRepair::repair_soup(const TriangleMesh& soup,
                                               double max_hole_perimeter_mm) {
  SurfaceRepairResult result;
  std::vector<Point> points;
  points.reserve(soup.vertex_count());
  for (const auto& v : soup.vertices()) points.emplace_back(v.x, v.y, v.z);
  std::vector<Polygon> polygons;
  polygons.reserve(soup.triangle_count());
  for (const auto& t : soup.triangles()) polygons.push_back({t[0], t[1], t[2]});

  // Consistent orientation across every manifold edge; points are split where more than two
  // facets meet, so the soup becomes a polygon mesh.
  const auto as_read = polygons;
  const bool manifold = pmp::orient_polygon_soup(points, polygons);
  if (!pmp::is_polygon_soup_a_polygon_mesh(polygons))
    throw MeshError(fmt::format(
        "{}: non-manifold mesh: its facets cannot be oriented into one surface", name_of(soup)));
  Surface surface;
  pmp::polygon_soup_to_polygon_mesh(points, polygons, surface);

  result.stitched_edges = pmp::stitch_borders(surface);
  fill_holes(surface, soup, manifold, max_hole_perimeter_mm, result);
  if (!CGAL::is_closed(surface))
    throw MeshError(
        fmt::format("{}: open mesh: still open after stitching and filling holes", name_of(soup)));
  orient_bodies(surface);
  result.reoriented_facets = facets_turned(surface, points, as_read);
  result.self_intersecting = pmp::does_self_intersect(surface);
  result.mesh = to_triangle_mesh(surface, soup.source());
  return result;
}

}  // namespace zipfab::geometry

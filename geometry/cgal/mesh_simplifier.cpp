// One of the few translation units that include CGAL (see geometry/CMakeLists.txt).
#include "geometry/cgal/mesh_simplifier.hpp"

// GCC 12 sees the Eigen 4×4 quadrics CGAL keeps per vertex as maybe uninitialised when copying them
// into the property map (a false positive inside Eigen); -Werror would stop the build.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "core/input_error.hpp"
#include "geometry/cgal/welded_surface.hpp"

namespace zipfab::geometry {

namespace {

using cgal::Kernel;
using cgal::Point;
using cgal::Surface;
namespace sms = CGAL::Surface_mesh_simplification;

// A TriangleMesh may hold one vertex per facet corner: weld first, as MeshSolid does, so that the
// surface is connected and can be checked for being closed.
Surface closed_surface(const TriangleMesh& mesh) {
  Surface surface = cgal::welded_surface_or_throw(mesh);
  if (!CGAL::is_closed(surface))
    throw InputError(
        cgal::mesh_name(mesh) +
        ": the mesh is not closed (it has boundary edges); a scaffold needs a closed surface");
  return surface;
}

// Edge_count_stop_predicate counts edges; the target is in vertices, which the surface itself
// counts (collapsed vertices are marked removed), whatever its genus.
class VertexCountStop {
 public:
  VertexCountStop(const Surface& surface, std::size_t target_vertices)
      : surface_(surface), target_vertices_(target_vertices) {}

  template <typename Cost, typename Profile>
  bool operator()(const Cost& /*cost*/, const Profile& /*profile*/, std::size_t /*initial*/,
                  std::size_t /*current*/) const {
    return surface_.number_of_vertices() <= target_vertices_;
  }

 private:
  const Surface& surface_;
  std::size_t target_vertices_;
};

SimplifiedMesh to_simplified(Surface& surface) {
  SimplifiedMesh result;
  auto index = surface.add_property_map<Surface::Vertex_index, int>("v:zipfab_index", -1).first;
  for (const Surface::Vertex_index v : surface.vertices()) {
    index[v] = static_cast<int>(result.vertices_mm.size());
    const Point& p = surface.point(v);
    result.vertices_mm.push_back({p.x(), p.y(), p.z()});
  }
  for (const Surface::Edge_index e : surface.edges()) {
    int a = index[surface.vertex(e, 0)];
    int b = index[surface.vertex(e, 1)];
    if (a > b) std::swap(a, b);
    result.edges.emplace_back(a, b);
  }
  std::sort(result.edges.begin(), result.edges.end());
  for (const Surface::Face_index f : surface.faces()) {
    std::array<int, 3> corners{};
    int k = 0;
    for (const Surface::Vertex_index v : CGAL::vertices_around_face(surface.halfedge(f), surface))
      if (k < 3) corners[k++] = index[v];
    result.triangles.push_back(corners);
  }
  return result;
}

}  // namespace

SimplifiedMesh simplify_to_vertices(const TriangleMesh& mesh, std::size_t target_vertices) {
  if (target_vertices < 4)
    throw InputError(fmt::format(
        "{}: the target of {} vertices is under 4, the fewest a closed surface can have",
        cgal::mesh_name(mesh), target_vertices));
  Surface surface = closed_surface(mesh);
  if (surface.number_of_vertices() > target_vertices) {
    sms::GarlandHeckbert_plane_policies<Surface, Kernel> policies(surface);
    const VertexCountStop stop(surface, target_vertices);
    sms::edge_collapse(
        surface, stop,
        CGAL::parameters::get_cost(policies.get_cost()).get_placement(policies.get_placement()));
  }
  return to_simplified(surface);
}

}  // namespace zipfab::geometry

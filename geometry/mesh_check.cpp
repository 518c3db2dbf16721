#include "geometry/mesh_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "profiles/settings.hpp"

namespace zipfab::geometry {

BuildVolume BuildVolume::from(const profiles::Settings& settings) {
  return {settings.get(profiles::key::bed_width), settings.get(profiles::key::bed_depth),
          settings.get(profiles::key::bed_margin), settings.get(profiles::key::max_height)};
}

namespace {

// Zero area, up to float precision: |cross| tiny against the longest edge squared. STL
// coordinates are floats, so anything below ~1e-7 relative is round-off of a zero.
bool zero_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
  const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
  const double wx = c.x - b.x, wy = c.y - b.y, wz = c.z - b.z;
  const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const double cross = std::sqrt(nx * nx + ny * ny + nz * nz);
  const double longest = std::max(
      {ux * ux + uy * uy + uz * uz, vx * vx + vy * vy + vz * vz, wx * wx + wy * wy + wz * wz});
  return longest == 0 || cross <= 1e-9 * longest;
}

std::string name_of(const TriangleMesh& mesh) {
  return mesh.source().empty() ? std::string("mesh") : mesh.source();
}

}  // namespace

bool MeshCheck::degenerate(const TriangleMesh& mesh, std::size_t triangle) {
  const auto& tri = mesh.triangles()[triangle];
  const auto& v = mesh.vertices();
  return tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
         zero_area(v[tri[0]], v[tri[1]], v[tri[2]]);
}

MeshReport MeshCheck::inspect(const TriangleMesh& mesh, const MeshTopology& topology) {
  MeshReport report;
  report.triangles = mesh.triangle_count();
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    if (degenerate(mesh, t)) {
      if (report.degenerate_triangles++ == 0)
        report.first_degenerate = static_cast<std::int64_t>(t);
    }
  }
  report.boundary_edges = topology.boundary_edges();
  report.non_manifold_edges = topology.non_manifold_edges();
  report.inconsistent_edges = topology.inconsistent_edges();
  report.volume = mesh.signed_volume();
  const auto box = mesh.bounding_box();
  report.size_x = box.max_x - box.min_x;
  report.size_y = box.max_y - box.min_y;
  report.size_z = box.max_z - box.min_z;
  return report;
}

void MeshCheck::check(const TriangleMesh& mesh, const MeshTopology& topology,
                      const BuildVolume& volume) {
  const std::string name = name_of(mesh);
  if (mesh.empty()) throw MeshError(fmt::format("{}: empty mesh: it has no triangles", name));
  const MeshReport r = inspect(mesh, topology);
  if (r.degenerate_triangles > 0)
    throw MeshError(fmt::format("{}: degenerate mesh: {} zero-area triangle{} (first: triangle {})",
                                name, r.degenerate_triangles,
                                r.degenerate_triangles == 1 ? "" : "s", r.first_degenerate));
  if (r.boundary_edges > 0)
    throw MeshError(
        fmt::format("{}: open mesh: {} boundary edge{} (edges used by only one triangle, first at "
                    "triangle {}); "
                    "the surface must be closed",
                    name, r.boundary_edges, r.boundary_edges == 1 ? "" : "s",
                    topology.first_boundary_triangle()));
  if (r.non_manifold_edges > 0)
    throw MeshError(fmt::format(
        "{}: non-manifold mesh: {} edge{} shared by more than two triangles (first at triangle {})",
        name, r.non_manifold_edges, r.non_manifold_edges == 1 ? "" : "s",
        topology.first_non_manifold_triangle()));
  if (r.inconsistent_edges > 0)
    throw MeshError(fmt::format(
        "{}: non-manifold mesh: inconsistent orientation between neighbouring triangles at {} "
        "edge{} (first at triangle {})",
        name, r.inconsistent_edges, r.inconsistent_edges == 1 ? "" : "s",
        topology.first_inconsistent_triangle()));
  if (r.volume < 0)
    throw MeshError(fmt::format(
        "{}: inside-out mesh: signed volume {:.3f} mm³ is negative (all triangles face inward)",
        name, r.volume));
  if (r.volume == 0)
    throw MeshError(fmt::format("{}: degenerate mesh: it encloses no volume", name));
  if (r.size_x > volume.usable_width() + 1e-9 || r.size_y > volume.usable_depth() + 1e-9 ||
      r.size_z > volume.max_height + 1e-9)
    throw MeshError(fmt::format(
        "{}: part larger than the bed: {:.2f} × {:.2f} × {:.2f} mm does not fit the usable "
        "{:.2f} × {:.2f} × {:.2f} mm (bed {:g} × {:g} mm minus 2 × {:g} mm margin, max height {:g} "
        "mm)",
        name, r.size_x, r.size_y, r.size_z, volume.usable_width(), volume.usable_depth(),
        volume.max_height, volume.bed_width, volume.bed_depth, volume.bed_margin,
        volume.max_height));
}

void MeshCheck::check(const TriangleMesh& mesh, const BuildVolume& volume) {
  const MeshTopology topology(mesh);
  check(mesh, topology, volume);
}

}  // namespace zipfab::geometry

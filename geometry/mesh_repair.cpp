#include "geometry/mesh_repair.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <unordered_set>

#include "geometry/cgal/surface_repair.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_reader.hpp"
#include "geometry/mesh_topology.hpp"
#include "geometry/mesh_weld.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry {

namespace {

struct TripleHash {
  std::size_t operator()(const std::array<std::uint32_t, 3>& t) const {
    return (std::size_t{t[0]} * 0x9E3779B97F4A7C15ull) ^
           (std::size_t{t[1]} * 0xC2B2AE3D27D4EB4Full) ^
           (std::size_t{t[2]} * 0x165667B19E3779F9ull);
  }
};

// Drops degenerate facets and every repeat of a facet's three corners (in either orientation:
// the first one read is kept, orientation comes later).
TriangleMesh without_bad_facets(const TriangleMesh& mesh, RepairReport& report) {
  TriangleMesh out(mesh.source());
  out.reserve(mesh.vertex_count(), mesh.triangle_count());
  for (const auto& v : mesh.vertices()) out.add_vertex(v);
  std::unordered_set<std::array<std::uint32_t, 3>, TripleHash> seen;
  seen.reserve(mesh.triangle_count());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    if (MeshCheck::degenerate(mesh, t)) {
      ++report.degenerate_facets;
      continue;
    }
    auto key = mesh.triangles()[t];
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) {
      ++report.duplicate_facets;
      continue;
    }
    const auto& tri = mesh.triangles()[t];
    out.add_triangle(tri[0], tri[1], tri[2]);
  }
  return out;
}

std::string name_of(const TriangleMesh& mesh) {
  return mesh.source().empty() ? std::string("mesh") : mesh.source();
}

}  // namespace

RepairOptions RepairOptions::from(const profiles::Settings& settings) {
  RepairOptions options;
  options.repair = settings.get(profiles::key::repair_part);
  options.weld_tolerance_mm = settings.get(profiles::key::repair_weld_tolerance);
  options.max_hole_perimeter_mm = settings.get(profiles::key::repair_max_hole_perimeter);
  return options;
}

RepairedMesh MeshRepair::load(const std::string& path, const RepairOptions& options) {
  std::vector<std::string> file_fixes;
  auto mesh = MeshReader::read(path, &file_fixes);
  auto result = repair(std::move(mesh), options);
  result.report.file_fixes = std::move(file_fixes);
  return result;
}

bool MeshRepair::sound(const TriangleMesh& mesh) {
  const MeshTopology topology(mesh);
  if (topology.boundary_edges() + topology.non_manifold_edges() + topology.inconsistent_edges() > 0)
    return false;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    if (MeshCheck::degenerate(mesh, t)) return false;
  return mesh.signed_volume() > 0;
}

RepairedMesh MeshRepair::repair(TriangleMesh mesh, const RepairOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  RepairedMesh result;
  RepairReport& report = result.report;
  auto seconds = [&start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  if (!options.repair || mesh.empty() || sound(mesh)) {
    result.mesh = std::move(mesh);
    report.seconds = seconds();
    return result;  // the slicer's check names what is wrong with an empty or strict mesh
  }
  report.weld_tolerance_mm = MeshWeld::tolerance_mm(mesh, options.weld_tolerance_mm);
  mesh = MeshWeld::weld(mesh, report.weld_tolerance_mm, &report.welded_vertices);
  const std::size_t facets_read = mesh.triangle_count();
  mesh = without_bad_facets(mesh, report);
  if (mesh.empty())
    throw MeshError(fmt::format("{}: degenerate mesh: all {} facets have zero area", name_of(mesh),
                                facets_read));
  if (!sound(mesh)) {
    auto surface = SurfaceRepair::repair(mesh, options.max_hole_perimeter_mm);
    mesh = std::move(surface.mesh);
    report.reoriented_facets = surface.reoriented_facets;
    report.stitched_edges = surface.stitched_edges;
    report.holes_filled = surface.holes_filled;
    report.hole_facets = surface.hole_facets;
    report.self_intersecting = surface.self_intersecting;
  }
  result.mesh = std::move(mesh);
  report.seconds = seconds();
  return result;
}

}  // namespace zipfab::geometry

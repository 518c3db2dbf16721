// MeshCheck: rejects meshes the slicer cannot print (empty, degenerate, open, non-manifold,
// inside-out, larger than the bed), with a message that names the file and the problem.
#pragma once

#include <cstdint>
#include <string>

#include "core/input_error.hpp"
#include "geometry/mesh_topology.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::geometry {

class MeshError : public InputError {
 public:
  using InputError::InputError;
};

// The usable build volume.
struct BuildVolume {
  double bed_width = 200;
  double bed_depth = 200;
  double bed_margin = 5;
  double max_height = 200;

  static BuildVolume from(const profiles::Settings& settings);
  double usable_width() const { return bed_width - 2 * bed_margin; }
  double usable_depth() const { return bed_depth - 2 * bed_margin; }
};

// Every finding, so callers can show all of them; check() throws on the first.
struct MeshReport {
  std::size_t triangles = 0;
  std::size_t degenerate_triangles = 0;
  std::int64_t first_degenerate = -1;
  std::size_t boundary_edges = 0;
  std::size_t non_manifold_edges = 0;
  std::size_t inconsistent_edges = 0;
  double volume = 0;  // mm³, signed
  double size_x = 0, size_y = 0, size_z = 0;
};

class MeshCheck {
 public:
  static MeshReport inspect(const TriangleMesh& mesh, const MeshTopology& topology);

  // Throws MeshError for the first problem, in this order: empty, degenerate, open,
  // non-manifold, inside-out, larger than the bed.
  static void check(const TriangleMesh& mesh, const MeshTopology& topology,
                    const BuildVolume& volume);
  static void check(const TriangleMesh& mesh, const BuildVolume& volume);

  // Triangle t repeats a vertex or has zero area up to float round-off (what check refuses and
  // the repair removes: one predicate for both).
  static bool degenerate(const TriangleMesh& mesh, std::size_t triangle);
};

}  // namespace zipfab::geometry

// MeshSlicer: cuts a closed mesh with horizontal planes into closed outlines (Clipper polygons).
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/clipper_units.hpp"
#include "geometry/mesh_topology.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class MeshSlicer {
 public:
  // Keeps references: mesh and topology must outlive the slicer.
  MeshSlicer(const TriangleMesh& mesh, const MeshTopology& topology)
      : mesh_(mesh), topology_(topology) {}

  // The islands of the cut at each model height in `heights` (any order), shifted by (dx, dy)
  // mm into bed coordinates. Vertices exactly on a plane count as above it. Each triangle is
  // visited only for the planes its z range spans, and each cut triangle once: the segments
  // are linked by walking across shared edges, then cleaned with a non-zero union.
  std::vector<std::vector<Island>> slice(const std::vector<double>& heights, double dx = 0,
                                         double dy = 0) const;

  // All islands of one cut as a flat list of contours.
  ClipperLib::Paths slice_at(double height, double dx = 0, double dy = 0) const;

 private:
  // The triangles each plane crosses (zmin < z <= zmax), in compressed rows: plane p's are
  // triangles[start[p] .. start[p + 1]).
  struct PlaneBuckets {
    std::vector<std::uint32_t> start;
    std::vector<std::uint32_t> triangles;
  };
  PlaneBuckets bucket_triangles(const std::vector<double>& z_sorted) const;
  // The cut at `z` from triangle `first` across shared edges, stamping each triangle with
  // `mark`; true when it closed (the loop is in `loop`).
  bool walk_loop(std::uint32_t first, double z, std::uint32_t mark,
                 std::vector<std::uint32_t>& stamp, double dx, double dy,
                 ClipperLib::Path& loop) const;

  const TriangleMesh& mesh_;
  const MeshTopology& topology_;
};

// Islands of a set of contours after a non-zero union (outer first, then its holes).
std::vector<Island> islands_of(const ClipperLib::Paths& contours);
ClipperLib::Paths flatten(const std::vector<Island>& islands);

}  // namespace zipfab::geometry

// MeshSlicer: cuts a closed mesh with horizontal planes into closed outlines (Clipper polygons).
#pragma once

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
  const TriangleMesh& mesh_;
  const MeshTopology& topology_;
};

// Islands of a set of contours after a non-zero union (outer first, then its holes).
std::vector<Island> islands_of(const ClipperLib::Paths& contours);
ClipperLib::Paths flatten(const std::vector<Island>& islands);

}  // namespace zipfab::geometry

// section_polylines: the closed contours where a plane cuts a closed triangle mesh (spec 001 §2.1),
// the cross-sections a wire scaffold's rings are sampled from.
#pragma once

#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

// The closed contours of the cut by the plane through `point_mm` with normal `normal` (any non-zero
// length), by CGAL's Polygon_mesh_slicer after welding coincident points. Each contour lists its
// points once (the closing point is not repeated); open pieces of the cut (where the mesh has
// holes) are left out. Throws zipfab::InputError "<mesh source>: ..." for an empty or non-manifold
// mesh or a zero or non-finite normal.
std::vector<std::vector<Vec3>> section_polylines(const TriangleMesh& mesh, Vec3 point_mm,
                                                 Vec3 normal);

}  // namespace zipfab::geometry

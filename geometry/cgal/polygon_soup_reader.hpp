// PolygonSoupReader: reads OBJ files through CGAL's IO into a triangle soup (polygons split into
// fans), for the mesh repair to weld and orient. CGAL's OBJ reader goes line by line, so a
// hostile file costs no more than its size; its OFF and PLY readers trust the header's counts,
// so zipfab reads those formats itself (OffReader, PlyReader).
#pragma once

#include <string>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class PolygonSoupReader {
 public:
  // Throws MeshError naming the file for what is not an OBJ mesh, and for a facet that names a
  // point the file does not have.
  static TriangleMesh read_obj(const std::string& path);
};

}  // namespace zipfab::geometry

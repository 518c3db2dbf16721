// PolygonSoupReader: reads OBJ, OFF and PLY files through CGAL's IO into a triangle soup
// (polygons split into fans), for the mesh repair to weld and orient.
#pragma once

#include <string>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class PolygonSoupReader {
 public:
  // `format` is "obj", "off" or "ply". Throws MeshError naming the file for what is not a mesh
  // of that format, and for a facet that names a point the file does not have.
  static TriangleMesh read(const std::string& path, const std::string& format);
};

}  // namespace zipfab::geometry

// PlyReader: reads a PLY file (ASCII, binary little or big endian) into a triangle soup: the
// x, y, z of its vertex element and the first list of its face element; every other element
// and property is skipped. Written here and not taken from CGAL: CGAL's reader trusts a list's
// length, so that a 200-byte file made it loop for minutes. Every count is checked against the
// bytes left before anything is allocated.
#pragma once

#include <string>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class PlyReader {
 public:
  // Throws MeshError naming the file and the header line or body byte at fault.
  static TriangleMesh read(const std::string& path);
};

}  // namespace zipfab::geometry

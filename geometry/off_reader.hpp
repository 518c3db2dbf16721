// OffReader: reads an ASCII OFF file (and its COFF, NOFF, STOFF variants: what follows a vertex's
// coordinates or a face's corners on its line is ignored) into a triangle soup. Written here and
// not taken from CGAL: CGAL's reader trusts the header's counts, so that a 40-byte file made it
// allocate 1.5 GB and another loop for minutes.
#pragma once

#include <string>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class OffReader {
 public:
  // Throws MeshError naming the file and the line at fault.
  static TriangleMesh read(const std::string& path);
};

}  // namespace zipfab::geometry

// MeshReader: reads a part's mesh by its file name's extension: STL (binary or ASCII), OBJ, OFF,
// PLY (CGAL's readers) and 3MF (lib3mf), as a soup for the repair (geometry/mesh_repair.hpp).
#pragma once

#include <string>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class MeshReader {
 public:
  // The extensions read, lower case and without the dot: stl, obj, off, ply, 3mf.
  static const std::vector<std::string>& extensions();
  // The file's format by its extension (any case), or "" when it is none of them.
  static std::string format_of(const std::string& path);
  // Throws MeshError (or StlError) naming the file: an unknown extension, or what its reader
  // refuses. What a reader mended in the file itself (a 3MF package) is appended to `fixes`.
  static TriangleMesh read(const std::string& path, std::vector<std::string>* fixes = nullptr);
};

}  // namespace zipfab::geometry

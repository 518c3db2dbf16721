// StlWriter: writes a TriangleMesh as binary (or ASCII) STL, for tests, benches and designs.
#pragma once

#include <string>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class StlWriter {
 public:
  // Throws std::runtime_error naming the file when it cannot be written.
  static void write_binary(const TriangleMesh& mesh, const std::string& path);
  static void write_ascii(const TriangleMesh& mesh, const std::string& path,
                          const std::string& solid_name = "zipfab");
};

}  // namespace zipfab::geometry

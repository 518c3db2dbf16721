// StlReader: reads binary and ASCII STL files into a welded TriangleMesh.
#pragma once

#include <string>

#include "core/input_error.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

// A file that cannot be read as STL; the message names the file (and the line for ASCII).
class StlError : public InputError {
 public:
  using InputError::InputError;
};

class StlReader {
 public:
  // Binary when the size is exactly 84 + 50 × (the header's triangle count), even if the file
  // starts with "solid" (many exporters write that); otherwise ASCII if it starts with "solid".
  // Vertices are welded exactly: equal float bits give one vertex (-0 and +0 are the same).
  static TriangleMesh read(const std::string& path);
};

}  // namespace zipfab::geometry

// ThreeMfReader: reads the build of a 3MF file (what PrusaSlicer and Cura save) through lib3mf:
// every build item's mesh, through its components, placed by their transforms, as one soup.
#pragma once

#include <string>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry {

class ThreeMfReader {
 public:
  // Throws MeshError naming the file for what lib3mf cannot read, a build without a mesh, and
  // components nested deeper than lib3mf's files ever are (a cycle). A package lib3mf refuses
  // for a relationship to a missing part is mended first (ThreeMfPackage); what was mended is
  // appended to `fixes`.
  static TriangleMesh read(const std::string& path, std::vector<std::string>* fixes = nullptr);
};

}  // namespace zipfab::geometry

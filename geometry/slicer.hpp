// Slicer: a checked mesh and the settings to the ordered toolpaths of every layer (LayerStack).
#pragma once

#include "geometry/toolpath.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::geometry {

class Slicer {
 public:
  // Validates the mesh (MeshError on a bad one), places it (centred on the bed when
  // `center_part`, else at its own XY; its bottom at Z 0), plans the layers (with the mesh
  // placeholder and pause when `embed_mesh`), cuts, and generates and orders the toolpaths.
  // Throws MeshError when the part does not fit the bed or is too thin for its layers.
  static LayerStack slice(const TriangleMesh& mesh, const profiles::Settings& settings,
                          bool embed_mesh);
};

}  // namespace zipfab::geometry

// PlateSlicer: one plate as one print: each part (a tooth, a connector) sliced on its own with
// the plate's settings and the layers merged in part order.
#pragma once

#include <vector>

#include "geometry/toolpath.hpp"
#include "geometry/triangle_mesh.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry {

class PlateSlicer {
 public:
  // `parts` are in bed coordinates, so `settings` should have center_part false (the plate loop
  // sets it). Per layer the parts follow each other in the given order (a StructCurve's teeth
  // down the chain), instead of hopping between parts nearest-first. With mesh_embed the parts'
  // layer counts must match (they pause together; MeshError otherwise); without it a plate may hold
  // parts of different heights (a scaffold's connectors). Each part's source names it in messages.
  static LayerStack slice(const std::vector<TriangleMesh>& parts,
                          const profiles::Settings& settings);
};

}  // namespace zipfab::geometry

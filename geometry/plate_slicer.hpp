// PlateSlicer: one plate of a design as one print: every tooth cut by the Slicer (mesh rules,
// one mesh pause) and the layers merged in segment order.
#pragma once

#include "geometry/design_pipeline.hpp"
#include "geometry/toolpath.hpp"

namespace zipfab::geometry {

class PlateSlicer {
 public:
  // `settings` should have center_part false (plates are laid out in bed coordinates). Teeth are
  // sliced one by one and, per layer, follow each other along their segments, segments in plate
  // order: the print goes down the chain instead of hopping between teeth nearest-first.
  static LayerStack slice(const DesignPipeline& pipeline, const Plate& plate,
                          const profiles::Settings& settings);
};

}  // namespace zipfab::geometry

// PlateSlicer: one plate of a design as one print: every tooth cut by the Slicer (mesh rules,
// one mesh pause) and the layers merged in segment order.
#pragma once

#include "geometry/design_pipeline.hpp"
#include "geometry/toolpath.hpp"

namespace zipfab::geometry {

class PlateSlicer {
 public:
  // `settings` should have center_part false (plates are laid out in bed coordinates). Teeth are
  // sliced one by one: the Slicer clips each island against its whole layer, so many small
  // islands in one call cost quadratically; teeth never share an island, so the result is the
  // same. Per layer the teeth follow each other along their segments, segments in plate order.
  static LayerStack slice(const DesignPipeline& pipeline, const Plate& plate,
                          const profiles::Settings& settings);
};

}  // namespace zipfab::geometry

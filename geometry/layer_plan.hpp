// LayerPlan: the layers of a part (Z, height, region, where the model is cut) from the settings.
#pragma once

#include <optional>
#include <vector>

#include "profiles/region_rules.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::geometry {

struct PlannedLayer {
  int index = 0;      // 0-based over the whole print
  double z = 0;       // mm, top of the layer (nozzle height)
  double height = 0;  // mm
  double cut_z =
      0;  // mm above the part's bottom where the model is cut; unused for the placeholder
  profiles::Region region = profiles::Region::plain;
  int region_layer = 0;
};

struct LayerPlanParams {
  double first_layer_height = 0.3;
  double layer_height = 0.3;
  bool embed_mesh = false;
  int mesh_lower_layers = 3;
  double mesh_thickness = 0.3;

  static LayerPlanParams from(const profiles::Settings& settings, bool embed_mesh);
};

// Rule for the top: a layer is printed when its mid-height still cuts the part (mid < part
// height), so the printed top is within half a layer height of the model's top. Z values are
// rounded to 1 nm so that 0.3 + 9 × 0.3 is exactly 3.0.
//
// With a mesh: layers 0 .. mesh_lower_layers-1 are `lower`, then one `placeholder` layer of
// mesh_thickness (nothing printed), then `upper` layers of layer_height. Upper layers are cut at
// their own mid-height: the placeholder takes the place of model height, the model is not lifted.
class LayerPlan {
 public:
  // Throws InputError when the part is too thin for the layers it needs.
  static LayerPlan make(double part_height, const LayerPlanParams& params);

  const std::vector<PlannedLayer>& layers() const { return layers_; }
  // The last lower layer, after which the print pauses for the mesh; none without a mesh.
  std::optional<int> pause_after() const { return pause_after_; }
  std::optional<int> placeholder() const {
    return pause_after_ ? std::optional<int>(*pause_after_ + 1) : std::nullopt;
  }

 private:
  std::vector<PlannedLayer> layers_;
  std::optional<int> pause_after_;
};

}  // namespace zipfab::geometry

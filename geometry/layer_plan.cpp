#include "geometry/layer_plan.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/input_error.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry {

namespace {

double round_nm(double z) {
  return std::round(z * 1e6) / 1e6;
}

// Slack for comparing a layer's mid-height with the part's top (floats from STL files).
constexpr double top_tolerance = 1e-6;

}  // namespace

LayerPlanParams LayerPlanParams::from(const profiles::Settings& settings, bool embed_mesh) {
  LayerPlanParams p;
  p.first_layer_height = settings.get(profiles::key::first_layer_height);
  p.layer_height = settings.get(profiles::key::layer_height);
  p.embed_mesh = embed_mesh;
  p.mesh_lower_layers = static_cast<int>(settings.get(profiles::key::mesh_lower_layers));
  p.mesh_thickness = settings.get(profiles::key::mesh_thickness);
  return p;
}

LayerPlan LayerPlan::make(double part_height, const LayerPlanParams& p) {
  using profiles::Region;
  LayerPlan plan;
  auto add = [&](double bottom, double height, Region region, int region_layer) {
    PlannedLayer layer;
    layer.index = static_cast<int>(plan.layers_.size());
    layer.z = round_nm(bottom + height);
    layer.height = round_nm(height);
    layer.cut_z = bottom + height / 2;
    layer.region = region;
    layer.region_layer = region_layer;
    plan.layers_.push_back(layer);
  };
  const double h = p.layer_height;
  const double first = p.first_layer_height;
  // Bottom of layer i >= 1 counted from the first layer's top, without accumulating round-off.
  auto bottom_of = [&](int i) { return i == 0 ? 0.0 : first + (i - 1) * h; };

  if (part_height - first / 2 <= top_tolerance)
    throw InputError(
        fmt::format("part is {:.3f} mm tall, too thin for even one {:g} mm first layer (needs more "
                    "than {:g} mm)",
                    part_height, first, first / 2));

  if (!p.embed_mesh) {
    for (int i = 0;; ++i) {
      const double height = i == 0 ? first : h;
      const double bottom = bottom_of(i);
      if (bottom + height / 2 >= part_height - top_tolerance) break;
      add(bottom, height, Region::plain, i);
    }
    return plan;
  }

  const int lower = p.mesh_lower_layers;
  const double placeholder_bottom = bottom_of(lower);
  const double upper_bottom = placeholder_bottom + p.mesh_thickness;
  const double needed = upper_bottom + h / 2;
  if (needed >= part_height - top_tolerance)
    throw InputError(fmt::format(
        "part is {:.3f} mm tall, too thin for a mesh: {} lower layer{} ({:g} mm) + the {:g} mm "
        "mesh "
        "placeholder + at least one {:g} mm upper layer need a part taller than {:g} mm",
        part_height, lower, lower == 1 ? "" : "s", round_nm(placeholder_bottom), p.mesh_thickness,
        h, round_nm(needed)));
  for (int i = 0; i < lower; ++i) add(bottom_of(i), i == 0 ? first : h, Region::lower, i);
  plan.pause_after_ = lower - 1;
  add(placeholder_bottom, p.mesh_thickness, Region::placeholder, 0);
  for (int k = 0;; ++k) {
    const double bottom = upper_bottom + k * h;
    if (bottom + h / 2 >= part_height - top_tolerance) break;
    add(bottom, h, Region::upper, k);
  }
  return plan;
}

}  // namespace zipfab::geometry

#include <gtest/gtest.h>

#include "core/input_error.hpp"
#include "geometry/layer_plan.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry {
namespace {

using profiles::Region;

const double tenths[] = {0.3, 0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4, 2.7, 3.0};

TEST(LayerPlan, PlainBoxHasTenLayersAtExactZ) {
  const auto plan =
      LayerPlan::make(3.0, LayerPlanParams::from(profiles::Settings::defaults(), false));
  ASSERT_EQ(plan.layers().size(), 10u);
  EXPECT_FALSE(plan.pause_after());
  for (int i = 0; i < 10; ++i) {
    const auto& layer = plan.layers()[i];
    EXPECT_EQ(layer.index, i);
    EXPECT_EQ(layer.z, tenths[i]) << "layer " << i;
    EXPECT_EQ(layer.height, 0.3);
    EXPECT_EQ(layer.region, Region::plain);
    EXPECT_EQ(layer.region_layer, i);
    EXPECT_NEAR(layer.cut_z, tenths[i] - 0.15, 1e-12);
  }
}

TEST(LayerPlan, MeshBoxHasLowerPlaceholderUpper) {
  const auto plan =
      LayerPlan::make(3.0, LayerPlanParams::from(profiles::Settings::defaults(), true));
  ASSERT_EQ(plan.layers().size(), 10u);
  ASSERT_TRUE(plan.pause_after());
  EXPECT_EQ(*plan.pause_after(), 2);
  EXPECT_EQ(*plan.placeholder(), 3);
  for (int i = 0; i < 10; ++i) {
    const auto& layer = plan.layers()[i];
    EXPECT_EQ(layer.z, tenths[i]) << "layer " << i;
    EXPECT_EQ(layer.height, 0.3);
    const Region expected = i < 3 ? Region::lower : i == 3 ? Region::placeholder : Region::upper;
    EXPECT_EQ(layer.region, expected) << "layer " << i;
    EXPECT_EQ(layer.region_layer, i < 3 ? i : i == 3 ? 0 : i - 4);
  }
  // The model is not lifted: the first upper layer (Z 1.5) cuts the model at 1.35.
  EXPECT_NEAR(plan.layers()[4].cut_z, 1.35, 1e-12);
}

TEST(LayerPlan, MeshThicknessAndLowerLayersFromSettings) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("mesh_thickness", "0.5", "test");
  settings.set_from_text("mesh_lower_layers", "2", "test");
  settings.set_from_text("first_layer_height", "0.2", "test");
  const auto plan = LayerPlan::make(3.0, LayerPlanParams::from(settings, true));
  const auto& l = plan.layers();
  ASSERT_GE(l.size(), 4u);
  EXPECT_EQ(l[0].z, 0.2);
  EXPECT_EQ(l[1].z, 0.5);
  EXPECT_EQ(l[2].region, Region::placeholder);
  EXPECT_EQ(l[2].z, 1.0);
  EXPECT_EQ(l[2].height, 0.5);
  EXPECT_EQ(l[3].z, 1.3);      // top of lower (0.5) + mesh (0.5) + layer height (0.3)
  EXPECT_EQ(l.back().z, 3.1);  // its mid-height 2.95 still cuts the 3 mm part
}

TEST(LayerPlan, TopThatIsNotAMultipleRoundsToTheNearestLayer) {
  const auto params = LayerPlanParams::from(profiles::Settings::defaults(), false);
  // A layer is printed while its mid-height is below the top.
  EXPECT_EQ(LayerPlan::make(3.14, params).layers().size(), 10u);
  EXPECT_EQ(LayerPlan::make(3.16, params).layers().size(), 11u);
  EXPECT_EQ(LayerPlan::make(3.16, params).layers().back().z, 3.3);
  EXPECT_EQ(LayerPlan::make(0.2, params).layers().size(), 1u);
}

TEST(LayerPlan, RejectsPartsTooThin) {
  const auto defaults = profiles::Settings::defaults();
  try {
    LayerPlan::make(1.3, LayerPlanParams::from(defaults, true));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "too thin for a mesh: 3 lower layers (0.9 mm) + the 0.3 mm mesh "
                  "placeholder + at least one 0.3 mm upper layer need a part taller "
                  "than 1.35 mm"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(LayerPlan::make(1.4, LayerPlanParams::from(defaults, true)).layers().size(), 5u);
  EXPECT_THROW(LayerPlan::make(0.1, LayerPlanParams::from(defaults, false)), InputError);
}

}  // namespace
}  // namespace zipfab::geometry

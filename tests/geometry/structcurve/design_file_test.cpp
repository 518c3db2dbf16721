#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "geometry/design_file.hpp"
#include "geometry/structcurve/design.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::geometry::structcurve {
namespace {

using ::testing::HasSubstr;

const char* valid = R"(zipfab: 1
kind: structcurve
name: table-leg
spline:
  control_points:
    - [0, 0, 0]
    - [60, 0, 0]
    - [120, 0, 60]
    - [120, 0, 120]
  theta_deg: [0, 0, 90, 90]
template: revolute-a
tooth: {pitch: 10, width: 24, height: 6}
tolerance: 0.8
printer: prusa-mk4
material: pla
mesh: fiberglass-screen-0.3
set: {wall_count: 3}
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const std::string& text) {
  try {
    DesignFile::parse(text, "d.yaml");
  } catch (const DesignError& error) {
    return error.what();
  }
  return "no error";
}

TEST(DesignFile, ParsesEveryKey) {
  const DesignFile file = DesignFile::parse(valid, "d.yaml");
  const Design& d = file.body<Design>();
  EXPECT_EQ(file.header().kind, "structcurve");
  EXPECT_EQ(file.kind().name(), "structcurve");
  EXPECT_EQ(file.header().name, "table-leg");
  ASSERT_EQ(d.control_points.size(), 4u);
  EXPECT_DOUBLE_EQ(d.control_points[2].z, 60);
  EXPECT_EQ(d.theta_deg, (std::vector<double>{0, 0, 90, 90}));
  EXPECT_EQ(d.template_name, "revolute-a");
  EXPECT_DOUBLE_EQ(*d.tooth.pitch, 10);
  EXPECT_DOUBLE_EQ(*d.tooth.width, 24);
  EXPECT_DOUBLE_EQ(*d.tooth.height, 6);
  EXPECT_DOUBLE_EQ(d.tolerance, 0.8);
  EXPECT_EQ(file.header().printer, "prusa-mk4");
  EXPECT_EQ(file.header().material, "pla");
  EXPECT_EQ(file.header().mesh, "fiberglass-screen-0.3");
  EXPECT_EQ(file.header().overrides, (std::vector<std::string>{"wall_count=3"}));
  EXPECT_EQ(d.point_lines, (std::vector<int>{6, 7, 8, 9}));
  EXPECT_EQ(d.point_location(2), "d.yaml:8: spline.control_points[2]");
}

TEST(DesignFile, ToothAndTemplateAreOptional) {
  std::string text = replaced(valid, "tooth: {pitch: 10, width: 24, height: 6}\n", "");
  text = replaced(text, "template: revolute-a\n", "");
  const DesignFile file = DesignFile::parse(text, "d.yaml");
  const Design& d = file.body<Design>();
  EXPECT_EQ(d.template_name, "revolute-a");
  EXPECT_FALSE(d.tooth.pitch.has_value());
}

TEST(DesignFile, WrongPointCountNamesTheKey) {
  const auto message = error_of(replaced(valid, "    - [120, 0, 120]\n", ""));
  // θ count is checked against the points first only when the points are fine; here both are
  // off, and the θ count message names its key.
  EXPECT_THAT(message, HasSubstr("spline.theta_deg"));
  std::string text =
      replaced(valid, "    - [120, 0, 120]\n", "    - [120, 0, 120]\n    - [130, 0, 130]\n");
  text = replaced(text, "[0, 0, 90, 90]", "[0, 0, 90, 90, 90]");
  const auto five = error_of(text);
  EXPECT_THAT(five, HasSubstr("spline.control_points: 5 points"));
  EXPECT_THAT(five, HasSubstr("3n+1"));
}

TEST(DesignFile, CoincidentPointsNameTheControlPoint) {
  const auto message = error_of(replaced(valid, "[120, 0, 60]", "[60, 0, 0]"));
  EXPECT_THAT(message, HasSubstr("d.yaml:8: spline.control_points[2]"));
  EXPECT_THAT(message, HasSubstr("coincides with control point 1"));
}

TEST(DesignFile, ZeroLengthCurve) {
  std::string text = replaced(valid, "[60, 0, 0]", "[0, 0, 0]");
  text = replaced(text, "[120, 0, 60]", "[0, 0, 0]");
  text = replaced(text, "[120, 0, 120]", "[0, 0, 0]");
  EXPECT_THAT(error_of(text), HasSubstr("zero length"));
}

TEST(DesignFile, NonFiniteNumbers) {
  const auto message = error_of(replaced(valid, "[60, 0, 0]", "[60, .nan, 0]"));
  EXPECT_THAT(message, HasSubstr("d.yaml:7: spline.control_points[1]"));
  EXPECT_THAT(message, HasSubstr("not finite"));
  EXPECT_THAT(error_of(replaced(valid, "[0, 0, 90, 90]", "[0, .inf, 90, 90]")),
              HasSubstr("spline.theta_deg[1]"));
  EXPECT_THAT(error_of(replaced(valid, "[60, 0, 0]", "[60, zero, 0]")),
              HasSubstr("is not a number"));
}

TEST(DesignFile, ThetaCountMismatch) {
  const auto message = error_of(replaced(valid, "[0, 0, 90, 90]", "[0, 90]"));
  EXPECT_THAT(message, HasSubstr("d.yaml:10: spline.theta_deg: 2 angles for 4 control points"));
}

TEST(DesignFile, ToleranceOutOfRange) {
  const auto message = error_of(replaced(valid, "tolerance: 0.8", "tolerance: 3"));
  EXPECT_THAT(message, HasSubstr("d.yaml:13: tolerance: 3 mm is out of range"));
}

TEST(DesignFile, UnknownTemplateKindVersionAndKeys) {
  EXPECT_THAT(error_of(replaced(valid, "revolute-a", "revolute-c")),
              HasSubstr("d.yaml:11: template: unknown template 'revolute-c'"));
  EXPECT_THAT(
      error_of(replaced(valid, "structcurve", "wireframe")),
      HasSubstr("d.yaml:2: kind: unknown kind 'wireframe' (known: structcurve, wire_scaffold)"));
  EXPECT_THAT(error_of(replaced(valid, "zipfab: 1", "zipfab: 2")),
              HasSubstr("zipfab: unsupported design file version '2'"));
  EXPECT_THAT(error_of(replaced(valid, "tolerance:", "tolerence:")),
              HasSubstr("d.yaml:13: tolerence: unknown key"));
  EXPECT_THAT(error_of(replaced(valid, "pitch: 10", "pich: 10")),
              HasSubstr("tooth.pich: unknown key"));
  EXPECT_THAT(error_of(replaced(valid, "pitch: 10", "pitch: -1")), HasSubstr("tooth.pitch: -1 mm"));
  EXPECT_THAT(error_of(replaced(valid, "printer: prusa-mk4\n", "")), HasSubstr("printer: missing"));
}

TEST(DesignFile, CornerAtAJoinIsRejected) {
  std::string text = replaced(
      valid, "    - [120, 0, 120]\n",
      "    - [120, 0, 120]\n    - [200, 0, 120]\n    - [200, 0, 200]\n    - [250, 0, 200]\n");
  text = replaced(text, "[0, 0, 90, 90]", "[0, 0, 90, 90, 90, 90, 90]");
  const auto message = error_of(text);
  EXPECT_THAT(message, HasSubstr("spline.control_points[3]"));
  EXPECT_THAT(message, HasSubstr("corner"));
}

TEST(DesignFile, UnknownProfileNamesTheKey) {
  const profiles::ProfileLoader loader;
  DesignFile d = DesignFile::parse(valid, "d.yaml");
  EXPECT_NO_THROW(d.settings(loader));
  d.apply_set("printer=no-such-printer");
  try {
    d.settings(loader);
    FAIL() << "accepted an unknown printer";
  } catch (const DesignError& error) {
    EXPECT_THAT(error.what(),
                HasSubstr("d.yaml: printer: unknown printer profile `no-such-printer`"));
    EXPECT_THAT(error.what(), HasSubstr("prusa-mk4"));
  }
}

TEST(DesignFile, SetChangesDesignKeysOrBecomesAnOverride) {
  DesignFile file = DesignFile::parse(valid, "d.yaml");
  file.apply_set("tolerance=1.2");
  file.apply_set("tooth.pitch=12");
  file.apply_set("template=revolute-b");
  file.apply_set("layer_height=0.2");
  file.apply_set("name=leg-2");
  const Design& d = file.body<Design>();
  EXPECT_DOUBLE_EQ(d.tolerance, 1.2);
  EXPECT_DOUBLE_EQ(*d.tooth.pitch, 12);
  EXPECT_EQ(d.template_name, "revolute-b");
  EXPECT_EQ(file.header().name, "leg-2");
  EXPECT_EQ(file.header().overrides.back(), "layer_height=0.2");
  EXPECT_THAT(
      [&] {
        try {
          file.apply_set("tolerance=5");
        } catch (const DesignError& error) {
          return std::string(error.what());
        }
        return std::string("no error");
      }(),
      HasSubstr("--set tolerance=5: d.yaml: tolerance: 5 mm is out of range"));
  EXPECT_THROW(file.apply_set("tolerance=abc"), DesignError);
  EXPECT_THROW(file.apply_set("novalue"), DesignError);
  EXPECT_THROW(file.apply_set("name=a/b"), DesignError);
}

}  // namespace
}  // namespace zipfab::geometry::structcurve

// The printed connectors of spec 001 §5 and acceptance check 8: the dimensions from the rods at a
// node, the cut lengths, and the built solid probed point by point (bores along the rods, walls,
// stops, nothing where no rod is, the embossed number, the print orientation), on a cube corner
// (3 rods at 90°) and a cube corner with two face diagonals (5 rods, 45° apart at the least), for
// 3.175 mm and 8 mm rods.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "core/input_error.hpp"
#include "geometry/cgal/connector_builder.hpp"
#include "geometry/cgal/mesh_solid.hpp"
#include "geometry/cgal/point_inside.hpp"
#include "geometry/vec3_ops.hpp"
#include "geometry/wire_scaffold/connector_spec.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
constexpr double kCube_mm = 150;
// Probes this far either side of a bore's wall: a bore tilted by 0.4° or more, or off its axis
// by more, puts one of them on the wrong side somewhere along the socket.
constexpr double kWallProbe_mm = 0.03;

double rad(double deg) {
  return deg * kPi / 180;
}

// A 150 mm cube of steel rods; node i sits at (bit 0, bit 1, bit 2 of i) × 150 mm, so node 0 is
// the corner at the origin with its three edges.
FrameModel cube(double diameter_mm) {
  FrameModel model;
  for (int i = 0; i < 8; ++i)
    model.nodes_mm.push_back(
        {kCube_mm * (i & 1), kCube_mm * (i >> 1 & 1), kCube_mm * (i >> 2 & 1)});
  for (int a = 0; a < 8; ++a)
    for (int bit : {1, 2, 4})
      if (!(a & bit)) model.rods.push_back({a, a | bit});
  model.section = {diameter_mm, 200000, 79300};
  model.supports = {{0, Support::pinned}};
  return model;
}

// The cube with the diagonals from node 0 of its bottom (to node 3) and front (to node 5) faces:
// five rods at node 0, 45° apart at the least.
FrameModel cube_with_diagonals(double diameter_mm) {
  FrameModel model = cube(diameter_mm);
  model.rods.push_back({0, 3});
  model.rods.push_back({0, 5});
  return model;
}

// r_s of spec 001 §5, written out again.
double expected_stop_radius_mm(double d_mm, double angle_deg) {
  const double wall_mm = std::max(2.0, 0.4 * d_mm);
  return (d_mm / 2 + kDefaultFitClearance_mm + wall_mm / 2) / std::tan(rad(angle_deg) / 2);
}

struct Case {
  const char* name;
  double diameter_mm;
  bool diagonals;
  std::size_t valence;
  double min_angle_deg;
};

void PrintTo(const Case& c, std::ostream* out) {
  *out << c.name;
}

// Node 0 of each model, built once with and once without its number.
struct Built {
  FrameModel model;
  ConnectorSpec spec;
  TriangleMesh mesh;   // embossed
  TriangleMesh plain;  // no number
};

const Built& built(const Case& c) {
  static std::map<std::string, std::unique_ptr<Built>> cache;
  std::unique_ptr<Built>& slot = cache[c.name];
  if (!slot) {
    slot = std::make_unique<Built>();
    slot->model = c.diagonals ? cube_with_diagonals(c.diameter_mm) : cube(c.diameter_mm);
    slot->spec = connector_specs(slot->model).at(0);
    slot->mesh = build_connector(slot->spec);
    slot->plain = build_connector(slot->spec, {.emboss = false});
  }
  return *slot;
}

// `count` directions spread evenly over the sphere (a Fibonacci lattice).
std::vector<Vec3> fibonacci_sphere(int count) {
  std::vector<Vec3> directions;
  for (int k = 0; k < count; ++k) {
    const double z = 1 - (2 * k + 1.0) / count;
    const double phi = kPi * (3 - std::sqrt(5.0)) * k;
    directions.push_back(
        {std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z});
  }
  return directions;
}

// Two unit vectors perpendicular to `axis` and to each other.
std::pair<Vec3, Vec3> cross_axes(const Vec3& axis) {
  const Vec3 p = normalized(cross(axis, std::abs(axis.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
  return {p, cross(axis, p)};
}

// The sleeve of `spec` along `axis` from `centre`, probed: the bore (from r_s + 0.5 mm to the
// sleeve's end) is empty, its wall just outside it and in mid-wall is solid, the stop just before
// r_s is solid, and past the sleeve's end there is nothing.
void expect_sleeve(const PointInside& probe, const ConnectorSpec& spec, const Vec3& centre,
                   const Vec3& axis, const std::string& which) {
  SCOPED_TRACE(which);
  const auto [p, q] = cross_axes(axis);
  const double bore_radius_mm = spec.bore_radius_mm();
  EXPECT_TRUE(probe.inside(centre + (spec.stop_radius_mm - 0.5) * axis)) << "no stop";
  for (double t = spec.stop_radius_mm + 0.5; t < spec.sleeve_end_mm() - 0.1; t += 0.5) {
    EXPECT_TRUE(probe.outside(centre + t * axis)) << "bore blocked at " << t << " mm";
    for (int k = 0; k < 8; ++k) {
      const Vec3 radial = std::cos(k * kPi / 4) * p + std::sin(k * kPi / 4) * q;
      const Vec3 at = centre + t * axis;
      EXPECT_TRUE(probe.outside(at + (bore_radius_mm - kWallProbe_mm) * radial)) << "bore at " << t;
      EXPECT_TRUE(probe.inside(at + (bore_radius_mm + kWallProbe_mm) * radial)) << "wall at " << t;
      EXPECT_TRUE(probe.inside(at + (bore_radius_mm + spec.wall_mm / 2) * radial))
          << "mid-wall at " << t;
    }
  }
  const Vec3 beyond = centre + (spec.sleeve_end_mm() + 0.5) * axis;
  EXPECT_TRUE(probe.outside(beyond)) << "past the sleeve's end";
  EXPECT_TRUE(probe.outside(beyond + (bore_radius_mm + spec.wall_mm / 2) * p)) << "sleeve too long";
  EXPECT_TRUE(probe.inside(centre + (spec.sleeve_end_mm() - 0.5) * axis +
                           (bore_radius_mm + spec.wall_mm / 2) * p))
      << "sleeve too short";
}

class ConnectorTest : public ::testing::TestWithParam<Case> {};

TEST_P(ConnectorTest, SpecFollowsTheRodsAndTheFormulas) {
  const Case& c = GetParam();
  const Built& b = built(c);
  const ConnectorSpec& spec = b.spec;
  const double d = c.diameter_mm;
  EXPECT_EQ(spec.node, 0);
  ASSERT_EQ(spec.valence(), c.valence);
  EXPECT_NEAR(spec.min_angle_deg, c.min_angle_deg, 1e-9);
  EXPECT_DOUBLE_EQ(spec.wall_mm, std::max(2.0, 0.4 * d));
  EXPECT_DOUBLE_EQ(spec.bore_mm, d + 0.15);
  EXPECT_DOUBLE_EQ(spec.socket_depth_mm, std::max(10.0, 2.5 * d));
  EXPECT_NEAR(spec.stop_radius_mm, expected_stop_radius_mm(d, c.min_angle_deg), 1e-12);
  EXPECT_DOUBLE_EQ(spec.hub_radius_mm(), std::max(spec.stop_radius_mm + spec.wall_mm / 2,
                                                  (d + 0.15) / 2 + 2 * spec.wall_mm));
  for (std::size_t i = 0; i < spec.valence(); ++i) {
    const auto [a, other] = b.model.rods[spec.rods[i]];
    EXPECT_EQ(a, 0);
    const Vec3 towards = normalized(b.model.nodes_mm[other] - b.model.nodes_mm[0]);
    EXPECT_NEAR(norm(spec.directions[i] - towards), 0, 1e-12) << "rod " << spec.rods[i];
  }
  // The print's down goes as far from every rod as the sphere allows (of 200,000 directions, none
  // is farther from the nearest rod by over 0.05°); for the cube corner, opposite its three
  // edges. The label goes as far from the rods and from down.
  auto clearance_deg = [](const Vec3& u, const std::vector<Vec3>& from) {
    double nearest = 180;
    for (const Vec3& a : from)
      nearest = std::min(nearest, std::atan2(norm(cross(u, a)), dot(u, a)) * 180 / kPi);
    return nearest;
  };
  std::vector<Vec3> rods_and_down = spec.directions;
  rods_and_down.push_back(spec.down_direction);
  const double down_deg = clearance_deg(spec.down_direction, spec.directions);
  const double label_deg = clearance_deg(spec.label_direction, rods_and_down);
  for (const Vec3& u : fibonacci_sphere(200000)) {
    ASSERT_LE(clearance_deg(u, spec.directions), down_deg + 0.05);
    ASSERT_LE(clearance_deg(u, rods_and_down), label_deg + 0.05);
  }
  if (!c.diagonals) {
    EXPECT_NEAR(down_deg, std::acos(-1 / std::sqrt(3.0)) * 180 / kPi, 0.05);
  }
}

TEST_P(ConnectorTest, IsAWatertightSolidOfTheExpectedVolume) {
  const Built& b = built(GetParam());
  const ConnectorSpec& s = b.spec;
  for (const TriangleMesh* mesh : {&b.mesh, &b.plain}) {
    const SolidReport report = MeshSolid::inspect(*mesh);
    EXPECT_TRUE(report.closed);
    EXPECT_FALSE(report.self_intersecting);
    EXPECT_TRUE(report.bounds_volume);
    EXPECT_EQ(report.components, 1u);
  }
  // Bounds from the parts (the facets lie inside the true surfaces, by under 3 %): at most the
  // hub and the sleeves less the bores within them; at least the hub less the bores' ends in it
  // plus each sleeve's tube beyond where the sleeves part and the hub ends.
  const double n = static_cast<double>(s.valence());
  const double r_o = s.sleeve_radius_mm(), r_b = s.bore_radius_mm(), hub = s.hub_radius_mm();
  const double hub_mm3 = 4.0 / 3 * kPi * hub * hub * hub;
  const double apart_mm = std::max(hub, r_o / std::tan(rad(s.min_angle_deg) / 2));
  const double upper =
      hub_mm3 + n * kPi * (r_o * r_o * s.sleeve_end_mm() - 0.99 * r_b * r_b * s.socket_depth_mm);
  const double lower =
      0.97 * hub_mm3 - n * kPi * r_b * r_b * (hub - s.stop_radius_mm) +
      n * 0.99 * kPi * (r_o * r_o - r_b * r_b) * std::max(0.0, s.sleeve_end_mm() - apart_mm);
  // Less the cap cut off for the flat.
  const double cap_mm = hub - s.flat_depth_mm;
  const double cap_mm3 = kPi * cap_mm * cap_mm * (3 * hub - cap_mm) / 3;
  const double volume = MeshSolid::inspect(b.plain).volume_mm3;
  EXPECT_GT(volume, lower - cap_mm3);
  EXPECT_LT(volume, upper);
}

TEST_P(ConnectorTest, EachRodHasASleeveAlongItsAxisWithABoreAndAStop) {
  const Built& b = built(GetParam());
  const PointInside probe(b.mesh);
  for (std::size_t i = 0; i < b.spec.valence(); ++i)
    expect_sleeve(probe, b.spec, {0, 0, 0}, b.spec.directions[i],
                  fmt::format("rod {}", b.spec.rods[i]));
}

TEST_P(ConnectorTest, HasNoSleeveButThoseOfItsRods) {
  // On a sphere past the hub and the digits, every solid point belongs to a rod's sleeve, and
  // every rod's sleeve has solid points there: as many sleeves as rods.
  const Built& b = built(GetParam());
  const ConnectorSpec& s = b.spec;
  const PointInside probe(b.mesh);
  const double radius_mm = s.stop_radius_mm + s.socket_depth_mm / 2;
  const double sleeve_cos = std::cos(std::asin(s.sleeve_radius_mm() / radius_mm));
  std::vector<int> hits(s.valence(), 0);
  for (const Vec3& u : fibonacci_sphere(20000)) {
    if (!probe.inside(radius_mm * u)) continue;
    bool near_a_rod = false;
    for (std::size_t i = 0; i < s.valence(); ++i)
      if (dot(u, s.directions[i]) >= sleeve_cos - 1e-9) {
        near_a_rod = true;
        ++hits[i];
      }
    EXPECT_TRUE(near_a_rod) << "solid at (" << u.x << ", " << u.y << ", " << u.z << ")";
  }
  for (std::size_t i = 0; i < s.valence(); ++i) EXPECT_GT(hits[i], 0) << "rod " << s.rods[i];
}

TEST_P(ConnectorTest, NoTwoBoresMeet) {
  // Bore i is {t a_i + q : t ≥ r_s, |q| ≤ bore/2}, and two of them are mirror images across the
  // plane that bisects their rods, so their gap is twice the nearest one's distance to it:
  // 2 (r_s sin(θ/2) − bore/2 cos(θ/2)), which r_s's formula makes cos(θ/2) (c_fit + wall).
  const Built& b = built(GetParam());
  const ConnectorSpec& s = b.spec;
  const PointInside probe(b.mesh);
  for (std::size_t i = 0; i < s.valence(); ++i)
    for (std::size_t j = i + 1; j < s.valence(); ++j) {
      const Vec3 a = s.directions[i], c = s.directions[j];
      const double half = std::atan2(norm(cross(a, c)), dot(a, c)) / 2;
      const double gap_mm =
          2 * (s.stop_radius_mm * std::sin(half) - s.bore_radius_mm() * std::cos(half));
      EXPECT_GE(gap_mm, std::cos(half) * (s.fit_clearance_mm + s.wall_mm) - 1e-9)
          << "rods " << s.rods[i] << " and " << s.rods[j];
      // And the solid is there, halfway between the two bores' nearest points.
      const Vec3 normal = normalized(a - c);
      const Vec3 nearest =
          s.stop_radius_mm * a - s.bore_radius_mm() * normalized(normal - dot(normal, a) * a);
      EXPECT_TRUE(probe.inside(nearest - dot(nearest, normal) * normal))
          << "rods " << s.rods[i] << " and " << s.rods[j];
    }
}

TEST_P(ConnectorTest, DigitsStandOutOfTheHub) {
  const Built& b = built(GetParam());
  const ConnectorSpec& s = b.spec;
  EXPECT_GT(MeshSolid::inspect(b.mesh).volume_mm3, MeshSolid::inspect(b.plain).volume_mm3 + 1);
  const BoundingBox3 with = b.mesh.bounding_box(), without = b.plain.bounding_box();
  EXPECT_LE(with.min_x, without.min_x);
  EXPECT_LE(with.min_y, without.min_y);
  EXPECT_LE(with.min_z, without.min_z);
  EXPECT_GE(with.max_x, without.max_x);
  EXPECT_GE(with.max_y, without.max_y);
  EXPECT_GE(with.max_z, without.max_z);
  // Around the label direction, the farthest points are the digits' tops, 0.6 mm over the hub.
  auto farthest = [&](const TriangleMesh& mesh) {
    double most = 0;
    for (const Vec3& v : mesh.vertices())
      if (dot(normalized(v), s.label_direction) > std::cos(rad(30))) most = std::max(most, norm(v));
    return most;
  };
  EXPECT_NEAR(farthest(b.mesh), s.hub_radius_mm() + 0.6, 1e-9);
  EXPECT_LE(farthest(b.plain), s.hub_radius_mm() + 1e-9);
}

// v turned by the rotation that takes the unit vector a to +Z (Rodrigues).
Vec3 turned_to_z(const Vec3& v, const Vec3& a) {
  const Vec3 z{0, 0, 1};
  const Vec3 axis = cross(a, z);
  const double sin_t = norm(axis), cos_t = dot(a, z);
  if (sin_t < 1e-12) return cos_t > 0 ? v : Vec3{v.x, -v.y, -v.z};
  const Vec3 k = axis * (1 / sin_t);
  return v * cos_t + cross(k, v) * sin_t + k * (dot(k, v) * (1 - cos_t));
}

TEST_P(ConnectorTest, PrintsStandingOnItsFlatWithEverySleeveWhole) {
  const Built& b = built(GetParam());
  const ConnectorSpec& s = b.spec;
  const TriangleMesh printed = oriented_for_print(b.mesh, s);
  EXPECT_EQ(printed.bounding_box().min_z, 0);
  const SolidReport report = MeshSolid::inspect(printed);
  EXPECT_TRUE(report.bounds_volume);
  EXPECT_NEAR(report.volume_mm3, MeshSolid::inspect(b.mesh).volume_mm3, 1e-9 * report.volume_mm3);
  // The flat: 0.7 of the hub's radius below the centre, or 0.2 mm below the lowest sleeve (a
  // sleeve from the centre at α to down reaches max(0, end·cos α) + r·sin α down), on the bed,
  // as wide as the cut through the faceted hub allows.
  double reach_mm = 0;
  for (const Vec3& a : s.directions) {
    const double c = dot(a, s.down_direction);
    reach_mm = std::max(reach_mm, std::max(0.0, s.sleeve_end_mm() * c) +
                                      s.sleeve_radius_mm() * std::sqrt(1 - c * c));
  }
  ASSERT_TRUE(s.has_flat());
  EXPECT_NEAR(s.flat_depth_mm, std::max(0.7 * s.hub_radius_mm(), reach_mm + 0.2), 1e-9);
  double flat_mm = 0;
  for (const Vec3& v : printed.vertices())
    if (v.z < 1e-9) flat_mm = std::max(flat_mm, std::hypot(v.x, v.y));
  EXPECT_GT(flat_mm, 0.95 * s.flat_radius_mm());
  EXPECT_LE(flat_mm, s.flat_radius_mm() + 1e-9);
  // Every sleeve leans up from the bed, and each is whole: bore, stop and wall where they were.
  const Vec3 up = -s.down_direction;
  const PointInside probe(printed);
  for (std::size_t i = 0; i < s.valence(); ++i) {
    const Vec3 axis = turned_to_z(s.directions[i], up);
    EXPECT_GT(axis.z, -1e-9) << "rod " << s.rods[i];
    expect_sleeve(probe, s, {0, 0, s.flat_depth_mm}, axis, fmt::format("rod {}", s.rods[i]));
  }
}

INSTANTIATE_TEST_SUITE_P(Nodes, ConnectorTest,
                         ::testing::Values(Case{"CubeCorner3175", 3.175, false, 3, 90},
                                           Case{"CubeCorner8", 8, false, 3, 90},
                                           Case{"FiveRods3175", 3.175, true, 5, 45},
                                           Case{"FiveRods8", 8, true, 5, 45}),
                         [](const ::testing::TestParamInfo<Case>& param) {
                           return std::string(param.param.name);
                         });

TEST(ConnectorSpecTest, CutLengthIsTheCentreDistanceLessBothStops) {
  for (const double d : {3.175, 8.0}) {
    // Rod 0 joins node 0 and node 1 (150 mm along x): two cube corners, then a corner with five
    // rods (45°) and one with three (90°).
    const FrameModel plain = cube(d);
    const std::vector<ConnectorSpec> specs = connector_specs(plain);
    EXPECT_NEAR(cut_length_mm(plain, specs, 0), 150 - 2 * expected_stop_radius_mm(d, 90), 1e-9);
    const FrameModel diagonals = cube_with_diagonals(d);
    const std::vector<ConnectorSpec> more = connector_specs(diagonals);
    EXPECT_NEAR(cut_length_mm(diagonals, more, 0),
                150 - expected_stop_radius_mm(d, 45) - expected_stop_radius_mm(d, 90), 1e-9);
    // A face diagonal, 150√2 mm between centres, 45° from an edge at both ends.
    EXPECT_NEAR(cut_length_mm(diagonals, more, diagonals.rods.size() - 1),
                150 * std::sqrt(2.0) - 2 * expected_stop_radius_mm(d, 45), 1e-9);
  }
}

TEST(ConnectorSpecTest, RefusesARodItsStopsLeaveNothingOf) {
  // 8 mm rods: a node with one rod takes the 35° minimum, r_s = 5.75 mm / tan 17.5° ≈ 18.24 mm at
  // each end, more than the 30 mm between the centres.
  FrameModel model;
  model.nodes_mm = {{0, 0, 0}, {30, 0, 0}};
  model.rods = {{0, 1}};
  model.section = {8, 200000, 79300};
  model.supports = {{0, Support::pinned}};
  const std::string stop = fmt::format("{:.3f} mm", expected_stop_radius_mm(8, 35));
  const std::string message =
      test::error_message([&] { connector_specs(model, 0.15, 35, "scaffold.yaml"); });
  EXPECT_THAT(message, HasSubstr("scaffold.yaml: rod 0 (node 0 to node 1)"));
  EXPECT_THAT(message, HasSubstr("30.000 mm between centres"));
  EXPECT_THAT(message, HasSubstr(stop + " + " + stop));
  // And cut_length_mm itself, for specs made before a node moved closer.
  FrameModel longer = model;
  longer.nodes_mm[1].x = 60;
  const std::vector<ConnectorSpec> specs = connector_specs(longer);
  EXPECT_THAT([&] { cut_length_mm(model, specs, 0); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("rod 0 (node 0 to node 1)")));
}

TEST(ConnectorSpecTest, ANodeWithOneRodTakesTheMinimumAngle) {
  FrameModel model;
  model.nodes_mm = {{0, 0, 0}, {100, 0, 0}};
  model.rods = {{0, 1}};
  model.section = {3.175, 200000, 79300};
  model.supports = {{0, Support::pinned}};
  const std::vector<ConnectorSpec> specs = connector_specs(model, 0.15, 40);
  EXPECT_DOUBLE_EQ(specs[0].min_angle_deg, 40);
  EXPECT_NEAR(specs[0].stop_radius_mm, expected_stop_radius_mm(3.175, 40), 1e-12);
  EXPECT_NEAR(norm(specs[0].down_direction - Vec3{-1, 0, 0}), 0, 1e-12);
  EXPECT_NEAR(specs[0].label_direction.x, 0, 1e-3);  // square to the rod and to down
}

TEST(ConnectorSpecTest, RodsInLineKeepAWallBetweenTheirBores) {
  // At 180° the formula gives r_s → 0; the stops keep half a wall each, one wall between bores.
  FrameModel model;
  model.nodes_mm = {{-100, 0, 0}, {0, 0, 0}, {100, 0, 0}};
  model.rods = {{0, 1}, {1, 2}};
  model.section = {3.175, 200000, 79300};
  model.supports = {{0, Support::pinned}};
  const ConnectorSpec spec = connector_specs(model).at(1);
  EXPECT_DOUBLE_EQ(spec.stop_radius_mm, spec.wall_mm / 2);
  const TriangleMesh mesh = build_connector(spec);
  EXPECT_TRUE(MeshSolid::inspect(mesh).bounds_volume);
  const PointInside probe(mesh);
  for (std::size_t i = 0; i < 2; ++i)
    expect_sleeve(probe, spec, {0, 0, 0}, spec.directions[i], fmt::format("rod {}", i));
}

TEST(ConnectorSpecTest, DifferentNumbersEmbossDifferently) {
  // Numbers of as many digits get cells of one size; each lit cell adds at least 0.5² × 0.6 mm³.
  // Lit cells: 1 → 5, 7 → 7, 8 → 13; 11 → 10, 10 → 17, 88 → 26.
  ConnectorSpec spec = connector_specs(cube(3.175)).at(0);
  std::map<int, double> volumes;
  for (const int number : {1, 7, 8, 11, 10, 88}) {
    spec.node = number;
    const SolidReport report = MeshSolid::inspect(build_connector(spec));
    EXPECT_TRUE(report.bounds_volume) << number;
    volumes[number] = report.volume_mm3;
  }
  constexpr double kCell_mm3 = 0.5 * 0.5 * 0.6;
  EXPECT_GT(volumes[7], volumes[1] + 2 * kCell_mm3);
  EXPECT_GT(volumes[8], volumes[7] + 6 * kCell_mm3);
  EXPECT_GT(volumes[10], volumes[11] + 7 * kCell_mm3);
  EXPECT_GT(volumes[88], volumes[10] + 9 * kCell_mm3);
}

TEST(ConnectorSpecTest, RefusesBadParametersAndNodes) {
  const FrameModel model = cube(3.175);
  auto refuses = [&](const FrameModel& m, double fit_mm, double angle_deg, const char* what) {
    EXPECT_THAT([&] { connector_specs(m, fit_mm, angle_deg, "s.yaml"); },
                ::testing::ThrowsMessage<InputError>(HasSubstr(what)));
  };
  refuses(model, -0.05, 35, "s.yaml: the fit clearance must be in [0, 1] mm");
  refuses(model, 0.15, 0, "s.yaml: the minimum rod angle must be in (0°, 180°)");
  FrameModel lonely = model;
  lonely.nodes_mm.push_back({500, 500, 500});
  refuses(lonely, 0.15, 35, "s.yaml: no rod ends at node 8");
  FrameModel doubled = model;
  doubled.nodes_mm.push_back({300, 0, 0});
  doubled.rods.push_back({0, 8});  // along rod 0 (node 0 to node 1), from node 0
  refuses(doubled, 0.15, 35, "s.yaml: rods 0 and 12 leave node 0 along the same line");
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold

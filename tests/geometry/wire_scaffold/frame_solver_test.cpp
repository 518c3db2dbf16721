// FrameSolver against closed forms (cantilever, bar, L-frame in torsion, portal frame), global
// equilibrium on a cube, the mechanism and input errors, and compliance under added members.
#include "geometry/wire_scaffold/frame_solver.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/input_error.hpp"
#include "geometry/vec3_ops.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using namespace test;

using ::testing::HasSubstr;

constexpr double kP_N = 10;
constexpr double kL_mm = 300;

// Steel, 8 mm rods.
RodSection steel_8mm() {
  return {8, 200000, 79300};
}

double EI() {
  return steel_8mm().E_MPa * steel_8mm().I_mm4();
}

Vec3 translation(const FrameSolution& solution, int node) {
  const auto& d = solution.displacement[node];
  return {d[0], d[1], d[2]};
}

Vec3 rotation(const FrameSolution& solution, int node) {
  const auto& d = solution.displacement[node];
  return {d[3], d[4], d[5]};
}

Vec3 reaction_force(const FrameSolution& solution, int node) {
  const auto& r = solution.reaction[node];
  return {r[0], r[1], r[2]};
}

Vec3 reaction_moment(const FrameSolution& solution, int node) {
  const auto& r = solution.reaction[node];
  return {r[3], r[4], r[5]};
}

// ‖actual − expected‖ / ‖expected‖.
double relative_error(const Vec3& actual, const Vec3& expected) {
  return norm(actual - expected) / norm(expected);
}

// One rod from the origin along `direction` (unit), node 0 fixed, `force` at the tip (node 1).
FrameModel cantilever(const Vec3& direction, const Vec3& force_N) {
  FrameModel model;
  model.nodes_mm = {{0, 0, 0}, kL_mm * direction};
  model.rods = {{0, 1}};
  model.section = steel_8mm();
  model.supports = {{0, Support::fixed}};
  model.loads = {{1, force_N}};
  return model;
}

std::string solve_error(const FrameModel& model) {
  return error_message([&] { FrameSolver::solve(model, "scaffold.yaml"); });
}

TEST(FrameSolver, CantileverTipMatchesBeamTheory) {
  const FrameSolution solution = FrameSolver::solve(cantilever({1, 0, 0}, {0, 0, -kP_N}), "t");
  // Euler–Bernoulli elements are exact for end loads: δ = PL³/(3EI), θ = PL²/(2EI).
  const double deflection_mm = kP_N * std::pow(kL_mm, 3) / (3 * EI());
  const double slope_rad = kP_N * kL_mm * kL_mm / (2 * EI());
  EXPECT_LT(relative_error(translation(solution, 1), {0, 0, -deflection_mm}), 1e-9);
  // The tip goes down as it turns positively about Y (a +x point turns toward −z).
  EXPECT_LT(relative_error(rotation(solution, 1), {0, slope_rad, 0}), 1e-9);
  EXPECT_NEAR(solution.max_displacement_mm, deflection_mm, 1e-9 * deflection_mm);
  // The root holds +P and the moment −(L x̂ × F) = (0, −PL, 0).
  EXPECT_LT(relative_error(reaction_force(solution, 0), {0, 0, kP_N}), 1e-9);
  EXPECT_LT(relative_error(reaction_moment(solution, 0), {0, -kP_N * kL_mm, 0}), 1e-9);
  EXPECT_EQ(reaction_force(solution, 1).z, 0);  // node 1 has no support
  EXPECT_NEAR(solution.compliance_Nmm, kP_N * deflection_mm, 1e-9 * kP_N * deflection_mm);
}

TEST(FrameSolver, CantileverStressIsTheRootBendingStress) {
  const FrameSolution solution = FrameSolver::solve(cantilever({1, 0, 0}, {0, 0, -kP_N}), "t");
  const RodSection section = steel_8mm();
  const double root_stress_MPa = kP_N * kL_mm * (section.diameter_mm / 2) / section.I_mm4();
  EXPECT_NEAR(solution.node_stress_MPa[0], root_stress_MPa, 1e-9 * root_stress_MPa);
  EXPECT_NEAR(solution.node_stress_MPa[1], 0, 1e-9 * root_stress_MPa);  // no moment at the tip
  const RodForces& forces = solution.rod_end_forces[0];
  EXPECT_NEAR(std::hypot(forces.start.My_Nmm, forces.start.Mz_Nmm), kP_N * kL_mm, 1e-6);
  EXPECT_NEAR(std::hypot(forces.end.Vy_N, forces.end.Vz_N), kP_N, 1e-9);
  EXPECT_NEAR(forces.tension_N(), 0, 1e-9);
}

TEST(FrameSolver, ObliqueCantileversGiveTheSameMagnitudes) {
  // Oblique, near-vertical (the other local-axis branch), vertical, and along −Y.
  const Vec3 directions[] = {
      {1.0 / 3, 2.0 / 3, 2.0 / 3}, normalized(Vec3{0.1, 0.2, 1}), {0, 0, 1}, {0, -1, 0}};
  const double deflection_mm = kP_N * std::pow(kL_mm, 3) / (3 * EI());
  const double slope_rad = kP_N * kL_mm * kL_mm / (2 * EI());
  for (const Vec3& axis : directions) {
    SCOPED_TRACE(::testing::Message() << axis.x << " " << axis.y << " " << axis.z);
    const Vec3 across = normalized(cross(axis, normalized(Vec3{0.3, -0.5, 0.8})));
    const FrameSolution solution = FrameSolver::solve(cantilever(axis, kP_N * across), "t");
    EXPECT_LT(relative_error(translation(solution, 1), deflection_mm * across), 1e-9);
    EXPECT_LT(relative_error(rotation(solution, 1), slope_rad * cross(axis, across)), 1e-9);
    EXPECT_LT(relative_error(reaction_force(solution, 0), -kP_N * across), 1e-9);
    EXPECT_LT(relative_error(reaction_moment(solution, 0), -kP_N * kL_mm * cross(axis, across)),
              1e-9);
  }
}

TEST(FrameSolver, AxialBarExtendsByPLOverEA) {
  const double extension_mm = kP_N * kL_mm / (steel_8mm().E_MPa * steel_8mm().area_mm2());
  for (const Vec3& axis : {Vec3{1, 0, 0}, Vec3{2.0 / 3, -1.0 / 3, 2.0 / 3}}) {
    const FrameSolution solution = FrameSolver::solve(cantilever(axis, kP_N * axis), "t");
    EXPECT_LT(relative_error(translation(solution, 1), extension_mm * axis), 1e-9);
    EXPECT_NEAR(solution.rod_end_forces[0].tension_N(), kP_N, 1e-9);
    const double stress_MPa = kP_N / steel_8mm().area_mm2();
    EXPECT_NEAR(solution.node_stress_MPa[1], stress_MPa, 1e-9 * stress_MPa);
  }
}

// Leg 1 (length a) along X, fixed at its root; leg 2 (length b) along Y; P in −Z at leg 2's tip.
FrameModel l_frame(double a_mm, double b_mm) {
  FrameModel model;
  model.nodes_mm = {{0, 0, 0}, {a_mm, 0, 0}, {a_mm, b_mm, 0}};
  model.rods = {{0, 1}, {1, 2}};
  model.section = steel_8mm();
  model.supports = {{0, Support::fixed}};
  model.loads = {{2, {0, 0, -kP_N}}};
  return model;
}

TEST(FrameSolver, LFrameTwistsLegOne) {
  const double a = 300, b = 200;
  const FrameSolution solution = FrameSolver::solve(l_frame(a, b), "t");
  // Leg 2 bends as a cantilever, leg 1 bends under P and twists under T = P b, which swings the
  // tip down by (P b a / GJ) b; leg 1's bending slope turns leg 2 about its own axis only.
  const double GJ = steel_8mm().G_MPa * steel_8mm().J_mm4();
  const double tip_mm = kP_N * std::pow(b, 3) / (3 * EI()) + kP_N * std::pow(a, 3) / (3 * EI()) +
                        kP_N * b * b * a / GJ;
  EXPECT_NEAR(solution.displacement[2][2], -tip_mm, 1e-9 * tip_mm);
  // The root carries T = P b and M = P a: σ = P a r / I, τ = P b r / J.
  const RodSection section = steel_8mm();
  const double r = section.diameter_mm / 2;
  const double sigma = kP_N * a * r / section.I_mm4(), tau = kP_N * b * r / section.J_mm4();
  const double von_mises_MPa = std::sqrt(sigma * sigma + 3 * tau * tau);
  EXPECT_NEAR(solution.node_stress_MPa[0], von_mises_MPa, 1e-9 * von_mises_MPa);
  EXPECT_NEAR(std::abs(solution.rod_end_forces[0].start.T_Nmm), kP_N * b, 1e-6);
}

TEST(FrameSolver, FixedBasePortalSwaysAsSlopeDeflectionGives) {
  // Columns AB, DC of height h fixed at A, D; beam BC of span L; all EI; H along +X at B.
  // Slope-deflection, M_ij = (2EI/l)(2θi + θj − 3ψ), axial strains neglected (Δ the same at B
  // and C), ψ = Δ/h for both columns, antisymmetric so θB = θC = θ:
  //   joint B: (2EI/h)(2θ − 3Δ/h) + (2EI/L)(3θ) = 0  =>  θ = 3Δ / (h (2 + 3k)), k = h/L
  //   storey shear: H = −ΣM_columns / h = (4EI/h²)(6Δ/h − 3θ) = (12EIΔ/h³)(1 + 6k)/(2 + 3k)
  //   =>  Δ = H h³ (2 + 3k) / (12 EI (1 + 6k)).
  // Checks: k → ∞ gives H h³/(24EI) (two fixed-fixed columns), k → 0 gives H h³/(6EI) (two
  // cantilevers).
  const double h = 300, L = 400, H_N = 10, k = h / L;
  FrameModel model;
  model.nodes_mm = {{0, 0, 0}, {0, 0, h}, {L, 0, h}, {L, 0, 0}};
  model.rods = {{0, 1}, {1, 2}, {3, 2}};
  model.section = steel_8mm();
  model.supports = {{0, Support::fixed}, {3, Support::fixed}};
  model.loads = {{1, {H_N, 0, 0}}};
  const FrameSolution solution = FrameSolver::solve(model, "t");
  const double closed_form_mm = H_N * h * h * h * (2 + 3 * k) / (12 * EI() * (1 + 6 * k));
  const double sway_mm = (solution.displacement[1][0] + solution.displacement[2][0]) / 2;
  // The FE also stretches the members; for 8 mm rods 300 mm long that is far below 0.5 %.
  EXPECT_NEAR(sway_mm, closed_form_mm, 0.005 * closed_form_mm);
  RecordProperty("closed_form_mm", std::to_string(closed_form_mm));
  RecordProperty("fe_mm", std::to_string(sway_mm));
  // Each base takes half the shear (antisymmetry).
  EXPECT_NEAR(solution.reaction[0][0], -H_N / 2, 0.005 * H_N);
  EXPECT_NEAR(solution.reaction[3][0], -H_N / 2, 0.005 * H_N);
}

// The 2×2×2 lattice (a 100 mm cube): 12 edges, and one diagonal per face when `diagonals`.
FrameModel cube(bool diagonals) {
  FrameModel model;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) model.nodes_mm.push_back({100.0 * x, 100.0 * y, 100.0 * z});
  // Node index = x + 2y + 4z.
  model.rods = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  if (diagonals)
    model.rods.insert(model.rods.end(), {{0, 3}, {4, 7}, {0, 5}, {2, 7}, {0, 6}, {1, 7}});
  model.section = steel_8mm();
  for (int node = 0; node < 4; ++node) model.supports.push_back({node, Support::pinned});
  model.loads = {{4, {3, -1, -20}}, {5, {0, 2, -15}}, {6, {-4, 0, -10}}, {7, {1, 5, -25}}};
  return model;
}

TEST(FrameSolver, CubeReactionsBalanceTheLoads) {
  const FrameModel model = cube(true);
  const FrameSolution solution = FrameSolver::solve(model, "t");
  Vec3 force_sum, moment_sum;  // about the origin
  double load_scale_N = 0;
  for (const PointLoad& load : model.loads) {
    force_sum += load.force_N;
    moment_sum += cross(model.nodes_mm[load.node], load.force_N);
    load_scale_N += norm(load.force_N);
  }
  for (std::size_t node = 0; node < model.nodes_mm.size(); ++node) {
    force_sum += reaction_force(solution, static_cast<int>(node));
    moment_sum += cross(model.nodes_mm[node], reaction_force(solution, static_cast<int>(node)));
    moment_sum += reaction_moment(solution, static_cast<int>(node));
  }
  EXPECT_LT(norm(force_sum) / load_scale_N, 1e-9);
  EXPECT_LT(norm(moment_sum) / (load_scale_N * 100 * std::sqrt(3.0)), 1e-9);
  RecordProperty("force_residual", std::to_string(norm(force_sum) / load_scale_N));
  // Pinned nodes turn freely: no reaction moments.
  for (int node = 0; node < 4; ++node) EXPECT_EQ(norm(reaction_moment(solution, node)), 0);
  for (int node = 4; node < 8; ++node) EXPECT_EQ(norm(reaction_force(solution, node)), 0);
}

TEST(FrameSolver, HasSixDofsPerNode) {
  const FrameSolution solution = FrameSolver::solve(cube(true), "t");
  EXPECT_EQ(solution.dof_count, 48u);
  EXPECT_EQ(solution.free_dof_count, 48u - 4 * 3);  // four pins hold 3 DOFs each
  EXPECT_EQ(solution.displacement.size(), 8u);
  EXPECT_EQ(solution.reaction.size(), 8u);
  EXPECT_EQ(solution.rod_end_forces.size(), 18u);
  EXPECT_EQ(solution.node_stress_MPa.size(), 8u);
  const FrameSolution fixed = FrameSolver::solve(l_frame(300, 200), "t");
  EXPECT_EQ(fixed.dof_count, 18u);
  EXPECT_EQ(fixed.free_dof_count, 12u);
}

TEST(FrameSolver, RodPinnedAtOneEndIsAMechanism) {
  FrameModel model = cantilever({1, 0, 0}, {0, 0, -kP_N});
  model.supports = {{0, Support::pinned}};
  const std::string message = solve_error(model);
  EXPECT_THAT(message, HasSubstr("scaffold.yaml: the scaffold is a mechanism: node "));
  EXPECT_THAT(message, ::testing::ContainsRegex("node [01] can move freely in (translation "
                                                "along|rotation about) [XYZ]"));
}

TEST(FrameSolver, StraightChainPinnedAtBothEndsTwistsFreely) {
  // Rigid joints hold every mode but the chain's spin about its own axis: the solver names a
  // rotation about that axis (which also checks that the pivot maps back to the right DOF).
  const std::pair<Vec3, const char*> axes[] = {{{1, 0, 0}, "rotation about X"},
                                               {{0, 1, 0}, "rotation about Y"},
                                               {{0, 0, 1}, "rotation about Z"}};
  for (const auto& [axis, motion] : axes) {
    FrameModel model;
    model.nodes_mm = {{0, 0, 0}, 150.0 * axis, 300.0 * axis, 450.0 * axis};
    model.rods = {{0, 1}, {1, 2}, {2, 3}};
    model.section = steel_8mm();
    model.supports = {{0, Support::pinned}, {3, Support::pinned}};
    const Vec3 across = cross(axis, Vec3{0.6, 0.48, 0.64});
    model.loads = {{1, kP_N * across}};
    const std::string message = solve_error(model);
    EXPECT_THAT(message, HasSubstr("the scaffold is a mechanism"));
    EXPECT_THAT(message, HasSubstr(std::string("can move freely in ") + motion));
  }
  // Oblique, the spin mixes rx, ry and rz; it is still reported as a rotation.
  FrameModel model;
  const Vec3 axis{1.0 / 3, 2.0 / 3, 2.0 / 3};
  model.nodes_mm = {{0, 0, 0}, 150.0 * axis, 300.0 * axis};
  model.rods = {{0, 1}, {1, 2}};
  model.section = steel_8mm();
  model.supports = {{0, Support::pinned}, {2, Support::pinned}};
  EXPECT_THAT(solve_error(model), HasSubstr("can move freely in rotation about"));
  // Fixing one end holds the spin.
  model.supports[0].second = Support::fixed;
  model.loads = {{1, {0, 0, -kP_N}}};
  EXPECT_GT(FrameSolver::solve(model, "t").compliance_Nmm, 0);
}

TEST(FrameSolver, NodeWithoutRodsIsFree) {
  FrameModel model = cantilever({1, 0, 0}, {0, 0, -kP_N});
  model.nodes_mm.push_back({0, 500, 0});
  EXPECT_THAT(solve_error(model), HasSubstr("node 2 can move freely in translation along X"));
}

TEST(FrameSolver, BadInputNamesTheItem) {
  FrameModel model = cantilever({1, 0, 0}, {0, 0, -kP_N});
  model.supports.clear();
  EXPECT_THAT(solve_error(model), HasSubstr("scaffold.yaml: the scaffold has no supports"));

  model = cube(false);
  model.loads[2].node = 12;
  EXPECT_EQ(solve_error(model),
            "scaffold.yaml: load 2 is on node 12, but the scaffold has 8 nodes (0..7)");
  model = cube(false);
  model.loads = {{99, {0, 0, -1}}};
  EXPECT_THAT(solve_error(model), HasSubstr("load 0 is on node 99"));
  model = cube(false);
  model.supports.push_back({-1, Support::fixed});
  EXPECT_THAT(solve_error(model), HasSubstr("support 4 is on node -1"));

  model = cube(false);
  model.rods.push_back({3, 8});
  EXPECT_THAT(solve_error(model), HasSubstr("rod 12 joins node 3 to node 8, but the scaffold"));
  model.rods.back() = {5, 5};
  EXPECT_THAT(solve_error(model), HasSubstr("rod 12 joins node 5 to itself"));
  model = cube(false);
  model.nodes_mm.push_back(model.nodes_mm[7]);
  model.rods.push_back({7, 8});
  EXPECT_THAT(solve_error(model), HasSubstr("rod 12 (node 7 to node 8) has zero length"));

  for (double RodSection::*field :
       {&RodSection::diameter_mm, &RodSection::E_MPa, &RodSection::G_MPa}) {
    model = cube(false);
    model.section.*field = 0;
    EXPECT_THAT(solve_error(model), HasSubstr("must be positive, got 0"));
  }
}

TEST(FrameSolver, AddedMembersNeverRaiseCompliance) {
  // A square panel in the XZ plane fixed at its feet, pushed sideways at the top: a rigid-joint
  // frame that sways in bending until a diagonal braces it. (Pinned feet on one line would
  // leave it a hinge about that line.)
  FrameModel panel;
  panel.nodes_mm = {{0, 0, 0}, {200, 0, 0}, {200, 0, 200}, {0, 0, 200}};
  panel.rods = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  panel.section = steel_8mm();
  panel.supports = {{0, Support::fixed}, {1, Support::fixed}};
  panel.loads = {{3, {kP_N, 0, 0}}};
  const double open_Nmm = FrameSolver::solve(panel, "t").compliance_Nmm;
  EXPECT_GT(open_Nmm, 0);
  panel.rods.push_back({0, 2});
  const double braced_Nmm = FrameSolver::solve(panel, "t").compliance_Nmm;
  EXPECT_GT(braced_Nmm, 0);
  EXPECT_LT(braced_Nmm, 0.01 * open_Nmm);  // the diagonal takes the shear axially

  // The cube's face diagonals, added one at a time.
  FrameModel lattice = cube(false);
  const FrameModel braced_cube = cube(true);
  const std::vector<std::pair<int, int>> diagonals(braced_cube.rods.begin() + 12,
                                                   braced_cube.rods.end());
  double previous_Nmm = FrameSolver::solve(lattice, "t").compliance_Nmm;
  for (const auto& diagonal : diagonals) {
    lattice.rods.push_back(diagonal);
    const double compliance_Nmm = FrameSolver::solve(lattice, "t").compliance_Nmm;
    EXPECT_GT(compliance_Nmm, 0);
    EXPECT_LE(compliance_Nmm, previous_Nmm * (1 + 1e-12));
    previous_Nmm = compliance_Nmm;
  }
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold

// The scaffold rules (§2.5), the three refinements of spec 001 §3 (geometry, rod splits, the
// rules dropping candidates), the ranking, and the refinement loop on an overloaded portal and
// cube and on the spec's 150 mm, 6 kg cube.
#include "geometry/wire_scaffold/refinement.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "core/input_error.hpp"
#include "geometry/vec3_ops.hpp"
#include "geometry/wire_scaffold/refinement_loop.hpp"
#include "geometry/wire_scaffold/scaffold_rules.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using namespace test;

constexpr double kYield_MPa = 250;

std::vector<std::string> texts(const std::vector<RuleViolation>& violations) {
  std::vector<std::string> out;
  for (const RuleViolation& violation : violations) out.push_back(violation.what);
  return out;
}

double distance_to_line(const Vec3& p, const Vec3& a, const Vec3& b) {
  return norm(cross(p - a, normalized(b - a)));
}

bool has_rod(const FrameModel& model, int a, int b) {
  return std::any_of(model.rods.begin(), model.rods.end(), [&](const auto& rod) {
    return (rod.first == a && rod.second == b) || (rod.first == b && rod.second == a);
  });
}

// A triangle (nodes 0, 1, 2) in a tilted plane, node 0 at a 70° corner: legs of `size_mm` and
// 0.9 size_mm. Rods 0–1 and 0–2, and 1–2 when `closed`. Node 0 fixed, a load at node 1.
FrameModel tilted_triangle(double size_mm, bool closed) {
  // u and w: orthonormal, spanning a plane tilted against every axis.
  const Vec3 u = normalized(Vec3{2, 1, 2});
  const Vec3 w = normalized(cross(u, cross(Vec3{0, 0, 1}, u)));
  const double angle = 70 * std::numbers::pi / 180;
  FrameModel model;
  const Vec3 origin{10, 20, 30};
  model.nodes_mm = {origin, origin + size_mm * u,
                    origin + 0.9 * size_mm * (std::cos(angle) * u + std::sin(angle) * w)};
  model.rods = {{0, 1}, {2, 0}};
  if (closed) model.rods.push_back({1, 2});
  model.section = steel_3175();
  model.supports = {{0, Support::fixed}};
  model.loads = {{1, {0, 0, -1}}};
  return model;
}

const std::vector<double> kTriangleStress_MPa = {300, 120, 80};

Candidate candidate(const FrameModel& model, int type) {
  const std::optional<Candidate> made = make_candidate(model, kTriangleStress_MPa, type, 0, 1, 2);
  EXPECT_TRUE(made.has_value());
  return made.value_or(Candidate{});
}

TEST(ScaffoldRules, ViolationsNameTheRodNodesAndAngle) {
  const double angle = 28.4 * std::numbers::pi / 180;
  FrameModel model;
  model.nodes_mm = {
      {0, 0, 0},
      {100, 0, 0},
      {100 * std::cos(angle), 100 * std::sin(angle), 0},  // 28.4° from node 1, seen from node 0
      {0, 0, 300},
      {0, 0, 321.3},
      {200, 0, 0},
      {212, 0, 0},
  };
  model.rods = {{0, 1}, {0, 2}, {3, 4}, {1, 5}, {5, 3}};  // node 6 has no rod
  model.section = steel_3175();
  model.supports = {{0, Support::pinned}};
  // Nodes 3 and 4 are also too close, but rod 2 already says so.
  EXPECT_THAT(texts(rule_violations(model, ScaffoldRules{})),
              ElementsAre("rod 2 (nodes 3–4) is 21.3 mm long, under the 30 mm minimum",
                          "nodes 5 and 6 are 12.0 mm apart, under the 30 mm minimum",
                          "rods 0 and 1 meet at node 0 at 28.4°, under the 35° minimum"));
  EXPECT_EQ(error_message([&] { require_rules(model, ScaffoldRules{}, "scaffold.yaml"); }),
            "scaffold.yaml: rod 2 (nodes 3–4) is 21.3 mm long, under the 30 mm minimum (and 2 "
            "more)");
  // Other limits, other violations.
  EXPECT_THAT(texts(rule_violations(model, ScaffoldRules{15, 30})),
              ElementsAre("nodes 5 and 6 are 12.0 mm apart, under the 15 mm minimum",
                          "rods 0 and 1 meet at node 0 at 28.4°, under the 30° minimum"));
  EXPECT_TRUE(rule_violations(model, ScaffoldRules{10, 20}).empty());
}

TEST(ScaffoldRules, LimitsAreInclusiveAndNearMissesShowEnoughDecimals) {
  FrameModel model;
  model.nodes_mm = {{0, 0, 0}, {30, 0, 0}, {0, 29.99, 0}};
  model.rods = {{0, 1}, {0, 2}};
  EXPECT_THAT(texts(rule_violations(model, ScaffoldRules{})),
              ElementsAre("rod 1 (nodes 0–2) is 29.99 mm long, under the 30 mm minimum"));
  model.nodes_mm[2] = {0, 30, 0};  // exactly the minimum: kept
  EXPECT_TRUE(rule_violations(model, ScaffoldRules{}).empty());
  model.nodes_mm[2] = {0, 30 * (1 - 1e-12), 0};  // under it by round-off only: kept
  EXPECT_TRUE(rule_violations(model, ScaffoldRules{}).empty());
  // Exactly 35° is kept; 34.96° is not.
  for (const double degrees : {35.0, 34.96}) {
    const double angle = degrees * std::numbers::pi / 180;
    model.nodes_mm[2] = {100 * std::cos(angle), 100 * std::sin(angle), 0};
    const auto violations = texts(rule_violations(model, ScaffoldRules{}));
    if (degrees == 35.0) {
      EXPECT_TRUE(violations.empty());
    } else {
      EXPECT_THAT(violations,
                  ElementsAre("rods 0 and 1 meet at node 0 at 34.96°, under the 35° minimum"));
    }
  }
}

TEST(ScaffoldRules, BadRulesAreInputErrors) {
  const FrameModel model = square_portal(300, 1);
  EXPECT_EQ(error_message([&] {
              require_rules(model, ScaffoldRules{-1, 35}, "s.yaml");
            }),
            "s.yaml: the minimum rod length must be a finite length of 0 mm or more, got -1 mm");
  EXPECT_THAT(error_message([&] {
                require_rules(model, ScaffoldRules{30, 180}, "s.yaml");
              }),
              HasSubstr("the minimum angle between rods must be from 0°"));
  EXPECT_NO_THROW(require_rules(model, ScaffoldRules{}, "s.yaml"));
}

TEST(ScaffoldRules, RodClashesAreRodsThatPassThroughEachOther) {
  // The square's diagonal 0–2 and a new rod 4–5 across it at its middle, 1 mm out of plane.
  FrameModel model = square_portal(300, 1);
  model.rods.push_back({0, 2});
  model.nodes_mm.push_back({250, 1, 50});
  model.nodes_mm.push_back({50, 1, 250});
  model.rods.push_back({4, 5});
  EXPECT_THAT(texts(rod_clashes(model.nodes_mm, model.rods, 3.175, 5)),
              ElementsAre("rods 5 (nodes 4–5) and 4 (nodes 0–2) pass 1.0 mm apart with no "
                          "connector joining them, under the 3.175 mm clearance"));
  EXPECT_TRUE(rod_clashes(model.nodes_mm, model.rods, 0.5, 5).empty());
  // Rods that share a node never clash (the angle rule covers them).
  EXPECT_TRUE(rod_clashes(model.nodes_mm, model.rods, 3.175, 4).size() == 1);
}

TEST(Refinement, Type1FollowsTheStressRatiosAndCrossesInside) {
  const FrameModel model = tilted_triangle(200, true);
  const Candidate c = candidate(model, 1);
  ASSERT_EQ(c.new_nodes.size(), 3u);
  const Vec3 &vi = model.nodes_mm[0], &vj = model.nodes_mm[1], &vk = model.nodes_mm[2];
  const double alpha = 120.0 / (120 + 300), beta = 80.0 / (80 + 300);
  const Vec3 vij = c.model.nodes_mm[c.new_nodes[0]], vik = c.model.nodes_mm[c.new_nodes[1]];
  const Vec3 vc = c.model.nodes_mm[c.new_nodes[2]];
  EXPECT_LT(norm(vij - (vi + alpha * (vj - vi))), 1e-9);
  EXPECT_LT(norm(vik - (vi + beta * (vk - vi))), 1e-9);
  EXPECT_LT(distance_to_line(vc, vij, vk), 1e-9);
  EXPECT_LT(distance_to_line(vc, vik, vj), 1e-9);
  // Inside: positive barycentric weights (areas against the triangle's normal), and those of
  // the cevians' crossing by mass points: w_i : w_j : w_k = (1−α)(1−β) : α(1−β) : β(1−α).
  const Vec3 normal = cross(vj - vi, vk - vi);
  const double area = dot(normal, normal);
  const double wi = dot(cross(vj - vc, vk - vc), normal) / area;
  const double wj = dot(cross(vk - vc, vi - vc), normal) / area;
  const double wk = dot(cross(vi - vc, vj - vc), normal) / area;
  EXPECT_GT(wi, 0);
  EXPECT_GT(wj, 0);
  EXPECT_GT(wk, 0);
  EXPECT_NEAR(wi + wj + wk, 1, 1e-12);
  const double mi = (1 - alpha) * (1 - beta), mj = alpha * (1 - beta), mk = beta * (1 - alpha);
  EXPECT_NEAR(wj / wi, mj / mi, 1e-9);
  EXPECT_NEAR(wk / wi, mk / mi, 1e-9);
  // V_c is linked to V_i, V_j, V_k, V_ij and V_ik; the added length is those five links.
  double links_mm = 0;
  for (const Vec3& end : {vi, vj, vk, vij, vik}) links_mm += norm(end - vc);
  EXPECT_NEAR(c.added_length_mm, links_mm, 1e-9);
  for (int end : {0, 1, 2, c.new_nodes[0], c.new_nodes[1]})
    EXPECT_TRUE(has_rod(c.model, c.new_nodes[2], end)) << end;
}

TEST(Refinement, Type2IsAtTheCentroidAndType3AtTheMidpoints) {
  const FrameModel model = tilted_triangle(200, true);
  const Vec3 &vi = model.nodes_mm[0], &vj = model.nodes_mm[1], &vk = model.nodes_mm[2];
  const Candidate two = candidate(model, 2);
  ASSERT_EQ(two.new_nodes.size(), 1u);
  const Vec3 vc = two.model.nodes_mm[two.new_nodes[0]];
  EXPECT_LT(norm(vc - (vi + vj + vk) * (1.0 / 3)), 1e-12);
  for (int end : {0, 1, 2}) EXPECT_TRUE(has_rod(two.model, two.new_nodes[0], end));
  EXPECT_NEAR(two.added_length_mm, norm(vi - vc) + norm(vj - vc) + norm(vk - vc), 1e-9);

  const Candidate three = candidate(model, 3);
  ASSERT_EQ(three.new_nodes.size(), 2u);
  const Vec3 mij = three.model.nodes_mm[three.new_nodes[0]];
  const Vec3 mik = three.model.nodes_mm[three.new_nodes[1]];
  EXPECT_LT(norm(mij - 0.5 * (vi + vj)), 1e-12);
  EXPECT_LT(norm(mik - 0.5 * (vi + vk)), 1e-12);
  EXPECT_TRUE(has_rod(three.model, three.new_nodes[0], three.new_nodes[1]));
  EXPECT_NEAR(three.added_length_mm, norm(mik - mij), 1e-12);
}

TEST(Refinement, InsertedNodesSplitTheirRods) {
  const FrameModel model = tilted_triangle(200, true);
  const std::size_t nodes = model.nodes_mm.size(), rods = model.rods.size();
  // type: (added nodes, added rods)
  const std::pair<std::size_t, std::size_t> added[] = {{3, 7}, {1, 3}, {2, 3}};
  for (int type = 1; type <= 3; ++type) {
    SCOPED_TRACE(type);
    const Candidate c = candidate(model, type);
    EXPECT_EQ(c.model.nodes_mm.size(), nodes + added[type - 1].first);
    EXPECT_EQ(c.model.rods.size(), rods + added[type - 1].second);
    EXPECT_EQ(c.model.loads.size(), model.loads.size());  // new nodes: no load, no support
    EXPECT_EQ(c.model.supports.size(), model.supports.size());
    for (std::size_t n = 0; n < nodes; ++n)
      EXPECT_EQ(norm(c.model.nodes_mm[n] - model.nodes_mm[n]), 0);
    if (type == 2) {
      EXPECT_TRUE(has_rod(c.model, 0, 1) && has_rod(c.model, 0, 2) && has_rod(c.model, 1, 2));
      continue;
    }
    const int on_ij = c.new_nodes[0], on_ik = c.new_nodes[1];
    EXPECT_FALSE(has_rod(c.model, 0, 1));
    EXPECT_FALSE(has_rod(c.model, 0, 2));
    EXPECT_TRUE(has_rod(c.model, 0, on_ij) && has_rod(c.model, on_ij, 1));
    EXPECT_TRUE(has_rod(c.model, 0, on_ik) && has_rod(c.model, on_ik, 2));
    EXPECT_TRUE(has_rod(c.model, 1, 2));  // j–k is not touched
  }
}

TEST(Refinement, SplitsLeaveTheSolutionAlone) {
  // A split node on a rod carries the rod's end loads exactly: V_ij alone changes nothing, so
  // any change in compliance comes from the links. Checked through type 3 without its link.
  FrameModel model = tilted_triangle(200, true);
  Candidate c = candidate(model, 3);
  c.model.rods.resize(c.first_link_rod);
  const double before = FrameSolver::solve(model, "t").compliance_Nmm;
  const double after = FrameSolver::solve(c.model, "t").compliance_Nmm;
  EXPECT_NEAR(after, before, 1e-9 * before);
}

TEST(Refinement, NeedsBothRodsAtTheNodeButNotTheThirdSide) {
  const FrameModel open = tilted_triangle(200, false);
  for (int type = 1; type <= 3; ++type)
    EXPECT_TRUE(make_candidate(open, kTriangleStress_MPa, type, 0, 1, 2).has_value());
  // Node 1 has rod 1–0 but no rod 1–2.
  EXPECT_FALSE(make_candidate(open, kTriangleStress_MPa, 3, 1, 0, 2).has_value());
  EXPECT_FALSE(make_candidate(open, kTriangleStress_MPa, 4, 0, 1, 2).has_value());
}

TEST(Refinement, CandidatesThatBreakTheRulesAreDropped) {
  FrameSolution solution;
  solution.node_stress_MPa = {300, 100, 100};
  // 50 mm: every type makes a rod under 30 mm (midpoints at 25 mm, the centroid 23.6 mm from
  // the corner, type 1's splits at α = 1/4 of the legs).
  FrameModel small = tilted_triangle(50, true);
  EXPECT_TRUE(candidates_at(small, solution, 0, ScaffoldRules{}).empty());
  // The same model passes looser rules; all three types are built.
  EXPECT_EQ(candidates_at(small, solution, 0, ScaffoldRules{5, 10}).size(), 3u);
  // A 60 mm right triangle: type 3's halves are exactly 30 mm and stay; type 2's centroid is
  // 28.3 mm from the corner and type 1's V_ij 15 mm from it.
  FrameModel right;
  right.nodes_mm = {{0, 0, 0}, {60, 0, 0}, {0, 60, 0}};
  right.rods = {{0, 1}, {0, 2}, {1, 2}};
  right.section = steel_3175();
  right.supports = {{0, Support::fixed}};
  const std::vector<Candidate> kept = candidates_at(right, solution, 0, ScaffoldRules{});
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].type, 3);
  EXPECT_TRUE(rule_violations(kept[0].model, ScaffoldRules{}).empty());
}

TEST(Refinement, CandidatesWhoseRodsCrossAnotherAreDropped) {
  // A square with diagonal 0–2. At node 1 (neighbours 0, 2), the triangle 1, 0, 2 has the
  // diagonal as its third side: type 3 is kept. At node 0 the pair (1, 3) is a triangle whose
  // middle the diagonal crosses: type 3's link would pass through it.
  FrameModel model = square_portal(300, 1);
  model.rods.push_back({0, 2});
  FrameSolution solution;
  solution.node_stress_MPa = {300, 200, 100, 150};
  ASSERT_TRUE(make_candidate(model, solution.node_stress_MPa, 3, 0, 1, 3).has_value());
  for (const Candidate& c : candidates_at(model, solution, 0, ScaffoldRules{}))
    EXPECT_FALSE(c.j == 1 && c.k == 3) << "type " << c.type;
  const std::vector<Candidate> at_1 = candidates_at(model, solution, 1, ScaffoldRules{});
  EXPECT_TRUE(
      std::any_of(at_1.begin(), at_1.end(), [](const Candidate& c) { return c.type == 3; }));
}

TEST(Refinement, RegionOfInterestIsTheTwoHighestStressNeighboursFirst) {
  const FrameModel model = cube(150, {0, 0, -10});
  FrameSolution solution;
  solution.node_stress_MPa = {300, 10, 20, 30, 40, 50, 60, 70};
  // Node 0's neighbours: 1, 2, 4 (edges) and 3, 5, 6 (diagonals); by stress 6, 5, 4, 3, 2, 1.
  const std::vector<Candidate> candidates = candidates_at(model, solution, 0, ScaffoldRules{5, 5});
  ASSERT_FALSE(candidates.empty());
  EXPECT_EQ(candidates.front().j, 6);
  EXPECT_EQ(candidates.front().k, 5);
  EXPECT_LE(candidates.size(), 9u);  // three triangles at most, three types each
}

TEST(RefinementLoop, RankingIsByAverageStressThenAddedLength) {
  std::vector<CandidateResult> results(4);
  results[0] = {1, 0, 1, 2, 80.0, 0, 300, 0, false};
  results[1] = {2, 0, 1, 2, 70.0 + 1e-9, 0, 100, 0, false};  // ties with [2] to round-off
  results[2] = {3, 0, 1, 2, 70.0, 0, 200, 0, false};
  results[3] = {3, 0, 2, 3, 60.0, 0, 900, 0, false};
  rank_candidates(results);
  std::vector<double> lengths;
  for (const auto& r : results) lengths.push_back(r.added_length_mm);
  EXPECT_THAT(lengths, ElementsAre(900, 100, 200, 300));
}

TEST(RefinementLoop, RankingByMaxStressPutsTheLowestMaximumFirst) {
  std::vector<CandidateResult> results(3);
  results[0] = {1, 0, 1, 2, 50.0, 400, 300, 0, false};  // the lowest average, the highest max
  results[1] = {2, 0, 1, 2, 90.0, 200, 100, 0, false};
  results[2] = {3, 0, 1, 2, 80.0, 200, 200, 0, false};  // ties with [1] on max: average decides
  rank_candidates(results, RankBy::max_stress);
  std::vector<double> lengths;
  for (const auto& r : results) lengths.push_back(r.added_length_mm);
  EXPECT_THAT(lengths, ElementsAre(200, 100, 300));
  rank_candidates(results);  // the paper's order
  lengths.clear();
  for (const auto& r : results) lengths.push_back(r.added_length_mm);
  EXPECT_THAT(lengths, ElementsAre(300, 200, 100));
  EXPECT_STREQ(to_string(RankBy::max_stress), "max_stress");
}

// Every step's candidates ranked, the choice the first that keeps the compliance, the
// compliance never rising, and the figures chained from step to step.
void expect_consistent_history(const RefinementReport& report) {
  double compliance = 0;
  for (std::size_t s = 0; s < report.steps.size(); ++s) {
    SCOPED_TRACE(::testing::Message() << "step " << s);
    const RefinementStep& step = report.steps[s];
    if (s > 0) {
      EXPECT_DOUBLE_EQ(step.compliance_before_Nmm, compliance);
    }
    for (std::size_t n = 1; n < step.candidates.size(); ++n) {
      const CandidateResult &a = step.candidates[n - 1], &b = step.candidates[n];
      EXPECT_LE(a.average_stress_MPa, b.average_stress_MPa + 1e-6);
      if (std::abs(a.average_stress_MPa - b.average_stress_MPa) < 1e-7) {
        EXPECT_LE(a.added_length_mm, b.added_length_mm);
      }
    }
    if (step.chosen < 0) continue;
    const CandidateResult& chosen = step.candidates[step.chosen];
    EXPECT_FALSE(chosen.raises_compliance);
    EXPECT_EQ(step.compliance_rejections, step.chosen);
    EXPECT_LE(step.compliance_after_Nmm, step.compliance_before_Nmm * (1 + 1e-9));
    EXPECT_EQ(step.compliance_after_Nmm, chosen.compliance_Nmm);
    EXPECT_EQ(chosen.i, step.node);
    compliance = step.compliance_after_Nmm;
  }
}

// Runs the loop, then again with each shorter iteration limit to check the model after every
// accepted step against the rules (and that a shorter run is the same run cut short).
RefinementReport refine_and_check(const FrameModel& model, int max_iterations) {
  const RefinementReport report =
      refine(model, kYield_MPa, ScaffoldRules{}, max_iterations, "scaffold.yaml");
  const std::string reason = to_string(report.stop);
  EXPECT_TRUE(reason == "below yield" || reason == "no candidate keeps the rules" ||
              reason == "iteration limit")
      << reason;
  EXPECT_EQ(report.stuck_node >= 0, report.stop == StopReason::no_candidate_keeps_rules);
  if (report.stop == StopReason::below_yield) {
    EXPECT_LE(report.max_stress_after_MPa, kYield_MPa);
  } else {
    EXPECT_GT(report.max_stress_after_MPa, kYield_MPa);
  }
  expect_consistent_history(report);
  for (int limit = 1; limit <= static_cast<int>(report.steps.size()); ++limit) {
    const RefinementReport partial = refine(model, kYield_MPa, ScaffoldRules{}, limit, "t");
    EXPECT_THAT(texts(rule_violations(partial.model, ScaffoldRules{})), ElementsAre()) << limit;
    EXPECT_THAT(texts(rod_clashes(partial.model.nodes_mm, partial.model.rods, 3.175, 0)),
                ElementsAre());
    const RefinementStep& last = partial.steps.back();
    EXPECT_EQ(last.candidates.size(), report.steps[limit - 1].candidates.size());
    if (last.chosen >= 0) {
      EXPECT_NEAR(partial.solution.compliance_Nmm, last.compliance_after_Nmm,
                  1e-12 * last.compliance_after_Nmm);
    }
  }
  return report;
}

void record_history(const RefinementReport& report) {
  ::testing::Test::RecordProperty("stop", to_string(report.stop));
  ::testing::Test::RecordProperty("max_stress_before_MPa",
                                  std::to_string(report.max_stress_before_MPa));
  ::testing::Test::RecordProperty("max_stress_after_MPa",
                                  std::to_string(report.max_stress_after_MPa));
  for (std::size_t s = 0; s < report.steps.size(); ++s) {
    const RefinementStep& step = report.steps[s];
    std::string line = "node " + std::to_string(step.node) + ", " +
                       std::to_string(step.candidates.size()) + " candidates";
    if (step.chosen >= 0) {
      const CandidateResult& c = step.candidates[step.chosen];
      line += ", type " + std::to_string(c.type) + " on (" + std::to_string(c.i) + "," +
              std::to_string(c.j) + "," + std::to_string(c.k) + ")";
    }
    line += ", max " + std::to_string(step.max_stress_before_MPa) + " -> " +
            std::to_string(step.max_stress_after_MPa) + " MPa, compliance " +
            std::to_string(step.compliance_before_Nmm) + " -> " +
            std::to_string(step.compliance_after_Nmm) + " Nmm";
    ::testing::Test::RecordProperty("step_" + std::to_string(s), line);
  }
}

TEST(RefinementLoop, OverloadedPortalIsBracedBelowYield) {
  // 12 N sideways bends the unbraced portal past yield at its feet; type 3's knee brace at the
  // worst foot (the only type the 35° rule leaves on a right angle) halves the compliance.
  const RefinementReport report = refine_and_check(square_portal(300, 12), 20);
  record_history(report);
  EXPECT_GT(report.max_stress_before_MPa, kYield_MPa);  // overstressed at first
  EXPECT_EQ(report.stop, StopReason::below_yield);
  ASSERT_EQ(report.steps.size(), 1u);
  const RefinementStep& step = report.steps[0];
  EXPECT_EQ(step.node, 0);  // a fixed foot
  EXPECT_EQ(step.candidates[step.chosen].type, 3);
  EXPECT_LT(step.compliance_after_Nmm, 0.6 * step.compliance_before_Nmm);
  EXPECT_EQ(report.model.nodes_mm.size(), 6u);
}

TEST(RefinementLoop, HeavierPortalRunsOutOfCandidates) {
  // At 30 N the knee braces nest until the next one would have 18.75 mm halves: the loop stops
  // unsafe at that node (spec 001 §3, stopping case 2).
  const RefinementReport report = refine_and_check(square_portal(300, 30), 20);
  record_history(report);
  EXPECT_EQ(report.stop, StopReason::no_candidate_keeps_rules);
  ASSERT_FALSE(report.steps.empty());
  EXPECT_EQ(report.stuck_node, report.steps.back().node);
  EXPECT_EQ(report.steps.back().chosen, -1);
  EXPECT_TRUE(report.steps.back().candidates.empty());
  EXPECT_LT(report.max_stress_after_MPa, report.max_stress_before_MPa);
}

TEST(RefinementLoop, OverloadedCubeReportsOneStopAndNeverSoftens) {
  // 2.5 kN down on each top node (linear analysis: buckling is not modelled) loads the braced
  // cube's rods axially; the loop keeps the rules and the compliance at every step.
  const FrameModel heavy = cube(150, {0, 0, -2500});
  const RefinementReport report = refine_and_check(heavy, 20);
  record_history(report);
  EXPECT_GT(report.max_stress_before_MPa, kYield_MPa);
  EXPECT_GE(report.steps.size(), 2u);
  EXPECT_EQ(report.compliance_rejections, 0);
}

TEST(RefinementLoop, CandidatesRaisingTheComplianceArePassedOver) {
  std::vector<CandidateResult> ranked(3);
  ranked[0].raises_compliance = true;
  ranked[1].raises_compliance = true;
  EXPECT_EQ(first_acceptable(ranked), 2);
  ranked[2].raises_compliance = true;
  EXPECT_EQ(first_acceptable(ranked), -1);
  EXPECT_EQ(first_acceptable({}), -1);
}

TEST(RefinementLoop, IterationLimitAndInputErrors) {
  const FrameModel portal = square_portal(300, 30);
  const RefinementReport none = refine(portal, kYield_MPa, ScaffoldRules{}, 0, "t");
  EXPECT_EQ(none.stop, StopReason::iteration_limit);
  EXPECT_TRUE(none.steps.empty());
  EXPECT_EQ(none.max_stress_after_MPa, none.max_stress_before_MPa);
  const RefinementReport two = refine_and_check(portal, 2);
  EXPECT_EQ(two.stop, StopReason::iteration_limit);
  EXPECT_EQ(two.steps.size(), 2u);
  EXPECT_STREQ(to_string(two.stop), "iteration limit");
  EXPECT_EQ(error_message([&] { refine(portal, 0, ScaffoldRules{}, 5, "s.yaml"); }),
            "s.yaml: the yield stress must be positive, got 0 MPa");
  EXPECT_THAT(error_message([&] { refine(portal, kYield_MPa, ScaffoldRules{}, -1, "s.yaml"); }),
              HasSubstr("iteration limit must be 0 or more, got -1"));
  FrameModel short_rod = portal;
  short_rod.nodes_mm[2].z = 20;
  short_rod.nodes_mm[3].z = 20;
  EXPECT_EQ(error_message([&] { refine(short_rod, kYield_MPa, ScaffoldRules{}, 5, "s.yaml"); }),
            "s.yaml: rod 1 (nodes 1–2) is 20.0 mm long, under the 30 mm minimum (and 1 more)");
}

TEST(RefinementLoop, SpecCubeHoldsSixKilograms) {
  // Spec 001 §6: 150 mm cube, 3.175 mm steel, bottom pinned, 58.84 N (6 kg) down on the top 4.
  const FrameModel spec_cube = cube(150, {0, 0, -58.84 / 4});
  const FrameSolution solution = FrameSolver::solve(spec_cube, "t");
  const double max_MPa =
      *std::max_element(solution.node_stress_MPa.begin(), solution.node_stress_MPa.end());
  RecordProperty("max_stress_MPa", std::to_string(max_MPa));
  EXPECT_LE(max_MPa, kYield_MPa);
  const RefinementReport report = refine(spec_cube, kYield_MPa, ScaffoldRules{}, 20, "t");
  EXPECT_EQ(report.stop, StopReason::below_yield);
  EXPECT_TRUE(report.steps.empty());
  EXPECT_LE(report.max_stress_after_MPa, kYield_MPa);
}

TEST(RefinementLoop, NamedRefinementsComeFirstAsTheirOwnSteps) {
  // The portal's top corner 3 braced by hand with a Type 3 (midpoints of 3–0 and 3–2), then left
  // to the loop; the named step does not count against max_iterations.
  const FrameModel portal = square_portal(300, 1);
  const RefinementReport report =
      refine(portal, kYield_MPa, ScaffoldRules{}, 0, "p", RankBy::average_stress,
             {{3, 3, 0, 2, "p.yaml:9: refine.apply[0]"}});
  ASSERT_EQ(report.steps.size(), 1u);
  const RefinementStep& step = report.steps[0];
  EXPECT_EQ(step.node, 3);
  ASSERT_EQ(step.candidates.size(), 1u);
  EXPECT_EQ(step.chosen, 0);
  EXPECT_EQ(step.candidates[0].type, 3);
  EXPECT_EQ(report.model.nodes_mm.size(), 6u);
  EXPECT_EQ(report.model.rods.size(), 7u);
  EXPECT_NEAR(report.model.nodes_mm[4].z, 150, 1e-9);  // the midpoint of 3–0
  EXPECT_NEAR(report.model.nodes_mm[5].x, 150, 1e-9);  // the midpoint of 3–2
  EXPECT_LE(step.compliance_after_Nmm, step.compliance_before_Nmm * (1 + 1e-9));
  EXPECT_EQ(report.stop, StopReason::below_yield);

  auto message = [&](NamedRefinement named) {
    return test::error_message([&] {
      refine(portal, kYield_MPa, ScaffoldRules{}, 0, "p", RankBy::average_stress, {named});
    });
  };
  EXPECT_EQ(message({1, 3, 0, 9, "p.yaml:9: refine.apply[0]"}),
            "p.yaml:9: refine.apply[0]: node 9 does not exist (the scaffold has 4 nodes here)");
  EXPECT_THAT(message({2, 3, 0, 1, "p.yaml:9: refine.apply[0]"}),
              HasSubstr("p.yaml:9: refine.apply[0]: type 2 of triangle (3, 0, 1) needs rods 3–0 "
                        "and 3–1"));
  // Type 3 on a 50 mm portal: its 25 mm halves break the 30 mm rule.
  EXPECT_THAT(test::error_message([&] {
                refine(square_portal(50, 1), kYield_MPa, ScaffoldRules{}, 0, "p",
                       RankBy::average_stress, {{3, 3, 0, 2, "p.yaml:9: refine.apply[0]"}});
              }),
              HasSubstr("p.yaml:9: refine.apply[0]: rod"));
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold

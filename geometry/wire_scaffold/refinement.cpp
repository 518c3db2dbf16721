#include "geometry/wire_scaffold/refinement.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "core/input_error.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

// The region of interest and two alternatives: enough choice, bounded work (9 solves a step).
constexpr std::size_t kMaxTriangles = 3;
// sin of the angle at V_i under this: j, i and k are on one line and make no triangle.
constexpr double kMinTriangleSine = 1e-6;

int rod_between(const FrameModel& model, int a, int b) {
  for (std::size_t r = 0; r < model.rods.size(); ++r) {
    const auto [p, q] = model.rods[r];
    if ((p == a && q == b) || (p == b && q == a)) return static_cast<int>(r);
  }
  return -1;
}

// S_far / (S_far + S_near): the new node lands nearer the higher-stress end (spec 001 §3).
double stress_ratio(double far_MPa, double near_MPa) {
  const double sum = far_MPa + near_MPa;
  return sum > 0 ? far_MPa / sum : 0.5;
}

int add_node(Candidate& candidate, const Vec3& position_mm) {
  candidate.model.nodes_mm.push_back(position_mm);
  const int node = static_cast<int>(candidate.model.nodes_mm.size()) - 1;
  candidate.new_nodes.push_back(node);
  return node;
}

// A new node on rod `rod`: the rod keeps its first node and ends at the new one, whose part to
// the old second node is appended. Collinear parts add no length.
int split_rod(Candidate& candidate, int rod, const Vec3& position_mm) {
  const int node = add_node(candidate, position_mm);
  auto& rods = candidate.model.rods;
  const int second = rods[rod].second;
  rods[rod].second = node;
  rods.emplace_back(node, second);
  return node;
}

void link(Candidate& candidate, int a, int b) {
  const auto& nodes = candidate.model.nodes_mm;
  candidate.model.rods.emplace_back(a, b);
  candidate.added_length_mm += norm(nodes[b] - nodes[a]);
}

// Type 1: the two split nodes by the stress ratios, V_c where the lines to the opposite
// corners cross; the splits go in before the links (first_link_rod).
void refine_type1(Candidate& c, const std::vector<double>& S, int rod_ij, int rod_ik) {
  const std::vector<Vec3> nodes = c.model.nodes_mm;  // a copy: splits append to the vector
  const Vec3 &vi = nodes[c.i], &vj = nodes[c.j], &vk = nodes[c.k];
  const double alpha = stress_ratio(S[c.j], S[c.i]);
  const double beta = stress_ratio(S[c.k], S[c.i]);
  const Vec3 vij = vi + alpha * (vj - vi), vik = vi + beta * (vk - vi);
  const int ij = split_rod(c, rod_ij, vij);
  const int ik = split_rod(c, rod_ik, vik);
  const int center = add_node(c, line_crossing(vij, vk, vik, vj));
  c.first_link_rod = c.model.rods.size();
  for (int end : {c.i, c.j, c.k, ij, ik}) link(c, center, end);
}

void refine_type2(Candidate& c) {
  const auto& nodes = c.model.nodes_mm;
  const Vec3 centroid = (1.0 / 3) * (nodes[c.i] + nodes[c.j] + nodes[c.k]);
  const int center = add_node(c, centroid);
  c.first_link_rod = c.model.rods.size();
  for (int end : {c.i, c.j, c.k}) link(c, center, end);
}

void refine_type3(Candidate& c, int rod_ij, int rod_ik) {
  const std::vector<Vec3> nodes = c.model.nodes_mm;
  const int mij = split_rod(c, rod_ij, 0.5 * (nodes[c.i] + nodes[c.j]));
  const int mik = split_rod(c, rod_ik, 0.5 * (nodes[c.i] + nodes[c.k]));
  c.first_link_rod = c.model.rods.size();
  link(c, mij, mik);
}

bool keeps_rules(const Candidate& candidate, const ScaffoldRules& rules) {
  const FrameModel& m = candidate.model;
  return rule_violations(m, rules).empty() &&
         rod_clashes(m.nodes_mm, m.rods, m.section.diameter_mm, candidate.first_link_rod).empty();
}

// The node's neighbours by stress, highest first (ties by index).
std::vector<int> neighbours_by_stress(const FrameModel& model, const std::vector<double>& S,
                                      int node) {
  std::vector<int> neighbours;
  for (const auto& [a, b] : model.rods) {
    const int other = a == node ? b : b == node ? a : -1;
    if (other >= 0 && std::find(neighbours.begin(), neighbours.end(), other) == neighbours.end())
      neighbours.push_back(other);
  }
  std::sort(neighbours.begin(), neighbours.end(),
            [&](int p, int q) { return S[p] != S[q] ? S[p] > S[q] : p < q; });
  return neighbours;
}

bool proper_triangle(const FrameModel& model, int i, int j, int k) {
  const Vec3 a = model.nodes_mm[j] - model.nodes_mm[i], b = model.nodes_mm[k] - model.nodes_mm[i];
  return norm(cross(a, b)) > kMinTriangleSine * norm(a) * norm(b);
}

// The neighbour pairs (j before k in stress order) that make a proper triangle with the node,
// by S_j + S_k descending, the first kMaxTriangles.
std::vector<std::pair<int, int>> best_triangles(const FrameModel& model,
                                                const std::vector<double>& S, int node) {
  const std::vector<int> neighbours = neighbours_by_stress(model, S, node);
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t p = 0; p < neighbours.size(); ++p)
    for (std::size_t q = p + 1; q < neighbours.size(); ++q)
      if (proper_triangle(model, node, neighbours[p], neighbours[q]))
        pairs.emplace_back(neighbours[p], neighbours[q]);
  // Stable: equal sums keep the neighbours' stress order.
  std::stable_sort(pairs.begin(), pairs.end(), [&](const auto& x, const auto& y) {
    return S[x.first] + S[x.second] > S[y.first] + S[y.second];
  });
  if (pairs.size() > kMaxTriangles) pairs.resize(kMaxTriangles);
  return pairs;
}

}  // namespace

Vec3 line_crossing(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  // Normal equations of [d1  −d2] (s, t)ᵀ ≈ p2 − p1; the determinant is |d1 × d2|².
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p2 - p1;
  const double a = dot(d1, d1), b = dot(d1, d2), c = dot(d2, d2);
  const double e = dot(d1, r), f = dot(d2, r);
  const double determinant = a * c - b * b;
  const double s = (c * e - b * f) / determinant;
  const double t = (b * e - a * f) / determinant;
  return 0.5 * ((p1 + s * d1) + (p2 + t * d2));
}

std::optional<Candidate> make_candidate(const FrameModel& model,
                                        const std::vector<double>& node_stress_MPa, int type, int i,
                                        int j, int k) {
  if (type < 1 || type > 3) return std::nullopt;
  const int rod_ij = rod_between(model, i, j), rod_ik = rod_between(model, i, k);
  if (rod_ij < 0 || rod_ik < 0 || j == k || !proper_triangle(model, i, j, k)) return std::nullopt;
  Candidate candidate{type, i, j, k, model, 0, {}, 0};
  if (type == 1) refine_type1(candidate, node_stress_MPa, rod_ij, rod_ik);
  if (type == 2) refine_type2(candidate);
  if (type == 3) refine_type3(candidate, rod_ij, rod_ik);
  return candidate;
}

std::vector<Candidate> candidates_at(const FrameModel& model, const FrameSolution& solution,
                                     int node, const ScaffoldRules& rules) {
  const std::vector<double>& S = solution.node_stress_MPa;
  if (S.size() != model.nodes_mm.size())
    throw std::invalid_argument(fmt::format("candidates_at: {} nodal stresses for {} nodes",
                                            S.size(), model.nodes_mm.size()));
  if (node < 0 || static_cast<std::size_t>(node) >= model.nodes_mm.size())
    throw InputError(fmt::format("refinement at node {}, but the scaffold has {} nodes", node,
                                 model.nodes_mm.size()));
  std::vector<Candidate> candidates;
  for (const auto& [j, k] : best_triangles(model, S, node))
    for (int type = 1; type <= 3; ++type) {
      std::optional<Candidate> candidate = make_candidate(model, S, type, node, j, k);
      if (candidate && keeps_rules(*candidate, rules)) candidates.push_back(std::move(*candidate));
    }
  return candidates;
}

}  // namespace zipfab::geometry::wire_scaffold

#include "geometry/wire_scaffold/scaffold_builder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>

#include "core/input_error.hpp"
#include "geometry/cgal/mesh_sections.hpp"
#include "geometry/cgal/mesh_simplifier.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
// The closed scaffold with the fewest nodes is a tetrahedron: merging further leaves no solid.
constexpr std::size_t kFewestNodes = 4;
// As in scaffold_rules.cpp: a value within round-off (relative) of a limit meets it.
constexpr double kLimitTolerance = 1e-9;
// The least-twist phase search: a grid over one sample spacing, then golden-section refinement.
constexpr int kPhaseGridSteps = 64;
constexpr int kPhaseRefineSteps = 40;

bool under(double value, double limit) {
  return value < limit * (1 - kLimitTolerance);
}

std::string where_of(const TriangleMesh& mesh) {
  return mesh.source().empty() ? std::string("the mesh") : mesh.source();
}

std::string show(const Vec3& v) {
  return fmt::format("({:g}, {:g}, {:g})", v.x, v.y, v.z);
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(norm(cross(a, b)), dot(a, b)) * 180 / std::numbers::pi;
}

// ---- auto mode

// A broken rule and the two nodes whose merging removes it.
struct Defect {
  int node_a = 0;
  int node_b = 0;
  std::string limit;    // "30 mm", "35°"
  std::string located;  // "rod 3 (nodes 2–7) is 21.3 mm long"
};

std::optional<Defect> shortest_rod(const FrameModel& g, const ScaffoldRules& rules) {
  std::optional<Defect> found;
  double shortest_mm = std::numeric_limits<double>::infinity();
  for (std::size_t r = 0; r < g.rods.size(); ++r) {
    const auto [a, b] = g.rods[r];
    const double length_mm = norm(g.nodes_mm[b] - g.nodes_mm[a]);
    if (!under(length_mm, rules.min_rod_mm) || length_mm >= shortest_mm) continue;
    shortest_mm = length_mm;
    found = Defect{a, b, fmt::format("{:g} mm", rules.min_rod_mm),
                   fmt::format("rod {} (nodes {}–{}) is {:.1f} mm long", r, a, b, length_mm)};
  }
  return found;
}

std::optional<Defect> closest_unjoined_nodes(const FrameModel& g, const ScaffoldRules& rules) {
  std::set<std::pair<int, int>> joined;
  for (const auto& [a, b] : g.rods) joined.insert({std::min(a, b), std::max(a, b)});
  std::optional<Defect> found;
  double closest_mm = std::numeric_limits<double>::infinity();
  const int count = static_cast<int>(g.nodes_mm.size());
  for (int a = 0; a < count; ++a)
    for (int b = a + 1; b < count; ++b) {
      const double gap_mm = norm(g.nodes_mm[b] - g.nodes_mm[a]);
      if (!under(gap_mm, rules.min_rod_mm) || gap_mm >= closest_mm || joined.count({a, b}))
        continue;
      closest_mm = gap_mm;
      found = Defect{a, b, fmt::format("{:g} mm", rules.min_rod_mm),
                     fmt::format("nodes {} and {} are {:.1f} mm apart", a, b, gap_mm)};
    }
  return found;
}

std::optional<Defect> narrowest_angle(const FrameModel& g, const ScaffoldRules& rules) {
  std::vector<std::vector<int>> rods_at(g.nodes_mm.size());
  for (std::size_t r = 0; r < g.rods.size(); ++r) {
    rods_at[g.rods[r].first].push_back(static_cast<int>(r));
    rods_at[g.rods[r].second].push_back(static_cast<int>(r));
  }
  auto rod_vector = [&](int r, int from) {
    const int to = g.rods[r].first == from ? g.rods[r].second : g.rods[r].first;
    return g.nodes_mm[to] - g.nodes_mm[from];
  };
  std::optional<Defect> found;
  double narrowest = std::numeric_limits<double>::infinity();
  for (std::size_t node = 0; node < rods_at.size(); ++node) {
    const int n = static_cast<int>(node);
    for (std::size_t p = 0; p < rods_at[node].size(); ++p)
      for (std::size_t q = p + 1; q < rods_at[node].size(); ++q) {
        const int rp = rods_at[node][p], rq = rods_at[node][q];
        const double angle = angle_deg(rod_vector(rp, n), rod_vector(rq, n));
        if (!under(angle, rules.min_angle_deg) || angle >= narrowest) continue;
        narrowest = angle;
        // Collapsing the shorter rod moves the node the least.
        const bool p_shorter = norm(rod_vector(rp, n)) <= norm(rod_vector(rq, n));
        const auto [a, b] = g.rods[p_shorter ? rp : rq];
        found = Defect{a, b, fmt::format("{:g}°", rules.min_angle_deg),
                       fmt::format("rods {} and {} meet at node {} at {:.1f}°", rp, rq, n, angle)};
      }
  }
  return found;
}

std::optional<Defect> first_defect(const FrameModel& g, const ScaffoldRules& rules) {
  if (auto rod = shortest_rod(g, rules)) return rod;
  if (auto gap = closest_unjoined_nodes(g, rules)) return gap;
  return narrowest_angle(g, rules);
}

// Node b joins node a at their midpoint; rods that become loops or repeats are dropped.
void merge_nodes(FrameModel& g, int a, int b) {
  if (a > b) std::swap(a, b);
  g.nodes_mm[a] = 0.5 * (g.nodes_mm[a] + g.nodes_mm[b]);
  g.nodes_mm.erase(g.nodes_mm.begin() + b);
  auto renumber = [&](int node) { return node == b ? a : node > b ? node - 1 : node; };
  std::set<std::pair<int, int>> seen;
  std::vector<std::pair<int, int>> rods;
  for (const auto& [p, q] : g.rods) {
    const int u = renumber(p), v = renumber(q);
    if (u == v || !seen.insert({std::min(u, v), std::max(u, v)}).second) continue;
    rods.emplace_back(u, v);
  }
  g.rods = std::move(rods);
}

// ---- sections mode

// A closed contour starting at its θ = 0 point, counter-clockwise about its unit normal.
struct Contour {
  std::vector<Vec3> points;  // points[0] is θ = 0
  std::vector<double> s_mm;  // arc length at each point, then the full length L at the end
  double length_mm() const { return s_mm.back(); }
};

double perimeter_mm(const std::vector<Vec3>& loop) {
  double total = 0;
  for (std::size_t k = 0; k < loop.size(); ++k)
    total += norm(loop[(k + 1) % loop.size()] - loop[k]);
  return total;
}

// Length-weighted, so that the facets' uneven spacing along the contour does not pull it.
Vec3 centroid(const std::vector<Vec3>& loop) {
  Vec3 sum;
  double total = 0;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const Vec3& p = loop[k];
    const Vec3& q = loop[(k + 1) % loop.size()];
    const double w = norm(q - p);
    sum += w * (0.5 * (p + q));
    total += w;
  }
  return total > 0 ? (1 / total) * sum : loop.front();
}

// Where the ray from the centre along x leaves the loop (the farthest crossing), as the index of
// the segment and the point; the vertex farthest along x when no segment crosses it.
std::pair<std::size_t, Vec3> ray_exit(const std::vector<Vec3>& loop, const Vec3& centre,
                                      const Vec3& x_axis, const Vec3& y_axis) {
  std::size_t best_segment = 0;
  Vec3 best_point = loop.front();
  double best_x = -std::numeric_limits<double>::infinity();
  bool crossed = false;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const Vec3& p = loop[k];
    const Vec3& q = loop[(k + 1) % loop.size()];
    const double yp = dot(p - centre, y_axis), yq = dot(q - centre, y_axis);
    if ((yp > 0) == (yq > 0)) continue;
    const Vec3 cut = p + (yp / (yp - yq)) * (q - p);
    const double x = dot(cut - centre, x_axis);
    if (x > 0 && x > best_x) best_x = x, best_segment = k, best_point = cut, crossed = true;
  }
  if (crossed) return {best_segment, best_point};
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const double x = dot(loop[k] - centre, x_axis);
    if (x > best_x) best_x = x, best_segment = k, best_point = loop[k];
  }
  return {best_segment, best_point};
}

Contour make_contour(std::vector<Vec3> loop, const Vec3& centre, const Vec3& normal,
                     const Vec3& x_axis) {
  double turning = 0;
  for (std::size_t k = 0; k < loop.size(); ++k)
    turning += dot(cross(loop[k] - centre, loop[(k + 1) % loop.size()] - centre), normal);
  if (turning < 0) std::reverse(loop.begin(), loop.end());
  const auto [segment, start] = ray_exit(loop, centre, x_axis, cross(normal, x_axis));
  Contour contour;
  contour.points.push_back(start);
  for (std::size_t k = 1; k <= loop.size(); ++k)
    contour.points.push_back(loop[(segment + k) % loop.size()]);
  double s = 0;
  contour.s_mm.push_back(0);
  for (std::size_t k = 0; k < contour.points.size(); ++k) {
    s += norm(contour.points[(k + 1) % contour.points.size()] - contour.points[k]);
    contour.s_mm.push_back(s);
  }
  return contour;
}

// The point at θ = 2πs/L (any real θ, taken modulo 2π).
Vec3 point_at(const Contour& c, double theta) {
  const double length = c.length_mm();
  double s = std::fmod(theta / kTwoPi * length, length);
  if (s < 0) s += length;
  const auto above = std::upper_bound(c.s_mm.begin(), c.s_mm.end(), s);
  const std::size_t k = std::min<std::size_t>(above - c.s_mm.begin(), c.points.size()) - 1;
  const double span = c.s_mm[k + 1] - c.s_mm[k];
  const double t = span > 0 ? (s - c.s_mm[k]) / span : 0;
  const Vec3& p = c.points[k];
  const Vec3& q = c.points[(k + 1) % c.points.size()];
  return p + t * (q - p);
}

std::vector<Vec3> sample(const Contour& c, double phase, int n, bool reversed) {
  std::vector<Vec3> points;
  const double step = (reversed ? -kTwoPi : kTwoPi) / n;
  for (int j = 0; j < n; ++j) points.push_back(point_at(c, phase + step * j));
  return points;
}

// Rodrigues: v turned by the least rotation taking unit `from` to unit `to`.
Vec3 least_rotation(const Vec3& v, const Vec3& from, const Vec3& to) {
  const Vec3 axis = cross(from, to);
  const double sin_angle = norm(axis), cos_angle = dot(from, to);
  // Parallel or opposite normals: the turn about v itself (by 0 or π) keeps v.
  if (sin_angle < 1e-12) return v;
  const Vec3 k = (1 / sin_angle) * axis;
  return cos_angle * v + sin_angle * cross(k, v) + (dot(k, v) * (1 - cos_angle)) * k;
}

double twist_cost(const Contour& c, double phase, int n, bool reversed,
                  const std::vector<Vec3>& previous) {
  const std::vector<Vec3> points = sample(c, phase, n, reversed);
  double sum = 0;
  for (int j = 0; j < n; ++j) sum += dot(points[j] - previous[j], points[j] - previous[j]);
  return sum;
}

// A shift of φ by 2π/N only relabels the points, so φ ∈ [0, 2π/N) is searched together with which
// of the N points becomes V_0, i.e. every φ₀ = φ ± 2πk/N.
std::vector<Vec3> least_twist(const Contour& c, int n, std::optional<double> fixed_phase,
                              const std::vector<Vec3>& previous) {
  const double spacing = kTwoPi / n;
  const int grid = fixed_phase ? 1 : kPhaseGridSteps;
  double best_cost = std::numeric_limits<double>::infinity(), best_phase = 0;
  bool best_reversed = false;
  for (const bool reversed : {false, true})
    for (int step = 0; step < grid; ++step)
      for (int k = 0; k < n; ++k) {
        const double base = fixed_phase ? *fixed_phase : spacing * step / grid;
        const double phase = base + (reversed ? -spacing : spacing) * k;
        const double cost = twist_cost(c, phase, n, reversed, previous);
        if (cost < best_cost) best_cost = cost, best_phase = phase, best_reversed = reversed;
      }
  if (!fixed_phase) {
    // Golden section over the grid cell either side of the best sample.
    const double ratio = (std::sqrt(5.0) - 1) / 2;
    double lo = best_phase - spacing / grid, hi = best_phase + spacing / grid;
    for (int i = 0; i < kPhaseRefineSteps; ++i) {
      const double m1 = hi - ratio * (hi - lo), m2 = lo + ratio * (hi - lo);
      if (twist_cost(c, m1, n, best_reversed, previous) <
          twist_cost(c, m2, n, best_reversed, previous))
        hi = m2;
      else
        lo = m1;
    }
    const double refined = 0.5 * (lo + hi);
    if (twist_cost(c, refined, n, best_reversed, previous) < best_cost) best_phase = refined;
  }
  return sample(c, best_phase, n, best_reversed);
}

Contour section_contour(const TriangleMesh& mesh, const SectionPlane& plane, std::size_t index,
                        const Vec3& normal, const Vec3& x_axis) {
  std::vector<std::vector<Vec3>> loops = section_polylines(mesh, plane.point_mm, plane.normal);
  if (loops.empty())
    throw InputError(
        fmt::format("{}: section {} (the plane through {} mm with normal {}) cuts no closed "
                    "contour of the mesh",
                    where_of(mesh), index, show(plane.point_mm), show(plane.normal)));
  // Several contours (a plane through two legs): the longest, as the paper's widget shows one.
  auto longest = std::max_element(loops.begin(), loops.end(), [](const auto& a, const auto& b) {
    return perimeter_mm(a) < perimeter_mm(b);
  });
  const Vec3 centre = centroid(*longest);
  return make_contour(std::move(*longest), centre, normal, x_axis);
}

void check_sections(const std::vector<SectionPlane>& sections, const Vec3& reference_x,
                    const std::string& where) {
  if (sections.empty()) throw InputError(where + ": the scaffold needs at least one section");
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const SectionPlane& plane = sections[i];
    if (plane.points < 3)
      throw InputError(fmt::format("{}: section {} has {} points; a ring needs at least 3", where,
                                   i, plane.points));
    if (plane.points != sections.front().points)
      throw InputError(
          fmt::format("{}: section {} has {} points but section 0 has {}; rungs link equal "
                      "parameters, so every section needs the same count",
                      where, i, plane.points, sections.front().points));
    if (!is_finite(plane.point_mm) || !is_finite(plane.normal) || norm(plane.normal) == 0)
      throw InputError(
          fmt::format("{}: section {} needs a finite point and a non-zero normal", where, i));
    if (plane.phase_deg && !std::isfinite(*plane.phase_deg))
      throw InputError(fmt::format("{}: section {} has a non-finite phase", where, i));
  }
  if (!is_finite(reference_x))
    throw InputError(where + ": the reference x direction must be finite");
}

}  // namespace

FrameModel scaffold_auto(const TriangleMesh& mesh, std::size_t target_vertices,
                         const ScaffoldRules& rules) {
  const std::string where = where_of(mesh);
  rules.validate(where);
  const SimplifiedMesh simplified = simplify_to_vertices(mesh, target_vertices);
  FrameModel graph;
  graph.nodes_mm = simplified.vertices_mm;
  graph.rods = simplified.edges;
  while (const std::optional<Defect> defect = first_defect(graph, rules)) {
    if (graph.nodes_mm.size() <= kFewestNodes)
      throw InputError(fmt::format("{}: at {} vertices the scaffold cannot keep the {} minimum: {}",
                                   where, graph.nodes_mm.size(), defect->limit, defect->located));
    merge_nodes(graph, defect->node_a, defect->node_b);
  }
  require_graph_rules(graph.nodes_mm, graph.rods, rules, where);
  return graph;
}

FrameModel scaffold_sections(const TriangleMesh& mesh, const std::vector<SectionPlane>& sections,
                             Vec3 reference_x, const ScaffoldRules& rules) {
  const std::string where = where_of(mesh);
  check_sections(sections, reference_x, where);
  const int n = sections.front().points;
  const Vec3 normal_0 = normalized(sections.front().normal);
  const Vec3 x_in_plane = reference_x - dot(reference_x, normal_0) * normal_0;
  if (norm(x_in_plane) < 1e-9 * std::max(norm(reference_x), 1e-300))
    throw InputError(
        fmt::format("{}: the reference x {} lies along section 0's normal, so it gives no "
                    "direction in the plane",
                    where, show(reference_x)));
  const Vec3 x_0 = normalized(x_in_plane);

  FrameModel graph;
  std::vector<Vec3> previous;
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const Vec3 normal = normalized(sections[i].normal);
    Vec3 x_axis = least_rotation(x_0, normal_0, normal);
    x_axis = normalized(x_axis - dot(x_axis, normal) * normal);
    const Contour contour = section_contour(mesh, sections[i], i, normal, x_axis);
    const std::optional<double> phase =
        sections[i].phase_deg
            ? std::optional<double>(*sections[i].phase_deg * std::numbers::pi / 180)
            : std::nullopt;
    const std::vector<Vec3> ring = i == 0 ? sample(contour, phase.value_or(0), n, false)
                                          : least_twist(contour, n, phase, previous);
    const int first = static_cast<int>(graph.nodes_mm.size());
    graph.nodes_mm.insert(graph.nodes_mm.end(), ring.begin(), ring.end());
    for (int j = 0; j < n; ++j) graph.rods.emplace_back(first + j, first + (j + 1) % n);
    previous = ring;
  }
  // The rings' rods first, then the rungs from each section to the one before.
  for (int i = 1; i < static_cast<int>(sections.size()); ++i)
    for (int j = 0; j < n; ++j) graph.rods.emplace_back((i - 1) * n + j, i * n + j);
  require_graph_rules(graph.nodes_mm, graph.rods, rules, where);
  return graph;
}

FrameModel scaffold_explicit(const std::vector<Vec3>& nodes_mm,
                             const std::vector<std::pair<int, int>>& edges,
                             const ScaffoldRules& rules, const std::string& where) {
  const int count = static_cast<int>(nodes_mm.size());
  for (int i = 0; i < count; ++i)
    if (!is_finite(nodes_mm[i]))
      throw InputError(fmt::format("{}: node {} is not a finite point", where, i));
  std::map<std::pair<int, int>, std::size_t> first_edge;  // by its nodes, smaller first
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto [a, b] = edges[e];
    for (const int node : {a, b})
      if (node < 0 || node >= count)
        throw InputError(fmt::format(
            "{}: edge {} (nodes {}–{}) names node {}, but the scaffold has {} nodes{}", where, e, a,
            b, node, count, count > 0 ? fmt::format(" (0..{})", count - 1) : ""));
    if (a == b) throw InputError(fmt::format("{}: edge {} joins node {} to itself", where, e, a));
    const auto [it, added] = first_edge.emplace(std::pair{std::min(a, b), std::max(a, b)}, e);
    if (!added) {
      const auto [c, d] = edges[it->second];
      throw InputError(fmt::format("{}: edge {} (nodes {}–{}) repeats edge {} (nodes {}–{})", where,
                                   e, a, b, it->second, c, d));
    }
  }
  FrameModel graph;
  graph.nodes_mm = nodes_mm;
  graph.rods = edges;
  require_graph_rules(graph.nodes_mm, graph.rods, rules, where);
  return graph;
}

}  // namespace zipfab::geometry::wire_scaffold

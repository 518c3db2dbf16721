#include "geometry/wire_scaffold/frame_solver.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>

#include "core/input_error.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

constexpr int kDofsPerNode = 6;
using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Vector12 = Eigen::Matrix<double, 12, 1>;
using SparseMatrix = Eigen::SparseMatrix<double>;

// A pivot this small against the ones before it (in the Jacobi-scaled matrix, where every
// diagonal is 1) means the free stiffness is singular: round-off in a true mechanism leaves
// ~1e-16, while a slender but sound scaffold keeps ~1e-6 or more.
constexpr double kSingularPivot = 1e-9;
// ‖K u − f‖ / ‖f‖ above this after the solve: the factorization did not give a solution.
constexpr double kMaxRelativeResidual = 1e-6;
// |x · Z| above this: the rod is near-vertical, and Z × x would be too short to give its y axis.
constexpr double kNearVertical = 0.9;

// One rod: its stiffness in its local axes and the map from global to local end DOFs.
struct RodElement {
  int start_node = 0;
  int end_node = 0;
  Matrix12 local_stiffness;
  Matrix12 to_local;  // blockdiag(R, R, R, R); R's rows are the local x, y, z in global axes
};

Eigen::Vector3d to_eigen(const Vec3& v) {
  return {v.x, v.y, v.z};
}

// Local x along the rod; y = normalize(Z × x), or X × x for a near-vertical rod; z = x × y.
Eigen::Matrix3d direction_cosines(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d x = axis.normalized();
  const Eigen::Vector3d reference =
      std::abs(x.z()) > kNearVertical ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d y = reference.cross(x).normalized();
  Eigen::Matrix3d rotation;
  rotation.row(0) = x;
  rotation.row(1) = y;
  rotation.row(2) = x.cross(y);
  return rotation;
}

// The Euler–Bernoulli 12×12 frame element; DOF order u v w θx θy θz at each end. Bending in the
// local x–y plane (v, θz) and in x–z (w, θy) differ only in the sign of the coupling terms.
Matrix12 local_stiffness(const RodSection& section, double length_mm) {
  const double L = length_mm;
  const double axial = section.E_MPa * section.area_mm2() / L;
  const double torsion = section.G_MPa * section.J_mm4() / L;
  const double EI = section.E_MPa * section.I_mm4();
  const double b12 = 12 * EI / (L * L * L), b6 = 6 * EI / (L * L), b4 = 4 * EI / L, b2 = 2 * EI / L;
  Matrix12 k = Matrix12::Zero();
  auto set = [&k](int i, int j, double value) { k(i, j) = k(j, i) = value; };
  // A spring between DOFs i and j: axial (u: 0, 6) and torsion (θx: 3, 9).
  auto spring = [&set](int i, int j, double stiffness) {
    set(i, i, stiffness);
    set(j, j, stiffness);
    set(i, j, -stiffness);
  };
  spring(0, 6, axial);
  spring(3, 9, torsion);
  // Bending in one plane: deflections v1, v2 and rotations t1, t2 at the two ends.
  auto bending = [&](int v1, int t1, int v2, int t2, double sign) {
    spring(v1, v2, b12);
    set(v1, t1, sign * b6);
    set(v1, t2, sign * b6);
    set(t1, v2, -sign * b6);
    set(v2, t2, -sign * b6);
    set(t1, t1, b4);
    set(t2, t2, b4);
    set(t1, t2, b2);
  };
  bending(1, 5, 7, 11, +1);  // x–y plane, θz = dv/dx
  bending(2, 4, 8, 10, -1);  // x–z plane, θy = −dw/dx
  return k;
}

std::vector<RodElement> build_elements(const FrameModel& model) {
  std::vector<RodElement> elements;
  elements.reserve(model.rods.size());
  for (const auto& [a, b] : model.rods) {
    const Eigen::Vector3d axis = to_eigen(model.nodes_mm[b]) - to_eigen(model.nodes_mm[a]);
    RodElement element;
    element.start_node = a;
    element.end_node = b;
    element.local_stiffness = local_stiffness(model.section, axis.norm());
    const Eigen::Matrix3d rotation = direction_cosines(axis);
    element.to_local.setZero();
    for (int block = 0; block < 4; ++block)
      element.to_local.block<3, 3>(3 * block, 3 * block) = rotation;
    elements.push_back(element);
  }
  return elements;
}

// The element's 12 end DOFs, as indices into the global DOF vector.
std::array<int, 12> element_dofs(const RodElement& element) {
  std::array<int, 12> dofs{};
  for (int i = 0; i < kDofsPerNode; ++i) {
    dofs[i] = kDofsPerNode * element.start_node + i;
    dofs[kDofsPerNode + i] = kDofsPerNode * element.end_node + i;
  }
  return dofs;
}

Vector12 element_displacements(const RodElement& element, const Eigen::VectorXd& u) {
  Vector12 displacements;
  const std::array<int, 12> dofs = element_dofs(element);
  for (int i = 0; i < 12; ++i) displacements[i] = u[dofs[i]];
  return displacements;
}

SparseMatrix assemble(const std::vector<RodElement>& elements, int dof_count) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(elements.size() * 144);
  for (const RodElement& element : elements) {
    const Matrix12 global =
        element.to_local.transpose() * element.local_stiffness * element.to_local;
    const std::array<int, 12> dofs = element_dofs(element);
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j) entries.emplace_back(dofs[i], dofs[j], global(i, j));
  }
  SparseMatrix stiffness(dof_count, dof_count);
  stiffness.setFromTriplets(entries.begin(), entries.end());  // sums the shared entries
  return stiffness;
}

Eigen::VectorXd load_vector(const FrameModel& model, int dof_count) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(dof_count);
  for (const PointLoad& load : model.loads) {
    f[kDofsPerNode * load.node + 0] += load.force_N.x;
    f[kDofsPerNode * load.node + 1] += load.force_N.y;
    f[kDofsPerNode * load.node + 2] += load.force_N.z;
  }
  return f;
}

// The free DOFs in order; free_index[dof] is a DOF's place among them, −1 where a support holds
// it.
struct FreeDofs {
  std::vector<int> dofs;
  std::vector<int> free_index;
};

FreeDofs free_dofs(const FrameModel& model, int dof_count) {
  std::vector<bool> held(dof_count, false);
  for (const auto& [node, support] : model.supports) {
    const int held_count = support == Support::fixed ? 6 : 3;
    for (int i = 0; i < held_count; ++i) held[kDofsPerNode * node + i] = true;
  }
  for (const PrescribedNode& prescribed : model.prescribed)
    for (int i = 0; i < kDofsPerNode; ++i) held[kDofsPerNode * prescribed.node + i] = true;
  FreeDofs free;
  free.free_index.assign(dof_count, -1);
  for (int dof = 0; dof < dof_count; ++dof) {
    if (held[dof]) continue;
    free.free_index[dof] = static_cast<int>(free.dofs.size());
    free.dofs.push_back(dof);
  }
  return free;
}

[[noreturn]] void throw_mechanism(const std::string& where, int dof) {
  static constexpr const char* kMotion[kDofsPerNode] = {
      "in translation along X", "in translation along Y", "in translation along Z",
      "in rotation about X",    "in rotation about Y",    "in rotation about Z"};
  throw InputError(fmt::format(
      "{}: the scaffold is a mechanism: node {} can move freely {} (add a support or a rod)", where,
      dof / kDofsPerNode, kMotion[dof % kDofsPerNode]));
}

// The free rows and columns of the stiffness, Jacobi-scaled (s_i = 1/√K_ii, so every diagonal
// is 1): mm and rad DOFs then compare, and a pivot's size says how much of its own stiffness
// is left. A DOF with no stiffness at all (no rod at the node) is a mechanism at once.
SparseMatrix scaled_free_stiffness(const SparseMatrix& stiffness, const FreeDofs& free,
                                   const std::string& where, Eigen::VectorXd& scale) {
  const int free_count = static_cast<int>(free.dofs.size());
  scale.resize(free_count);
  for (int i = 0; i < free_count; ++i) {
    const double diagonal = stiffness.coeff(free.dofs[i], free.dofs[i]);
    if (!(diagonal > 0)) throw_mechanism(where, free.dofs[i]);
    scale[i] = 1 / std::sqrt(diagonal);
  }
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(stiffness.nonZeros());
  for (int column = 0; column < stiffness.outerSize(); ++column) {
    const int j = free.free_index[column];
    if (j < 0) continue;
    for (SparseMatrix::InnerIterator it(stiffness, column); it; ++it) {
      const int i = free.free_index[it.row()];
      if (i >= 0) entries.emplace_back(i, j, scale[i] * it.value() * scale[j]);
    }
  }
  SparseMatrix scaled(free_count, free_count);
  scaled.setFromTriplets(entries.begin(), entries.end());
  return scaled;
}

// The first pivot, in elimination order, that is (near) zero against the ones before it; −1
// when there is none. After a failed factorization D is only valid up to the zero pivot, and
// after a tiny one the later pivots are noise, so only the first counts.
int first_singular_pivot(const Eigen::VectorXd& pivots) {
  double largest = 0;
  for (int k = 0; k < pivots.size(); ++k) {
    if (!std::isfinite(pivots[k]) || pivots[k] <= kSingularPivot * std::max(largest, 1.0)) return k;
    largest = std::max(largest, std::abs(pivots[k]));
  }
  return -1;
}

// Solves the free partition K_ff u_f = f_f; the held DOFs stay zero.
Eigen::VectorXd solve_free(const SparseMatrix& stiffness, const Eigen::VectorXd& f,
                           const FreeDofs& free, const std::string& where) {
  Eigen::VectorXd scale;
  const SparseMatrix scaled = scaled_free_stiffness(stiffness, free, where, scale);
  Eigen::SimplicialLDLT<SparseMatrix> ldlt(scaled);
  // A pivot k of P K Pᵀ is the free DOF that Pinv sends to k.
  const auto& to_free = ldlt.permutationPinv().indices();
  const Eigen::VectorXd pivots = ldlt.vectorD();
  const int pivot = first_singular_pivot(pivots);
  if (pivot >= 0) throw_mechanism(where, free.dofs[to_free[pivot]]);
  if (ldlt.info() != Eigen::Success) throw_mechanism(where, free.dofs[to_free[0]]);

  Eigen::VectorXd scaled_f(scaled.rows());
  for (int i = 0; i < scaled.rows(); ++i) scaled_f[i] = scale[i] * f[free.dofs[i]];
  const Eigen::VectorXd scaled_u = ldlt.solve(scaled_f);
  // In scaled units ‖K u − f‖ / ‖f‖ weighs every DOF by its own stiffness.
  const double f_norm = scaled_f.norm();
  if (f_norm > 0 && (scaled * scaled_u - scaled_f).norm() > kMaxRelativeResidual * f_norm) {
    Eigen::Index worst = 0;
    scaled_u.cwiseAbs().maxCoeff(&worst);
    throw_mechanism(where, free.dofs[worst]);
  }
  Eigen::VectorXd u = Eigen::VectorXd::Zero(stiffness.rows());
  for (int i = 0; i < scaled.rows(); ++i) u[free.dofs[i]] = scale[i] * scaled_u[i];
  return u;
}

// σ = |N|/A + √(My² + Mz²)(d/2)/I, τ = |T|(d/2)/J, σ_vm = √(σ² + 3τ²) (spec 001 §3).
double von_mises_MPa(const RodEndForces& forces, const RodSection& section) {
  const double radius_mm = section.diameter_mm / 2;
  const double sigma = std::abs(forces.N_N) / section.area_mm2() +
                       std::hypot(forces.My_Nmm, forces.Mz_Nmm) * radius_mm / section.I_mm4();
  const double tau = std::abs(forces.T_Nmm) * radius_mm / section.J_mm4();
  return std::sqrt(sigma * sigma + 3 * tau * tau);
}

RodEndForces end_forces(const Vector12& local_forces, int first) {
  return {local_forces[first + 0], local_forces[first + 1], local_forces[first + 2],
          local_forces[first + 3], local_forces[first + 4], local_forces[first + 5]};
}

void fill_rod_results(const FrameModel& model, const std::vector<RodElement>& elements,
                      const Eigen::VectorXd& u, FrameSolution& solution) {
  solution.rod_end_forces.reserve(elements.size());
  solution.rod_stress_MPa.reserve(elements.size());
  solution.node_stress_MPa.assign(model.nodes_mm.size(), 0);
  for (const RodElement& element : elements) {
    const Vector12 local_forces =
        element.local_stiffness * (element.to_local * element_displacements(element, u));
    const RodForces forces{end_forces(local_forces, 0), end_forces(local_forces, kDofsPerNode)};
    solution.rod_end_forces.push_back(forces);
    const double at_start_MPa = von_mises_MPa(forces.start, model.section);
    const double at_end_MPa = von_mises_MPa(forces.end, model.section);
    solution.rod_stress_MPa.push_back(std::max(at_start_MPa, at_end_MPa));
    solution.rod_end_stress_MPa.push_back({at_start_MPa, at_end_MPa});
    double& start_stress = solution.node_stress_MPa[element.start_node];
    double& end_stress = solution.node_stress_MPa[element.end_node];
    start_stress = std::max(start_stress, at_start_MPa);
    end_stress = std::max(end_stress, at_end_MPa);
  }
}

void fill_node_results(const SparseMatrix& stiffness, const Eigen::VectorXd& f,
                       const FreeDofs& free, const Eigen::VectorXd& u, FrameSolution& solution) {
  const std::size_t node_count = static_cast<std::size_t>(u.size()) / kDofsPerNode;
  const Eigen::VectorXd residual = stiffness * u - f;  // the supports' share at the held DOFs
  solution.displacement.assign(node_count, {});
  solution.reaction.assign(node_count, {});
  for (std::size_t node = 0; node < node_count; ++node) {
    for (int i = 0; i < kDofsPerNode; ++i) {
      const std::size_t dof = kDofsPerNode * node + i;
      solution.displacement[node][i] = u[dof];
      if (free.free_index[dof] < 0) solution.reaction[node][i] = residual[dof];
    }
    const auto& d = solution.displacement[node];
    solution.max_displacement_mm =
        std::max(solution.max_displacement_mm, std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
  }
  solution.compliance_Nmm = f.dot(u);
}

}  // namespace

FrameSolution FrameSolver::solve(const FrameModel& model, const std::string& where) {
  model.validate(where);
  const int dof_count = kDofsPerNode * static_cast<int>(model.nodes_mm.size());
  const std::vector<RodElement> elements = build_elements(model);
  const SparseMatrix stiffness = assemble(elements, dof_count);
  const Eigen::VectorXd f = load_vector(model, dof_count);
  const FreeDofs free = free_dofs(model, dof_count);

  FrameSolution solution;
  solution.dof_count = static_cast<std::size_t>(dof_count);
  solution.free_dof_count = free.dofs.size();
  // Held DOFs: zero at the supports, the given values at prescribed nodes; what holding them
  // costs the free DOFs moves to the right-hand side.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dof_count);
  for (const PrescribedNode& prescribed : model.prescribed)
    for (int i = 0; i < kDofsPerNode; ++i)
      u[kDofsPerNode * prescribed.node + i] = prescribed.displacement[i];
  if (!free.dofs.empty()) u += solve_free(stiffness, f - stiffness * u, free, where);
  fill_node_results(stiffness, f, free, u, solution);
  fill_rod_results(model, elements, u, solution);
  return solution;
}

}  // namespace zipfab::geometry::wire_scaffold

// FrameSolver: linear static analysis of a wire scaffold as a 3D frame: Euler–Bernoulli beam
// elements (axial, torsion, bending about both local axes) rigidly joined at the nodes, 6 DOF a
// node (ux uy uz rx ry rz), supports by eliminating their DOFs, a sparse LDLT solve. Gives the
// displacements, reactions, rod end forces and the nodal stress of spec 001 §3.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "geometry/wire_scaffold/frame_model.hpp"

namespace zipfab::geometry::wire_scaffold {

// What the joint applies to the rod at one of its ends, in the rod's local axes (x from the
// rod's first node to its second; y and z across it, see FrameSolver).
struct RodEndForces {
  double N_N = 0;     // along x
  double Vy_N = 0;    // along y
  double Vz_N = 0;    // along z
  double T_Nmm = 0;   // about x (torsion)
  double My_Nmm = 0;  // about y (bending)
  double Mz_Nmm = 0;  // about z (bending)
};

struct RodForces {
  RodEndForces start;  // at the rod's first node
  RodEndForces end;    // at its second node
  // Tension positive (the joints pull the rod's ends apart), N.
  double tension_N() const { return end.N_N; }
};

struct FrameSolution {
  std::size_t dof_count = 0;       // 6 per node; the full stiffness matrix is dof_count²
  std::size_t free_dof_count = 0;  // those left after the supports' DOFs are eliminated
  // Per node: ux uy uz in mm, rx ry rz in rad (global axes).
  std::vector<std::array<double, 6>> displacement;
  // Per node: the support's force (N) and moment (N·mm) on the scaffold in global axes; zero for
  // unsupported nodes and for the rotations a pinned node leaves free.
  std::vector<std::array<double, 6>> reaction;
  std::vector<RodForces> rod_end_forces;  // per rod
  std::vector<double> rod_stress_MPa;     // von Mises, the larger of the rod's two ends
  std::vector<std::array<double, 2>> rod_end_stress_MPa;  // von Mises at its first, second end
  std::vector<double> node_stress_MPa;  // von Mises, the maximum over the rod ends at the node
  double max_displacement_mm = 0;       // the largest node translation
  double compliance_Nmm = 0;            // fᵀu, twice the strain energy
};

class FrameSolver {
 public:
  // Validates the model (FrameModel::validate) and solves it. A model whose free stiffness is
  // singular (a mechanism, too few supports) throws zipfab::InputError naming a node and the
  // direction it can move in freely. Messages start with `where`.
  static FrameSolution solve(const FrameModel& model, const std::string& where);
};

}  // namespace zipfab::geometry::wire_scaffold

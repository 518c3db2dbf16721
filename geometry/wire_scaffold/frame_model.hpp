// FrameModel: a wire scaffold as a 3D frame for analysis: straight round rods (one section for
// all) rigidly joined at printed connectors (the nodes), ground supports and point loads.
#pragma once

#include <array>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::geometry::wire_scaffold {

// A solid round rod; the section properties follow from its diameter.
struct RodSection {
  double diameter_mm = 0;
  double E_MPa = 0;  // Young's modulus
  double G_MPa = 0;  // shear modulus

  double area_mm2() const { return std::numbers::pi * diameter_mm * diameter_mm / 4; }
  // The second moment of area about any diameter (the same for both bending axes).
  double I_mm4() const {
    return std::numbers::pi * diameter_mm * diameter_mm * diameter_mm * diameter_mm / 64;
  }
  // The polar moment, the torsion constant of a solid round section.
  double J_mm4() const {
    return std::numbers::pi * diameter_mm * diameter_mm * diameter_mm * diameter_mm / 32;
  }
};

// pinned fixes a node's 3 translations (the connector may turn); fixed also its 3 rotations.
enum class Support { pinned, fixed };

struct PointLoad {
  int node = 0;
  Vec3 force_N;
};

// A node held at a given displacement (mm) and rotation (rad), all six DOFs: the boundary of a
// sub-model cut out of a solved scaffold (SubsectionAnalysis).
struct PrescribedNode {
  int node = 0;
  std::array<double, 6> displacement{};  // ux uy uz rx ry rz, global axes
};

struct FrameModel {
  std::vector<Vec3> nodes_mm;
  std::vector<std::pair<int, int>> rods;  // node indices; a rod's local x runs first -> second
  RodSection section;
  std::vector<std::pair<int, Support>> supports;  // node, kind
  std::vector<PointLoad> loads;
  std::vector<PrescribedNode> prescribed;  // none in a design's scaffold

  // Throws zipfab::InputError naming the first bad item, each message starting with `where`
  // (the design file): rods with a bad or repeated node or zero length, supports and loads on
  // nodes that do not exist, non-finite values, a non-positive diameter, E or G, no supports
  // (nor prescribed nodes), a node both supported and prescribed.
  void validate(const std::string& where) const;
};

}  // namespace zipfab::geometry::wire_scaffold

// ConnectorSpec: the dimensions of the printed connector at one scaffold node (spec 001 §5,
// "[E] Connector parameters"): a sphere hub with one sleeve per rod, each sleeve's bore ending at
// the stop radius r_s, so that the rod's end rests on the material between there and the centre.
// Also the cut length of each rod, which those stops set.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "geometry/wire_scaffold/frame_model.hpp"

namespace zipfab::geometry::wire_scaffold {

// The spec's defaults: the clearance of a transition fit (a coupon picks it, 0–0.30 mm), and the
// smallest angle between two rods (§2.5), which sizes the stops of a node with a single rod.
constexpr double kDefaultFitClearance_mm = 0.15;
constexpr double kDefaultMinAngle_deg = 35;

struct ConnectorSpec {
  int node = 0;                  // the node's index in the FrameModel: the number embossed
  Vec3 centre_mm;                // the node's position in the scaffold
  std::vector<int> rods;         // the rods that end here (FrameModel::rods indices), ascending
  std::vector<Vec3> directions;  // unit, from the centre towards each rod's other node
  double rod_diameter_mm = 0;    // d
  double fit_clearance_mm = 0;   // c_fit
  double wall_mm = 0;            // max(2 mm, 0.4 d)
  double bore_mm = 0;            // the bore's diameter, d + c_fit
  double socket_depth_mm = 0;    // max(10 mm, 2.5 d): how far each rod goes in
  double min_angle_deg = 0;      // θ_min: the smallest angle between two rods here
  // r_s = (d/2 + c_fit + wall/2) / tan(θ_min/2): from the centre to where each bore starts (the
  // rod's end). Every bore lies inside a cone of half-angle atan(bore/2 / r_s) < θ_min/2 about its
  // rod, so no two bores meet.
  double stop_radius_mm = 0;
  // The print's down, unit: the direction farthest from every rod, so that every sleeve leans
  // away from the bed as far as this node allows (oriented_for_print turns it to −Z).
  Vec3 down_direction;
  // The hub is cut flat this far from the centre along down_direction, so that the part stands
  // on a flat instead of a point: at least 0.7 of the hub's radius, and below every sleeve (no
  // sleeve or bore is cut). hub_radius_mm() when no flat fits: nothing is cut.
  double flat_depth_mm = 0;
  Vec3 label_direction;       // unit, farthest from every rod and from down: the number goes there
  std::size_t up_sleeve = 0;  // index into rods: the most vertical sleeve (the hub's poles)

  std::size_t valence() const { return rods.size(); }
  double bore_radius_mm() const { return bore_mm / 2; }
  double sleeve_radius_mm() const { return bore_mm / 2 + wall_mm; }          // outer
  double sleeve_end_mm() const { return stop_radius_mm + socket_depth_mm; }  // from the centre
  // The printed sphere: half a wall beyond the stops, so that it covers them, and a wall beyond
  // the sleeves' outside, so that between them there is hub left for the number and the flat.
  double hub_radius_mm() const {
    return std::max(stop_radius_mm + wall_mm / 2, sleeve_radius_mm() + wall_mm);
  }
  bool has_flat() const { return flat_depth_mm < hub_radius_mm(); }
  // The flat's radius, 0 without one.
  double flat_radius_mm() const {
    const double r = hub_radius_mm();
    return has_flat() ? std::sqrt(r * r - flat_depth_mm * flat_depth_mm) : 0;
  }
};

// One spec per node, in node order, for the model's rod diameter. Validates the model (messages
// start with `where`) and throws zipfab::InputError "<where>: ..." for a fit clearance outside
// [0, 1] mm, a minimum angle outside (0°, 180°), a node no rod ends at, two rods leaving a node
// along the same line, and a rod whose cut length (below) is not positive.
std::vector<ConnectorSpec> connector_specs(const FrameModel& model,
                                           double fit_clearance_mm = kDefaultFitClearance_mm,
                                           double min_angle_deg = kDefaultMinAngle_deg,
                                           const std::string& where = "connectors");

// The length to cut rod `rod` to: |V_a V_b| − r_s,a − r_s,b, the centre distance less the two
// stops. `specs` is connector_specs(model, ...). Throws zipfab::InputError "<where>: rod ..." with
// both values when it is not positive (the connectors would overlap along the rod).
double cut_length_mm(const FrameModel& model, const std::vector<ConnectorSpec>& specs,
                     std::size_t rod, const std::string& where = "connectors");

}  // namespace zipfab::geometry::wire_scaffold

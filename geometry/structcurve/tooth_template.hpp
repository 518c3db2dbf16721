// ToothTemplate: the revolute-a and revolute-b teeth as 2D profiles in the zipper plane, per
// slab of thickness, in the template's straight layout.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "geometry/polygon_ops.hpp"
#include "geometry/structcurve/design.hpp"

namespace zipfab::geometry::structcurve {

struct ToothParams {
  double pitch = 10;       // arc length between consecutive teeth (they alternate chains)
  double width = 24;       // across both chains
  double height = 6;       // along the pivot axes (printed thickness)
  double tolerance = 0.8;  // gap between neighbours once cleared
};

// One tooth in one slab: the body follows the curve; the peg is moved rigidly with the frame at
// its base (its centre, the next tooth's pivot).
struct ToothShape {
  Polygons2 body;
  Polygons2 peg;
  Polygons2 all() const;
};

// A range of the thickness (along the pivot axis, 0 = the bottom face, on the mesh side) in
// which every tooth has one profile.
struct ToothSlab {
  double w0 = 0;
  double w1 = 0;
};

// Coordinates: u along the curve, v across it (toward N_Z). Tooth i belongs to chain i mod 2
// (0 = A on the +v side, 1 = B); its pivot e_i is (i·pitch, +a) for A and (i·pitch, -a) for B,
// on its chain's mesh attachment line. Each tooth has a socket at its own pivot, around the peg
// of tooth i-1, a strut across to the other line and a peg at e_(i+1), inside the socket of tooth
// i+1; its foot carries the mesh. Tooth i swings in about e_i from its open angle (A turns
// counter-clockwise to open, B clockwise); every surface it meets on the way is cut as an arc
// about e_i: each tooth is its blank minus what its earlier neighbours sweep through, in its
// frame, while it swings.
class ToothTemplate {
 public:
  enum class Kind { revolute_a, revolute_b };

  static ToothParams defaults(const std::string& name);
  // Builds the template; DesignError names the tooth key (pitch, width, height) that does not fit.
  static ToothTemplate make(const std::string& name, const ToothSize& size, double tolerance);

  const std::string& name() const { return name_; }
  Kind kind() const { return kind_; }
  const ToothParams& params() const { return params_; }
  double pitch() const { return params_.pitch; }
  double tolerance() const { return params_.tolerance; }
  double peg_radius() const { return peg_radius_; }
  double socket_radius() const { return socket_radius_; }  // outer radius of the socket ring
  double pivot_offset() const { return pivot_offset_; }    // a
  double neck_width() const { return neck_width_; }
  double open_angle() const { return open_angle_; }  // radians
  // Direction (radians) from e_i along the neck of tooth i-1's peg, and the direction in which
  // tooth i's socket leaves that peg through the middle of its mouth.
  double neck_direction(int i) const { return (i & 1) ? -neck_direction_a_ : neck_direction_a_; }
  double release_direction(int i) const {
    return neck_direction(i) - open_sign(i) * open_angle_ / 2 + 3.14159265358979323846;
  }
  double mesh_band_inner() const {
    return pivot_offset_ + socket_radius_;
  }  // |v| where the mesh starts
  double mesh_band_outer() const { return params_.width / 2; }
  bool needs_support() const { return kind_ == Kind::revolute_b; }

  const std::vector<ToothSlab>& slabs() const { return slabs_; }
  ToothShape tooth(int i, std::size_t slab) const;          // nominal: neighbours touch
  ToothShape cleared_tooth(int i, std::size_t slab) const;  // printed: `tolerance` apart
  Polygons2 footprint(int i, bool cleared = true) const;    // union over the slabs
  Point2 pivot(int i) const;
  static int chain_of(int i) { return i & 1; }
  static int open_sign(int i) { return (i & 1) ? -1 : 1; }
  // Extent of tooth i along u relative to its pivot's u (the same for every tooth).
  double u_min() const { return u_min_; }
  double u_max() const { return u_max_; }

 private:
  ToothTemplate() = default;
  void build();
  Polygon2 foot_outline() const;
  // A slab's blank minus what its four earlier neighbours (in `current`) sweep while they swing.
  ToothShape carved(const ToothShape& blank, const std::array<std::vector<ToothShape>, 2>& current,
                    std::size_t slab) const;
  void build_clearance();
  ToothShape shifted(const std::array<std::vector<ToothShape>, 2>& set, int i,
                     std::size_t slab) const;

  std::string name_;
  Kind kind_ = Kind::revolute_a;
  ToothParams params_;
  double peg_radius_ = 0, socket_radius_ = 0, pivot_offset_ = 0, neck_width_ = 0, open_angle_ = 0;
  double foot_radius_ = 0, foot_bottom_ = 0, neck_direction_a_ = 0;
  double u_min_ = 0, u_max_ = 0;
  std::vector<ToothSlab> slabs_;
  // [parity][slab] for tooth 0 (A) and tooth 1 (B) in place; tooth i is shifted by
  // (i - i mod 2)·pitch.
  std::array<std::vector<ToothShape>, 2> nominal_, cleared_;
};

}  // namespace zipfab::geometry::structcurve

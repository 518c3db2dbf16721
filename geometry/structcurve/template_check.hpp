// TemplateCheck: proves a tooth template on sampled motions (swing in, hold, lock) with Clipper
// penetration depths, and measures how the printed (cleared) joint holds.
#pragma once

#include <string>

#include "geometry/structcurve/tooth_template.hpp"

namespace zipfab::geometry::structcurve {

struct TemplateCheckReport {
  std::string template_name;
  double tolerance = 0;
  double threshold = 0;  // penetration that counts as "penetrates"

  // (1) Tooth i turns from its open angle to its place about e_i: the deepest penetration of any
  // earlier tooth on the way; passes when at most the tolerance.
  double swing_max_penetration = 0;
  double swing_worst_angle_deg = 0;
  bool swing_ok = false;
  // (2) Once placed, a 0.2 mm translation in every sampled in-plane direction must penetrate an
  // earlier tooth: the weakest direction's penetration.
  double hold_min_penetration = 0;
  double hold_worst_direction_deg = 0;
  bool hold_ok = false;
  // (3) With teeth i+1 and i+2 in place, turning tooth i by ±2° about e_i or e_(i+1) must
  // penetrate a neighbour: the weakest of the four motions.
  double lock_min_penetration = 0;
  std::string lock_worst_motion;
  bool lock_ok = false;
  // Printed joint (cleared by the tolerance): pulling the chains apart along the mesh strips'
  // normal and ±30° from it is caught (a peg meets its socket before the teeth are free). The
  // snap interference: how deep the peg meets the socket's tips when the socket leaves it
  // through the middle of its mouth, i.e. how far the mouth must open to snap on.
  bool retains = false;
  double snap_interference = 0;

  bool ok() const { return swing_ok && hold_ok && lock_ok && retains; }
  std::string summary() const;
};

class TemplateCheck {
 public:
  static constexpr double hold_translation = 0.2;  // mm
  static constexpr double lock_angle_deg = 2;
  static constexpr double penetration_threshold = 0.02;  // mm: deeper than Clipper's rounding

  // Checks a tooth of each chain (teeth 4 and 5 of the straight layout, with their neighbours).
  static TemplateCheckReport run(const ToothTemplate& tooth_template);
};

}  // namespace zipfab::geometry::structcurve

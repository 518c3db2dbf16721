#include "geometry/structcurve/template_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace zipfab::geometry::structcurve {

using ClipperLib::Paths;

namespace {

constexpr double deg = std::numbers::pi / 180;

// Tooth shapes per slab as Clipper paths, moved by a rigid transform.
std::vector<Paths> slab_paths(const ToothTemplate& t, int i, bool cleared,
                              const Rigid2& move = {}) {
  std::vector<Paths> out;
  for (std::size_t k = 0; k < t.slabs().size(); ++k) {
    const ToothShape shape = cleared ? t.cleared_tooth(i, k) : t.tooth(i, k);
    out.push_back(poly::to_paths(poly::transformed(shape.all(), move)));
  }
  return out;
}

double penetration(const std::vector<Paths>& a, const std::vector<Paths>& b) {
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    worst = std::max(worst, poly::penetration_depth(a[k], b[k]));
  return worst;
}

double penetration_any(const std::vector<Paths>& moved,
                       const std::vector<std::vector<Paths>>& others) {
  double worst = 0;
  for (const auto& other : others) worst = std::max(worst, penetration(moved, other));
  return worst;
}

bool penetrates_any(const std::vector<Paths>& moved, const std::vector<std::vector<Paths>>& others,
                    double depth) {
  for (const auto& other : others)
    for (std::size_t k = 0; k < moved.size(); ++k)
      if (poly::penetrates(moved[k], other[k], depth)) return true;
  return false;
}

double overlap_any(const std::vector<Paths>& moved, const std::vector<std::vector<Paths>>& others) {
  double sum = 0;
  for (const auto& other : others)
    for (std::size_t k = 0; k < moved.size(); ++k) sum += poly::overlap_area(moved[k], other[k]);
  return sum;
}

}  // namespace

std::string TemplateCheckReport::summary() const {
  auto mark = [](bool ok) { return ok ? "pass" : "FAIL"; };
  return fmt::format(
      "{} at tolerance {} mm:\n"
      "  (1) swing in about e_i from the open angle: deepest penetration {:.3f} mm (at {:.1f}°), "
      "allowed {} mm: {}\n"
      "  (2) held once placed: a {} mm translation penetrates at least {:.3f} mm in every "
      "direction "
      "(weakest {:.0f}°): {}\n"
      "  (3) locked by teeth i+1, i+2: ±{}° about e_i or e_(i+1) penetrates at least {:.3f} mm "
      "(weakest: {}): {}\n"
      "  printed joint: pulling the chains apart is {} (snap interference {:.2f} mm): {}",
      template_name, tolerance, swing_max_penetration, swing_worst_angle_deg, tolerance,
      mark(swing_ok), TemplateCheck::hold_translation, hold_min_penetration,
      hold_worst_direction_deg, mark(hold_ok), TemplateCheck::lock_angle_deg, lock_min_penetration,
      lock_worst_motion, mark(lock_ok), retains ? "caught" : "not caught", snap_interference,
      mark(retains));
}

namespace {

using Slabs = std::vector<std::vector<Paths>>;  // teeth, each as its slabs' paths

// (1) Swing tooth i in about e_i from the open angle: sampled every 0.5°, halfway between the
// construction's samples, and at both ends.
void check_swing(const ToothTemplate& t, int i, const Slabs& earlier, TemplateCheckReport& report) {
  const int sign = ToothTemplate::open_sign(i);
  const Point2 ei = t.pivot(i);
  const int steps = std::max(1, static_cast<int>(std::ceil(t.open_angle() / (0.5 * deg))));
  for (int s = 0; s <= steps + 1; ++s) {
    const double angle = s == 0      ? t.open_angle()
                         : s > steps ? 0.0
                                     : std::max(0.0, t.open_angle() - (s - 0.5) * 0.5 * deg);
    const auto moved = slab_paths(t, i, false, Rigid2::rotation_about(ei, sign * angle));
    const double depth = penetration_any(moved, earlier);
    if (depth > report.swing_max_penetration) {
      report.swing_max_penetration = depth;
      report.swing_worst_angle_deg = angle / deg;
    }
  }
}

// (2) Held once placed: a small translation every 15°. Pass/fail by one offset per overlap; the
// weakest direction (least overlap) gets its depth measured.
void check_hold(const ToothTemplate& t, int i, const Slabs& earlier, TemplateCheckReport& report) {
  constexpr double kHold_mm = TemplateCheck::hold_translation;
  double weakest_area = std::numeric_limits<double>::infinity();
  std::vector<Paths> weakest_moved;
  for (int d = 0; d < 24; ++d) {
    const double a = d * 15 * deg;
    const auto moved = slab_paths(
        t, i, false, Rigid2::translation(kHold_mm * std::cos(a), kHold_mm * std::sin(a)));
    if (!penetrates_any(moved, earlier, TemplateCheck::penetration_threshold)) {
      report.hold_min_penetration = 0;
      report.hold_worst_direction_deg = d * 15.0;
      weakest_area = -1;
    }
    const double overlap = overlap_any(moved, earlier);
    if (weakest_area >= 0 && overlap < weakest_area) {
      weakest_area = overlap;
      weakest_moved = moved;
      report.hold_worst_direction_deg = d * 15.0;
    }
  }
  if (weakest_area >= 0)
    report.hold_min_penetration =
        std::min(report.hold_min_penetration, penetration_any(weakest_moved, earlier));
}

// (3) Locked by teeth i+1 and i+2: the neighbours on both sides in place, a small turn about
// either pivot.
void check_lock(const ToothTemplate& t, int i, const Slabs& earlier, TemplateCheckReport& report) {
  Slabs around = earlier;
  around.push_back(slab_paths(t, i + 1, false));
  around.push_back(slab_paths(t, i + 2, false));
  constexpr double kTurn_deg = TemplateCheck::lock_angle_deg;
  for (auto [centre, label] : {std::pair{t.pivot(i), "e_i"}, std::pair{t.pivot(i + 1), "e_(i+1)"}})
    for (double turn : {kTurn_deg, -kTurn_deg}) {
      const auto moved = slab_paths(t, i, false, Rigid2::rotation_about(centre, turn * deg));
      const double depth = penetration_any(moved, around);
      if (depth < report.lock_min_penetration) {
        report.lock_min_penetration = depth;
        report.lock_worst_motion = fmt::format("tooth {} {:+g}° about {}", i, turn, label);
      }
    }
}

// The printed joint: tooth i's chain pulled away from the other chain; caught as soon as a peg
// meets a socket.
bool retained(const ToothTemplate& t, int i) {
  Slabs other_chain;
  for (int j : {i - 1, i + 1}) other_chain.push_back(slab_paths(t, j, true));
  const double reach = 2 * t.socket_radius() + t.tolerance();
  for (double offset_deg : {0.0, 30.0, -30.0}) {
    const double a = (ToothTemplate::open_sign(i) > 0 ? 90.0 : -90.0) * deg + offset_deg * deg;
    bool caught = false;
    for (double travel = 0.2; travel <= reach && !caught; travel += 0.2) {
      const auto moved =
          slab_paths(t, i, true, Rigid2::translation(travel * std::cos(a), travel * std::sin(a)));
      caught = penetrates_any(moved, other_chain, TemplateCheck::penetration_threshold);
    }
    if (!caught) return false;
  }
  return true;
}

// The snap interference, measured on the socket at e_i alone: how deep tooth i-1's peg meets the
// socket's tips on the easiest straight way out, within ±40° of the mouth's middle; along each
// way the depth is measured where the overlap is largest.
double snap_interference(const ToothTemplate& t, int i) {
  std::vector<Paths> peg;
  for (std::size_t k = 0; k < t.slabs().size(); ++k)
    peg.push_back(poly::to_paths(t.cleared_tooth(i - 1, k).peg));
  const double reach = 2 * t.socket_radius() + t.tolerance();
  double deepest = std::numeric_limits<double>::infinity();
  for (int d = -4; d <= 4; ++d) {
    const double a = t.release_direction(i) + d * 10 * deg;
    double largest = 0;
    std::vector<Paths> at_largest;
    for (double travel = 0.1; travel <= reach; travel += 0.1) {
      const auto moved =
          slab_paths(t, i, true, Rigid2::translation(travel * std::cos(a), travel * std::sin(a)));
      const double overlap = overlap_any(moved, {peg});
      if (overlap > largest) {
        largest = overlap;
        at_largest = moved;
      }
    }
    deepest = std::min(deepest, largest > 0 ? penetration(at_largest, peg) : 0.0);
  }
  return deepest;
}

}  // namespace

TemplateCheckReport TemplateCheck::run(const ToothTemplate& t) {
  TemplateCheckReport report;
  report.template_name = t.name();
  report.tolerance = t.tolerance();
  report.threshold = penetration_threshold;
  report.hold_min_penetration = std::numeric_limits<double>::infinity();
  report.lock_min_penetration = std::numeric_limits<double>::infinity();
  report.retains = true;
  report.snap_interference = std::numeric_limits<double>::infinity();
  for (int i : {4, 5}) {
    Slabs earlier;
    for (int j = i - 1; j >= i - 4; --j) earlier.push_back(slab_paths(t, j, false));
    check_swing(t, i, earlier, report);
    check_hold(t, i, earlier, report);
    check_lock(t, i, earlier, report);
    if (!retained(t, i)) report.retains = false;
    report.snap_interference = std::min(report.snap_interference, snap_interference(t, i));
  }
  report.swing_ok = report.swing_max_penetration <= t.tolerance();
  report.hold_ok = report.hold_min_penetration >= penetration_threshold;
  report.lock_ok = report.lock_min_penetration >= penetration_threshold;
  return report;
}

}  // namespace zipfab::geometry::structcurve

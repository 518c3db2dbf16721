// SimHeater: a first-order heating/cooling curve for one heater of the simulated printer.
#pragma once

#include <cmath>
#include <limits>

namespace zipfab::printer::sim {

// T(t) = goal + (T0 - goal) * exp(-(t - t0) / (tau * scale)), goal = target or ambient when off.
// Times are real seconds; `scale` (heat_time_scale) stretches simulated seconds to real ones,
// 0 makes the heater jump to its goal.
class SimHeater {
 public:
  SimHeater(double tau_s, double ambient_c, double scale)
      : tau_s_(tau_s), ambient_c_(ambient_c), scale_(scale), start_c_(ambient_c) {}

  double target_c() const { return target_c_; }
  double goal_c() const { return target_c_ > 0 ? target_c_ : ambient_c_; }

  double temperature_c(double now_s) const {
    if (scale_ <= 0 || tau_s_ <= 0) return goal_c();
    const double dt = now_s - t0_s_;
    return goal_c() + (start_c_ - goal_c()) * std::exp(-dt / (tau_s_ * scale_));
  }

  void set_target(double target_c, double now_s) {
    start_c_ = temperature_c(now_s);
    t0_s_ = now_s;
    target_c_ = target_c < 0 ? 0 : target_c;
  }

  // Real time at which the temperature is within `window_c` of the goal.
  double time_within_s(double window_c) const {
    const double gap = std::abs(start_c_ - goal_c());
    if (scale_ <= 0 || tau_s_ <= 0 || gap <= window_c) return t0_s_;
    return t0_s_ + tau_s_ * scale_ * std::log(gap / window_c);
  }

  // Real time at which the temperature reaches at least `level_c` while heating (inf if never).
  double time_reaching_s(double level_c) const {
    if (scale_ <= 0 || tau_s_ <= 0 || start_c_ >= level_c) return t0_s_;
    const double goal = goal_c();
    if (goal <= level_c) return std::numeric_limits<double>::infinity();
    return t0_s_ + tau_s_ * scale_ * std::log((goal - start_c_) / (goal - level_c));
  }

  // Marlin's "@:" value (0..127): full power while far below target.
  int power(double now_s, double window_c) const {
    if (target_c_ <= 0) return 0;
    return temperature_c(now_s) < target_c_ - window_c ? 127 : 40;
  }

 private:
  double tau_s_;
  double ambient_c_;
  double scale_;
  double start_c_;
  double target_c_ = 0;
  double t0_s_ = 0;
};

}  // namespace zipfab::printer::sim

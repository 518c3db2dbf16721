#include "printer/sim/sim_idle_timers.hpp"

#include <algorithm>

namespace zipfab::printer::sim {

SimIdleTimers::SimIdleTimers(const SimOptions& options)
    : scale_(options.time_scale),
      klipper_(options.idle_timeout_style == "klipper"),
      stepper_timeout_s_(options.stepper_timeout_s),
      idle_timeout_s_(options.idle_timeout_s),
      kill_timeout_s_(options.inactivity_shutdown_s),
      trigger_c_(options.idle_trigger_c) {
  // Klipper's idle timer runs from boot; Marlin's waits for a hot hotend.
  if (klipper_) restart_idle(0);
}

void SimIdleTimers::restart_idle(double from_s) {
  idle_deadline_ = deadline_after(from_s, idle_timeout_s_);
}

double SimIdleTimers::deadline_after(double from_s, double timeout_s) const {
  return timeout_s > 0 && scale_ > 0 ? from_s + real_s(timeout_s) : kNever;
}

void SimIdleTimers::set_stepper_timeout(double timeout_s, double now_s) {
  stepper_timeout_s_ = std::max(0.0, timeout_s);
  stepper_deadline_ = deadline_after(std::max(now_s, last_motion_s_), stepper_timeout_s_);
}

void SimIdleTimers::set_idle_timeout(double timeout_s, double now_s) {
  idle_timeout_s_ = std::max(0.0, timeout_s);
  // Klipper restarts the countdown with the new value; Marlin only takes the new interval.
  if (klipper_ || (hot_ && idle_timeout_s_ > 0)) {
    restart_idle(now_s);
  } else {
    idle_deadline_ = kNever;
  }
}

void SimIdleTimers::set_inactivity_shutdown(double timeout_s, double now_s) {
  kill_timeout_s_ = std::max(0.0, timeout_s);
  kill_deadline_ = deadline_after(std::max(now_s, last_motion_s_), kill_timeout_s_);
}

void SimIdleTimers::note_motion(double end_s, bool moved_e) {
  last_motion_s_ = std::max(last_motion_s_, end_s);
  stepper_deadline_ = deadline_after(last_motion_s_, stepper_timeout_s_);
  kill_deadline_ = deadline_after(last_motion_s_, kill_timeout_s_);
  if (klipper_ || (moved_e && hot_)) restart_idle(end_s);
}

void SimIdleTimers::note_dwell(double end_s) {
  if (klipper_) restart_idle(end_s);
}

SimIdleTimers::Fired SimIdleTimers::poll(double now_s, double hotend_c, bool steppers_on) {
  Fired fired;
  if (!klipper_) {
    // HotendIdleProtection::check_hotends: armed while hot, disarmed once below the trigger.
    const bool hot = hotend_c >= trigger_c_;
    if (hot && !hot_) restart_idle(now_s);
    if (!hot) idle_deadline_ = kNever;
    hot_ = hot;
  }
  if (now_s >= stepper_deadline_) {
    stepper_deadline_ = kNever;
    fired.steppers_off = steppers_on;
  }
  if (now_s >= idle_deadline_) {
    idle_deadline_ = kNever;
    fired.heaters_off = true;
    if (klipper_) fired.steppers_off = steppers_on;
  }
  if (now_s >= kill_deadline_) {
    kill_deadline_ = kNever;
    fired.kill = true;
  }
  return fired;
}

double SimIdleTimers::next_deadline_s() const {
  return std::min({stepper_deadline_, idle_deadline_, kill_deadline_});
}

}  // namespace zipfab::printer::sim

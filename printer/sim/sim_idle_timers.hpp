// SimIdleTimers: the simulated firmware's own timers on an idle machine (stepper timeout, heater
// idle timeout, inactivity shutdown), in simulated seconds scaled by the time scale.
#pragma once

#include <limits>
#include <string>

#include "printer/sim/sim_options.hpp"

namespace zipfab::printer::sim {

// Deadlines are real seconds (the caller's clock); a timeout of T simulated seconds runs for
// T * time_scale real ones. A time scale of 0 (instant motion) has no simulated clock: no timer
// runs. Each timer fires once, then waits for the activity that re-arms it.
//
//   stepper  Marlin's DEFAULT_STEPPER_DEACTIVE_TIME: `M84 S<s>` / `M18 S<s>` set it (S0: never);
//            restarted by motion; fires: the steppers go off.
//   idle     marlin style, Marlin's HOTEND_IDLE_TIMEOUT: `M86 S<s> T<trigger>` (S0: off); runs
//            while the hotend is at or above the trigger temperature, restarted by E motion;
//            fires: "Hotend Idle Timeout", hotend and bed targets to 0.
//            klipper style, Klipper's [idle_timeout]: `SET_IDLE_TIMEOUT TIMEOUT=<s>`; restarted
//            by any motion or dwell; fires: heaters off and steppers off, silently.
//   kill     Marlin's M85 inactivity shutdown: `M85 S<s>` (S0: off); restarted by motion; fires:
//            the firmware halts.
class SimIdleTimers {
 public:
  struct Fired {
    bool steppers_off = false;
    bool heaters_off = false;
    bool kill = false;
  };

  explicit SimIdleTimers(const SimOptions& options);

  bool klipper_style() const { return klipper_; }

  // Commands that set the timers (simulated seconds), at real time `now_s`.
  void set_stepper_timeout(double timeout_s, double now_s);
  void set_idle_timeout(double timeout_s, double now_s);
  void set_idle_trigger(double trigger_c) { trigger_c_ = trigger_c; }
  void set_inactivity_shutdown(double timeout_s, double now_s);

  // Activity that restarts them: motion that ends at real time `end_s`, with or without E; a
  // dwell (G4) ending at `end_s`.
  void note_motion(double end_s, bool moved_e);
  void note_dwell(double end_s);

  // The timers that fire by `now_s`; `hotend_c` is the hotend's temperature now.
  Fired poll(double now_s, double hotend_c, bool steppers_on);
  // The earliest real time a timer may fire (infinity: none armed).
  double next_deadline_s() const;

 private:
  double real_s(double simulated_s) const { return simulated_s * scale_; }
  void restart_idle(double from_s);
  // The real time `timeout_s` simulated seconds after `from_s` (never for 0 or no clock).
  double deadline_after(double from_s, double timeout_s) const;

  static constexpr double kNever = std::numeric_limits<double>::infinity();

  double scale_;
  bool klipper_;
  double stepper_timeout_s_, idle_timeout_s_, kill_timeout_s_;  // simulated s, 0: off
  double trigger_c_;
  double stepper_deadline_ = kNever;
  double idle_deadline_ = kNever;
  double kill_deadline_ = kNever;
  double last_motion_s_ = 0;  // real end of the last motion (M85 and the stepper timeout)
  bool hot_ = false;          // marlin style: the hotend was at or above the trigger
};

}  // namespace zipfab::printer::sim

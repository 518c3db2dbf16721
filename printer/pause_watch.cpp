#include "printer/pause_watch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace zipfab::printer {

namespace {

// A reported target this much below the one the pause set means the firmware changed it.
constexpr double kTargetSlack_c = 0.5;
constexpr double kParkTolerance_mm = 0.1;

// What the firmwares print when their own idle timers act (Marlin's HotendIdleProtection,
// Prusa-Firmware's safety timer); Klipper's idle_timeout says nothing on the serial line.
constexpr const char* kTimerMessages[] = {"Hotend Idle Timeout", "Heating disabled by safety timer",
                                          "KILL caused by too much inactive time"};

std::string duration_text(double seconds) {
  const auto total = static_cast<long long>(std::llround(std::max(0.0, seconds)));
  if (total < 60) return fmt::format("{} s", total);
  if (total < 3600) return fmt::format("{} min {} s", total / 60, total % 60);
  return fmt::format("{} h {} min", total / 3600, (total % 3600) / 60);
}

}  // namespace

std::string_view to_string(ResumeMode mode) {
  switch (mode) {
    case ResumeMode::normal:
      return "normal";
    case ResumeMode::reheat:
      return "reheat";
    case ResumeMode::rehome:
      return "rehome";
  }
  return "?";
}

std::optional<std::string> PauseAttention::refusal(ResumeMode mode) const {
  if (position_lost && mode != ResumeMode::rehome) {
    return "not resuming onto a head whose position is lost: " + message;
  }
  if (heaters_off && mode == ResumeMode::normal) {
    return "not resuming blindly after the heaters went off: " + message;
  }
  return std::nullopt;
}

void PauseWatch::begin(const Expectations& expect, Clock::time_point now) {
  expect_ = expect;
  since_ = now;
  watching_ = true;
  bed_warned_ = false;
  warning_.reset();
  attention_.reset();
}

std::string PauseWatch::elapsed_text(Clock::time_point now) const {
  return duration_text(std::chrono::duration<double>(now - since_).count());
}

void PauseWatch::raise(bool heaters_off, bool position_lost, const std::string& what,
                       Clock::time_point now) {
  PauseAttention next = attention_.value_or(PauseAttention{});
  if ((heaters_off && !next.heaters_off) || (position_lost && !next.position_lost)) {
    next.heaters_off = next.heaters_off || heaters_off;
    next.position_lost = next.position_lost || position_lost;
    std::string todo = next.position_lost
                           ? "make sure the head was not pushed down, then `zipfab resume "
                             "--rehome` (homes X and Y, keeps Z, returns to the park position "
                             "and reheats), or cancel"
                           : "check that the part is still stuck to the bed, then `zipfab resume "
                             "--reheat` (reheats the bed and the hotend first), or cancel";
    next.message = fmt::format("{} {} into the pause; {}", what, elapsed_text(now), todo);
    attention_ = std::move(next);
  }
}

bool PauseWatch::check_temperatures(const TemperatureTracker& temperatures, Clock::time_point now) {
  if (!watching_) return false;
  const bool had = attention_ && attention_->heaters_off;
  const HeaterState bed = temperatures.bed();
  const HeaterState hotend = temperatures.hotend();
  const bool bed_off = expect_.bed_target_c > 0 && bed.reported &&
                       bed.target_c < expect_.bed_target_c - kTargetSlack_c;
  const bool hotend_off = expect_.hotend_target_c > 0 && hotend.reported &&
                          hotend.target_c < expect_.hotend_target_c - kTargetSlack_c;
  if (!had && (bed_off || hotend_off)) {
    std::string heaters = bed_off && hotend_off ? "the bed and the hotend"
                          : bed_off             ? "the bed"
                                                : "the hotend";
    std::string readings = fmt::format(
        "bed {:.1f} °C, target {:.0f} °C (was {:.0f}); hotend {:.1f} °C, target "
        "{:.0f} °C (was {:.0f})",
        bed.current_c, bed.target_c, expect_.bed_target_c, hotend.current_c, hotend.target_c,
        expect_.hotend_target_c);
    std::string timer =
        expect_.idle_timeout_s > 0
            ? fmt::format(" (its idle timeout is {})", duration_text(expect_.idle_timeout_s))
            : std::string();
    std::string what =
        expect_.idle_timeout_stops_motors
            ? fmt::format(
                  "the printer switched {} off, and its motors{}: the "
                  "head's position is lost ({})",
                  heaters, timer, readings)
            : fmt::format("the printer switched {} off{} ({})", heaters, timer, readings);
    raise(true, expect_.idle_timeout_stops_motors, what, now);
    return true;
  }
  if (auto below = temperatures.below_target("B", expect_.bed_tolerance_c); below && !bed_warned_) {
    bed_warned_ = true;
    warning_ = "while paused: the bed " + *below + ": the part may come loose";
  }
  return false;
}

bool PauseWatch::check_text(const std::string& line, Clock::time_point now) {
  if (!watching_) return false;
  for (const char* text : kTimerMessages) {
    if (line.find(text) == std::string::npos) continue;
    if (attention_ && attention_->heaters_off) return false;
    raise(true, expect_.idle_timeout_stops_motors,
          fmt::format("the printer's own timer acted (it said \"{}\")", text), now);
    return true;
  }
  return false;
}

bool PauseWatch::check_position(const Position& position, Clock::time_point now) {
  const bool parked = std::abs(position.x - expect_.park_x) <= kParkTolerance_mm &&
                      std::abs(position.y - expect_.park_y) <= kParkTolerance_mm &&
                      std::abs(position.z - expect_.park_z) <= kParkTolerance_mm;
  if (parked) return false;
  raise(false, true,
        fmt::format("the head is at X{:.2f} Y{:.2f} Z{:.2f}, not at the park position X{:.2f} "
                    "Y{:.2f} Z{:.2f}: it was moved",
                    position.x, position.y, position.z, expect_.park_x, expect_.park_y,
                    expect_.park_z),
        now);
  return true;
}

std::optional<std::string> PauseWatch::take_warning() {
  auto out = std::move(warning_);
  warning_.reset();
  return out;
}

void PauseWatch::position_restored() {
  if (attention_) attention_->position_lost = false;
  if (attention_ && !attention_->heaters_off) attention_.reset();
}

void PauseWatch::heaters_restored() {
  if (attention_) attention_->heaters_off = false;
  if (attention_ && !attention_->position_lost) attention_.reset();
}

double PauseWatch::keepalive_interval_s(double poll_s) const {
  if (expect_.idle_timeout_s <= 0) return poll_s;
  return std::max(0.05, std::min(poll_s, expect_.idle_timeout_s / 3.0));
}

}  // namespace zipfab::printer

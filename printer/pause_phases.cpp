// PausePhases: what each phase of a host pause waits for, and what it asks next.
#include "printer/pause_phases.hpp"

#include <fmt/format.h>

#include <cmath>

#include "profiles/settings.hpp"

namespace zipfab::printer {

namespace {

void append(std::vector<std::string>& to, const std::vector<std::string>& commands) {
  to.insert(to.end(), commands.begin(), commands.end());
}

PhaseStep ending(JobState state, std::string message) {
  PhaseStep step;
  step.finish = state;
  step.finish_message = std::move(message);
  return step;
}

}  // namespace

PausePhases::PausePhases(const profiles::Settings& settings, double bed_tolerance_c)
    : host_pause_(settings),
      mesh_name_(settings.get(profiles::key::mesh_name)),
      idle_timeout_s_(settings.get(profiles::key::idle_timeout_s)),
      idle_timeout_stops_motors_(settings.get(profiles::key::idle_timeout_stops_motors)),
      bed_tolerance_c_(bed_tolerance_c) {}

bool PausePhases::wants_position() const {
  return phase_ == Phase::recording || phase_ == Phase::verifying || phase_ == Phase::resume_check;
}

void PausePhases::ask_position(PhaseStep& step) {
  position_.reset();
  position_requests_ = 1;
  step.send.push_back("M114");
}

bool PausePhases::position_known(PhaseStep& step) {
  if (position_) return true;
  if (position_requests_ >= 3) {
    step = ending(JobState::failed, "the printer does not report its position (M114)");
  } else {
    ++position_requests_;
    step.send.push_back("M114");
  }
  return false;
}

PhaseStep PausePhases::begin_pause(PauseReason reason, int layer, double marker_z,
                                   std::uint64_t marker_file_line) {
  phase_ = Phase::recording;
  reason_ = reason;
  event_ = PauseEvent{};
  event_.reason = reason;
  event_.layer = layer;
  event_.marker_z = marker_z;
  event_.marker_file_line = marker_file_line;
  PhaseStep step;
  position_.reset();
  position_requests_ = 1;
  step.send = HostPause::record_commands();  // M400, M114
  step.state = JobState::pausing;
  step.reason = reason;
  return step;
}

const HostPause::Plan& PausePhases::restore(const PauseEvent& pause, const std::string& mesh_name) {
  event_ = pause;
  if (event_.message.empty()) event_.message = HostPause::message_for(pause.reason, mesh_name);
  reason_ = pause.reason;
  plan_ = host_pause_.plan(pause.recorded, pause.reheat_c, pause.relative_xyz, event_.message);
  restoring_ = true;
  return plan_;
}

PhaseStep PausePhases::begin_verify(bool printer_restarted) {
  if (printer_restarted) {
    return ending(JobState::interrupted,
                  "the printer was reset while paused (it announced a restart): the parked "
                  "position is lost");
  }
  phase_ = Phase::verifying;
  PhaseStep step;
  ask_position(step);
  return step;
}

PhaseStep PausePhases::advance(const PrinterFacts& facts) {
  switch (phase_) {
    case Phase::recording:
      return record(facts);
    case Phase::verifying:
      return verify_parked(facts);
    case Phase::parking:
      return enter_paused(facts);
    case Phase::resume_check:
      return check_resume(facts);
    case Phase::resuming: {
      phase_ = Phase::streaming;
      PhaseStep step;
      step.state = JobState::printing;
      step.resumed = ResumeEvent{resume_mode_, host_pause_.options().restore_timers};
      return step;
    }
    case Phase::cancelling: {
      phase_ = Phase::cancel_sequence;
      PhaseStep step;
      step.send = host_pause_.cancel_commands();
      if (step.send.empty()) return ending(JobState::cancelled, "cancelled by the operator");
      return step;
    }
    case Phase::cancel_sequence:
      return ending(JobState::cancelled, "cancelled by the operator");
    case Phase::streaming:
      if (facts.file_finished) return ending(JobState::done, "every line acknowledged");
      return {};
    case Phase::connecting:
    case Phase::paused:
      return {};
  }
  return {};
}

PhaseStep PausePhases::record(const PrinterFacts& facts) {
  PhaseStep step;
  if (!position_known(step)) return step;
  PauseState state;
  // The G-code sent gives the position to its last digit; M114 (two decimals) fills in what it
  // does not determine (after homing, before the first move).
  state.x = facts.modes.x().value_or(position_->x);
  state.y = facts.modes.y().value_or(position_->y);
  state.z = facts.modes.z().value_or(position_->z);
  state.e = facts.modes.e().value_or(position_->e);
  state.relative_e = facts.modes.relative_e();
  state.feed_mm_s = facts.modes.feed_mm_min() / 60.0;
  const double reheat_c = facts.temperatures.hotend().target_c;
  event_.recorded = state;
  event_.reheat_c = reheat_c;
  event_.relative_xyz = facts.modes.relative_xyz();
  event_.message = HostPause::message_for(reason_, mesh_name_);
  plan_ = host_pause_.plan(state, reheat_c, facts.modes.relative_xyz(), event_.message);
  step.send = plan_.park;
  phase_ = Phase::parking;
  return step;
}

PhaseStep PausePhases::verify_parked(const PrinterFacts& facts) {
  PhaseStep step;
  if (!position_known(step)) return step;
  // Where the park sequence left the head (firmware_pause_sequence's lift).
  const auto& options = host_pause_.options();
  const double park_z = host_pause_.park_z(event_.recorded.z);
  constexpr double kTolerance_mm = 0.1;
  const bool parked = std::abs(position_->x - options.park_x) <= kTolerance_mm &&
                      std::abs(position_->y - options.park_y) <= kTolerance_mm &&
                      std::abs(position_->z - park_z) <= kTolerance_mm;
  if (!parked) {
    return ending(JobState::interrupted,
                  fmt::format("the printer was reset or moved while paused: it is at X{:.2f} "
                              "Y{:.2f} Z{:.2f}, not at the park position X{:.2f} Y{:.2f} "
                              "Z{:.2f}; the parked position is lost",
                              position_->x, position_->y, position_->z, options.park_x,
                              options.park_y, park_z));
  }
  restoring_ = false;
  return enter_paused(facts);
}

PhaseStep PausePhases::enter_paused(const PrinterFacts& facts) {
  phase_ = Phase::paused;
  const auto& options = host_pause_.options();
  PauseWatch::Expectations expect;
  expect.bed_target_c = facts.temperatures.bed().target_c;
  expect.hotend_target_c = facts.temperatures.hotend().target_c;
  expect.park_x = options.park_x;
  expect.park_y = options.park_y;
  expect.park_z = host_pause_.park_z(event_.recorded.z);
  expect.idle_timeout_s = idle_timeout_s_;
  expect.idle_timeout_stops_motors = idle_timeout_stops_motors_;
  expect.bed_tolerance_c = bed_tolerance_c_;
  watch_.begin(expect);
  event_.timers_disarmed = options.disarm_timers;
  event_.attention.reset();
  event_.last_acked_file_line = facts.last_acked_file_line;
  PhaseStep step;
  step.watch_started = true;
  step.state = JobState::paused;
  step.reason = reason_;
  step.state_message = event_.message;
  step.report_paused = true;
  return step;
}

PhaseStep PausePhases::resume(ResumeMode mode) {
  PhaseStep step;
  if (const auto& attention = watch_.attention()) {
    if (auto refusal = attention->refusal(mode)) {
      step.message = *refusal;
      return step;  // still paused, still needing attention
    }
  }
  resume_mode_ = mode;
  if (mode == ResumeMode::rehome) {
    step.send = host_pause_.rehome_commands(watch_.expectations().park_z);
  }
  ask_position(step);  // never onto a moved head: M114 first
  phase_ = Phase::resume_check;
  step.state = JobState::resuming;
  step.reason = reason_;
  return step;
}

PhaseStep PausePhases::check_resume(const PrinterFacts& facts) {
  PhaseStep step;
  if (!position_known(step)) return step;
  // The last report before the resume counts too.
  const bool heaters_went_off = watch_.check_temperatures(facts.temperatures);
  const auto& raised = watch_.attention();
  if ((heaters_went_off && raised && raised->refusal(resume_mode_)) ||
      watch_.check_position(*position_)) {
    phase_ = Phase::paused;
    return attention_step();
  }
  if (resume_mode_ == ResumeMode::rehome) watch_.position_restored();
  const auto& attention = watch_.attention();
  if (attention && attention->heaters_off) {
    const double bed_c = watch_.expectations().bed_target_c;
    if (bed_c > 0) append(step.send, host_pause_.reheat_bed_commands(bed_c));
    watch_.heaters_restored();
  }
  watch_.end();
  event_.attention.reset();
  step.attention = "";
  append(step.send, plan_.resume);
  phase_ = Phase::resuming;
  return step;
}

PhaseStep PausePhases::cancel() {
  if (cancelling()) return {};
  if (phase_ == Phase::connecting) return ending(JobState::cancelled, "cancelled before printing");
  watch_.end();
  phase_ = Phase::cancelling;
  PhaseStep step;
  step.attention = "";
  step.state = JobState::cancelling;
  return step;
}

PhaseStep PausePhases::attention_step() {
  PhaseStep step;
  const auto& attention = watch_.attention();
  if (!attention) return step;
  step.attention = attention->message;
  step.state = JobState::paused;
  step.reason = reason_;
  step.state_message = attention->message;
  step.message = "needs attention: " + attention->message;
  event_.attention = attention;
  step.report_paused = true;
  return step;
}

}  // namespace zipfab::printer

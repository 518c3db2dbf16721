// Streamer: operator requests and the pause phases: park, verify, paused, resume, cancel.
#include "printer/streamer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "core/contained.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/marlin_arc.hpp"
#include "printer/reply_parser.hpp"
#include "printer/streamer_support.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

using namespace streamer_detail;

// ---- operator requests and phases -------------------------------------------------------------

void Streamer::handle_requests() {
  if (restoring_) {
    // A restored pause keeps its requests until it is known to be parked (then they act on
    // it); only a stall during the check ends at once.
    if (stalled_ && want_resume_.exchange(false)) end_stall();
    return;
  }
  if (want_cancel_.exchange(false)) begin_cancel();
  if (want_pause_.exchange(false) && phase_ == Phase::streaming && !is_final(job_.state)) {
    begin_pause(PauseReason::operator_request, job_.last_acked_layer, 0, 0);
  }
  if (want_resume_.exchange(false)) {
    if (stalled_ && phase_ != Phase::paused) {
      end_stall();
    } else if (phase_ == Phase::paused) {
      if (stalled_) end_stall();  // silent while parked: the operator answered the pause
      begin_resume(want_resume_mode_.load());
    } else if (firmware_waits_user_ || prompt_open_) {
      if (firmware_.capability("EMERGENCY_PARSER")) {
        // Unnumbered: the emergency parser acts on it on arrival, even with a full queue.
        std::string command = prompt_open_ ? "M876 S0" : "M108";
        InFlight entry;
        entry.bytes = command.size() + 1;
        entry.command = command;
        write_line(command, std::move(entry));
        prompt_open_ = false;
      } else {
        message("the firmware has no emergency parser: confirm on the printer itself");
      }
      firmware_waits_user_ = false;
    }
  }
}

void Streamer::end_stall() {
  stalled_ = false;
  probes_sent_ = 0;
  last_heard_ = Clock::now();
  if (phase_ == Phase::paused || restoring_) {
    set_state(JobState::paused, pause_reason_, pause_event_.message);
  } else {
    set_state(JobState::printing);
  }
}

void Streamer::begin_pause(PauseReason reason, int layer, double marker_z,
                           std::uint64_t marker_file_line) {
  planner_watch_.interrupt();  // the planner drains on purpose now
  phase_ = Phase::recording;
  pause_reason_ = reason;
  pause_event_ = PauseEvent{};
  pause_event_.reason = reason;
  pause_event_.layer = layer;
  pause_event_.marker_z = marker_z;
  pause_event_.marker_file_line = marker_file_line;
  position_.reset();
  position_requests_ = 1;
  for (auto& command : HostPause::record_commands()) queue_.push_back(command);
  set_state(JobState::pausing, reason);
}

void Streamer::advance_phase() {
  if (!idle()) return;
  switch (phase_) {
    case Phase::recording: {
      if (!position_known()) return;
      PauseState state;
      // The G-code sent gives the position to its last digit; M114 (two decimals) fills in
      // what it does not determine (after homing, before the first move).
      state.x = modes_.x().value_or(position_->x);
      state.y = modes_.y().value_or(position_->y);
      state.z = modes_.z().value_or(position_->z);
      state.e = modes_.e().value_or(position_->e);
      state.relative_e = modes_.relative_e();
      state.feed_mm_s = modes_.feed_mm_min() / 60.0;
      double reheat_c = 0;
      {
        std::lock_guard lock(mutex_);
        reheat_c = temps_.hotend().target_c;
      }
      std::string mesh_name = settings_.get(profiles::key::mesh_name);
      pause_event_.recorded = state;
      pause_event_.reheat_c = reheat_c;
      pause_event_.relative_xyz = modes_.relative_xyz();
      pause_event_.message = HostPause::message_for(pause_reason_, mesh_name);
      plan_ = host_pause_.plan(state, reheat_c, modes_.relative_xyz(), pause_event_.message);
      for (auto& command : plan_.park) queue_.push_back(command);
      phase_ = Phase::parking;
      return;
    }
    case Phase::verifying:
      verify_parked();
      return;
    case Phase::parking:
      enter_paused();
      return;
    case Phase::resume_check:
      check_resume();
      return;
    case Phase::resuming: {
      phase_ = Phase::streaming;
      set_state(JobState::printing);
      ResumeEvent event{resume_mode_, host_pause_.options().restore_timers};
      if (observer_) contained("streamer: on_resumed", [&] { observer_->on_resumed(event); });
      return;
    }
    case Phase::cancelling:
      for (auto& command : host_pause_.cancel_commands()) queue_.push_back(command);
      phase_ = Phase::cancel_sequence;
      if (queue_.empty()) finish(JobState::cancelled, "cancelled by the operator");
      return;
    case Phase::cancel_sequence:
      finish(JobState::cancelled, "cancelled by the operator");
      return;
    case Phase::streaming:
      if (source_done_ && !lookahead_) finish(JobState::done, "every line acknowledged");
      return;
    case Phase::connecting:
    case Phase::paused:
      return;
  }
}

void Streamer::begin_verify() {
  if (firmware_announced_start_) {
    finish(JobState::interrupted,
           "the printer was reset while paused (it announced a restart): the parked position is "
           "lost");
    return;
  }
  phase_ = Phase::verifying;
  position_.reset();
  position_requests_ = 1;
  queue_.push_back("M114");
}

bool Streamer::position_known() {
  if (position_) return true;
  if (position_requests_ >= 3) {
    finish(JobState::failed, "the printer does not report its position (M114)");
  } else {
    ++position_requests_;
    queue_.push_back("M114");
  }
  return false;
}

void Streamer::verify_parked() {
  if (!position_known()) return;
  // Where the park sequence left the head (firmware_pause_sequence's lift).
  const auto& options = host_pause_.options();
  const auto& recorded = pause_event_.recorded;
  const double park_z = host_pause_.park_z(recorded.z);
  constexpr double kTolerance_mm = 0.1;
  bool parked = std::abs(position_->x - options.park_x) <= kTolerance_mm &&
                std::abs(position_->y - options.park_y) <= kTolerance_mm &&
                std::abs(position_->z - park_z) <= kTolerance_mm;
  if (!parked) {
    finish(JobState::interrupted,
           fmt::format("the printer was reset or moved while paused: it is at X{:.2f} Y{:.2f} "
                       "Z{:.2f}, not at the park position X{:.2f} Y{:.2f} Z{:.2f}; the parked "
                       "position is lost",
                       position_->x, position_->y, position_->z, options.park_x, options.park_y,
                       park_z));
    return;
  }
  restoring_ = false;
  enter_paused();
}

void Streamer::enter_paused() {
  phase_ = Phase::paused;
  const auto& options = host_pause_.options();
  PauseWatch::Expectations expect;
  {
    std::lock_guard lock(mutex_);
    expect.bed_target_c = temps_.bed().target_c;
    expect.hotend_target_c = temps_.hotend().target_c;
  }
  expect.park_x = options.park_x;
  expect.park_y = options.park_y;
  expect.park_z = host_pause_.park_z(pause_event_.recorded.z);
  expect.idle_timeout_s = idle_timeout_s_;
  expect.idle_timeout_stops_motors = idle_timeout_stops_motors_;
  expect.bed_tolerance_c = options_.bed_tolerance_c;
  pause_watch_.begin(expect);
  next_watch_ = Clock::now() + seconds(pause_watch_.keepalive_interval_s(options_.paused_poll_s));
  pause_event_.timers_disarmed = options.disarm_timers;
  pause_event_.attention.reset();
  pause_event_.last_acked_file_line = job_.last_acked_file_line;
  set_state(JobState::paused, pause_reason_, pause_event_.message);
  if (observer_) contained("streamer: on_paused", [&] { observer_->on_paused(pause_event_); });
}

void Streamer::begin_resume(ResumeMode mode) {
  if (const auto& attention = pause_watch_.attention()) {
    if (auto refusal = attention->refusal(mode)) {
      message(*refusal);
      return;  // still paused, still needing attention
    }
  }
  resume_mode_ = mode;
  if (mode == ResumeMode::rehome) {
    for (auto& command : host_pause_.rehome_commands(pause_watch_.expectations().park_z))
      queue_.push_back(command);
  }
  // Never onto a moved head: M114 first.
  position_.reset();
  position_requests_ = 1;
  queue_.push_back("M114");
  phase_ = Phase::resume_check;
  set_state(JobState::resuming, pause_reason_);
}

void Streamer::check_resume() {
  if (!position_known()) return;
  bool heaters_went_off = false;
  {
    std::lock_guard lock(mutex_);  // the last report before the resume counts too
    heaters_went_off = pause_watch_.check_temperatures(temps_);
  }
  const auto& raised = pause_watch_.attention();
  if ((heaters_went_off && raised && raised->refusal(resume_mode_)) ||
      pause_watch_.check_position(*position_)) {
    phase_ = Phase::paused;
    notify_attention();
    return;
  }
  if (resume_mode_ == ResumeMode::rehome) pause_watch_.position_restored();
  const auto& attention = pause_watch_.attention();
  if (attention && attention->heaters_off) {
    const double bed_c = pause_watch_.expectations().bed_target_c;
    if (bed_c > 0)
      for (auto& command : host_pause_.reheat_bed_commands(bed_c)) queue_.push_back(command);
    pause_watch_.heaters_restored();
  }
  pause_watch_.end();
  pause_event_.attention.reset();
  {
    std::lock_guard lock(mutex_);
    job_.attention.clear();
  }
  for (auto& command : plan_.resume) queue_.push_back(command);
  phase_ = Phase::resuming;
}

void Streamer::begin_cancel() {
  if (is_final(job_.state) || phase_ == Phase::cancelling || phase_ == Phase::cancel_sequence) {
    return;
  }
  if (phase_ == Phase::connecting) {
    finish(JobState::cancelled, "cancelled before printing");
    return;
  }
  queue_.clear();
  lookahead_.reset();
  source_done_ = true;
  // A heat wait or M0 in flight would hold the cancel back: the emergency parser breaks it.
  bool waiting = lines_.any([](const InFlight& f) { return f.traits.breakable_wait; });
  if (waiting && firmware_.capability("EMERGENCY_PARSER")) {
    InFlight entry;
    entry.bytes = 5;
    entry.command = "M108";
    write_line("M108", std::move(entry));
  }
  stalled_ = false;
  pause_watch_.end();
  {
    std::lock_guard lock(mutex_);
    job_.attention.clear();
  }
  phase_ = Phase::cancelling;
  set_state(JobState::cancelling);
}

}  // namespace zipfab::printer

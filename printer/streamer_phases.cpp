// Streamer: operator requests, and the pause phases (PausePhases) driven and their steps done.
#include "printer/streamer.hpp"

#include "core/contained.hpp"
#include "printer/streamer_support.hpp"

namespace zipfab::printer {

using namespace streamer_detail;

// ---- operator requests and phases -------------------------------------------------------------

void Streamer::handle_requests() {
  if (phases_.restoring()) {
    // A restored pause keeps its requests until it is known to be parked (then they act on
    // it); only a stall during the check ends at once.
    if (stalled_ && want_resume_.exchange(false)) end_stall();
    return;
  }
  if (want_cancel_.exchange(false)) begin_cancel();
  if (want_pause_.exchange(false) && phases_.streaming() && !is_final(job_.state)) {
    begin_pause(PauseReason::operator_request, job_.last_acked_layer, 0, 0);
  }
  if (want_resume_.exchange(false)) {
    if (stalled_ && !phases_.paused()) {
      end_stall();
    } else if (phases_.paused()) {
      if (stalled_) end_stall();  // silent while parked: the operator answered the pause
      apply(phases_.resume(want_resume_mode_.load()));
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
  if (phases_.paused() || phases_.restoring()) {
    set_state(JobState::paused, phases_.reason(), phases_.event().message);
  } else {
    set_state(JobState::printing);
  }
}

void Streamer::begin_pause(PauseReason reason, int layer, double marker_z,
                           std::uint64_t marker_file_line) {
  planner_watch_.interrupt();  // the planner drains on purpose now
  apply(phases_.begin_pause(reason, layer, marker_z, marker_file_line));
}

// Read on the streamer's thread, the only one that writes them: no lock and no copy (this runs
// on every idle turn of the loop); the lock is for snapshot() and temperatures() elsewhere.
PrinterFacts Streamer::printer_facts() const {
  return PrinterFacts{modes_, temps_, job_.last_acked_file_line, source_done_ && !lookahead_};
}

void Streamer::advance_phase() {
  if (idle()) apply(phases_.advance(printer_facts()));
}

void Streamer::apply(PhaseStep step) {
  for (auto& command : step.send) queue_.push_back(std::move(command));
  if (step.attention) {
    std::lock_guard lock(mutex_);
    job_.attention = *step.attention;
  }
  if (step.state) set_state(*step.state, step.reason, step.state_message);
  if (!step.message.empty()) message(step.message);
  if (step.watch_started) {
    const double interval_s = phases_.watch().keepalive_interval_s(options_.paused_poll_s);
    next_watch_ = Clock::now() + seconds(interval_s);
  }
  if (step.report_paused && observer_) {
    contained("streamer: on_paused", [&] { observer_->on_paused(phases_.event()); });
  }
  if (step.resumed && observer_) {
    contained("streamer: on_resumed", [&] { observer_->on_resumed(*step.resumed); });
  }
  if (step.finish) finish(*step.finish, step.finish_message);
}

void Streamer::begin_cancel() {
  if (is_final(job_.state) || phases_.cancelling()) return;
  if (phases_.phase() != Phase::connecting) {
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
  }
  apply(phases_.cancel());
}

}  // namespace zipfab::printer

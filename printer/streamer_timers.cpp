// Streamer: the timers: silence and probes, temperature polls, the watch over a parked printer.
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

void Streamer::check_timers(Clock::time_point now) {
  if (settling_) {
    if (now >= settle_deadline_) finish_settle();
    return;
  }
  if (!lines_.empty() && !stalled_) {
    bool long_running = lines_.any([](const InFlight& f) { return f.traits.long_command; });
    double limit = probes_sent_ > 0 ? options_.probe_timeout_s
                   : long_running   ? options_.long_command_timeout_s
                                    : options_.reply_timeout_s;
    if (now - last_heard_ >= seconds(limit)) {
      if (probes_sent_ == 0 && probe_rounds_ >= kLostOkProbeRounds) {
        resync_lost_oks();
      } else if (probes_sent_ < options_.probe_attempts) {
        ++probes_sent_;
        ++probe_rounds_;
        {
          std::lock_guard lock(mutex_);
          ++job_.timeouts;
        }
        last_heard_ = now;
        send_probe();
      } else if (phases_.phase() == Phase::connecting) {
        finish(JobState::failed, "the printer stopped answering during the handshake");
      } else {
        stall(fmt::format("the printer is not responding (no reply to {} M105 probes)",
                          probes_sent_));
      }
    }
  }
  if (phases_.paused() && !stalled_ && idle() && now >= next_watch_) watch_pause(now);
  if (phases_.streaming() && !stalled_ && now >= next_temperature_poll_) poll_temperatures(now);
}

// Printing on a firmware without auto-report: an M105 every printing_poll_s, as an ordinary
// queued line, so that the temperatures shown are live (OctoPrint polls every 5 s too).
void Streamer::poll_temperatures(Clock::time_point now) {
  const bool auto_report =
      firmware_.capability("AUTOREPORT_TEMP") && options_.autoreport_interval_s > 0;
  if (auto_report || options_.printing_poll_s <= 0) {
    next_temperature_poll_ = Clock::time_point::max();
    return;
  }
  next_temperature_poll_ = now + seconds(options_.printing_poll_s);
  const bool pending = lines_.any([](const InFlight& f) { return f.traits.m105; }) ||
                       std::find(queue_.begin(), queue_.end(), "M105") != queue_.end();
  if (!pending) queue_.push_back("M105");
}

void Streamer::watch_pause(Clock::time_point now) {
  next_watch_ = now + seconds(phases_.watch().keepalive_interval_s(options_.paused_poll_s));
  // The keep-awake command goes whatever the auto-report: a report does not tell the firmware
  // that a host is there. Without auto-report, M105 also brings the temperatures to watch.
  if (!options_.keepalive_command.empty()) queue_.push_back(options_.keepalive_command);
  bool auto_report = firmware_.capability("AUTOREPORT_TEMP") && options_.autoreport_interval_s > 0;
  if (!auto_report && command_word(options_.keepalive_command) != "M105") queue_.push_back("M105");
  bool raised = false;
  {
    std::lock_guard lock(mutex_);
    raised = phases_.watch().check_temperatures(temps_, now);
  }
  if (raised) apply(phases_.attention_step());
  if (auto warning = phases_.watch().take_warning()) message(*warning);
}

void Streamer::stall(const std::string& why) {
  stalled_ = true;
  // Parked, nothing waits to be sent: the pause the operator answers stays the one that matters
  // (its resume() resumes it), and the stall ends when the printer answers again.
  if (phases_.paused() && !phases_.restoring()) {
    message(why + " while paused; " + where());
    return;
  }
  set_state(JobState::paused, PauseReason::not_responding,
            why + "; nothing is lost, " + where() + "; resume when it answers");
  message(job_.message);
  if (observer_) {
    PauseEvent event;
    event.reason = PauseReason::not_responding;
    event.message = job_.message;
    event.layer = job_.last_acked_layer;
    event.last_acked_file_line = job_.last_acked_file_line;
    contained("streamer: on_paused", [&] { observer_->on_paused(event); });
  }
}

}  // namespace zipfab::printer

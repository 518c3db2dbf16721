#include "printer/sim/sim_firmware.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace zipfab::printer::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Marlin 2.x strings (Marlin/src/core/language.h): hosts look for them, keep them exact.
constexpr const char* kErrKilled = "Error:Printer halted. kill() called!";
constexpr const char* kBusyPausedForUser = "busy: paused for user";

}  // namespace

SimFirmware::SimFirmware(const SimOptions& options, EntrySink on_entry, EventSink on_event)
    : opt_(options),
      on_entry_(std::move(on_entry)),
      on_event_(std::move(on_event)),
      rng_(options.seed),
      loop_rng_(options.seed ^ 0x9e3779b97f4a7c15ULL),
      rx_capacity_(options.rx_buffer_bytes > 1 ? options.rx_buffer_bytes - 1 : 1),
      hotend_(options.hotend_tau_s, options.ambient_c, options.heat_time_scale),
      bed_(options.bed_tau_s, options.ambient_c, options.heat_time_scale),
      timers_(options) {
  if (opt_.bufsize < 1) opt_.bufsize = 1;
  if (opt_.planner_blocks < 2) opt_.planner_blocks = 2;
  if (opt_.max_cmd_size < 8) opt_.max_cmd_size = 8;
}

// ---- output helpers --------------------------------------------------------------------------

void SimFirmware::print(std::string_view line) {
  out_.append(line);
  out_ += '\n';
}

std::string SimFirmware::take_output() {
  std::string out;
  out.swap(out_);
  return out;
}

double SimFirmware::uniform() {
  return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
}

void SimFirmware::event(const char* name, std::optional<std::int64_t> line, std::int64_t count,
                        double now_s) {
  if (on_event_) on_event_(TraceEvent{name, line, count, now_s});
}

std::string SimFirmware::heater_states(double now_s) const {
  return " T:" + fixed2(hotend_.temperature_c(now_s)) + " /" + fixed2(hotend_.target_c()) +
         " B:" + fixed2(bed_.temperature_c(now_s)) + " /" + fixed2(bed_.target_c()) +
         " @:" + std::to_string(hotend_.power(now_s, opt_.temp_window_c)) +
         " B@:" + std::to_string(bed_.power(now_s, opt_.temp_window_c));
}

void SimFirmware::banner() {
  print("start");
  print("echo:Marlin " + opt_.firmware_version);
  print("echo: Last Updated: 2022-12-22 | Author: (zipfab-sim)");
  print("echo: Compiled: Dec 22 2022");
  print("echo: Free Memory: 2345  PlannerBufferBytes: " + std::to_string(88 * opt_.planner_blocks));
  print("echo:Hardcoded Default Settings Loaded");
  print("echo:; Steps per unit:");
  print("echo: M92 X80.00 Y80.00 Z400.00 E93.00");
}

void SimFirmware::boot(double now_s) {
  last_run_s_ = std::max(last_run_s_, now_s);
  event("boot", std::nullopt, 0, now_s);
  if (opt_.banner) banner();
}

// ---- planner -------------------------------------------------------------------------------

std::size_t SimFirmware::planner_count(double now_s) {
  while (!planner_.empty() && planner_.front() <= now_s) planner_.pop_front();
  return planner_.size();
}

int SimFirmware::planner_free(double now_s) {
  // Marlin's moves_free(): BLOCK_BUFFER_SIZE - 1 - movesplanned()
  return opt_.planner_blocks - 1 - static_cast<int>(planner_count(now_s));
}

void SimFirmware::quickstop() {
  planner_.clear();
}

// ---- faults --------------------------------------------------------------------------------

void SimFirmware::kill(double now_s) {
  if (halted_) return;
  hotend_.set_target(0, now_s);
  bed_.set_target(0, now_s);
  print(kErrKilled);
  halted_ = true;
  stats_.halted = true;
  queue_.clear();
  planner_.clear();
  wait_for_user_ = wait_for_heatup_ = false;
  event("killed", last_n_, 0, now_s);
}

void SimFirmware::reset(double now_s) {
  ++stats_.resets;
  event("reset", last_n_, 0, now_s);
  queue_.clear();
  planner_.clear();
  rx_.clear();
  line_.clear();
  ep_line_.clear();
  skip_to_eol_ = false;
  last_n_ = 0;
  x_ = y_ = z_ = e_ = 0;
  feed_mm_min_ = 1500;
  relative_ = relative_e_ = false;
  fan_ = 0;
  steppers_on_ = false;
  hotend_.set_target(0, now_s);  // the heaters keep their heat, not their targets
  bed_.set_target(0, now_s);
  autoreport_s_ = 0;
  wait_for_user_ = wait_for_heatup_ = false;
  stall_until_s_.reset();
  if (opt_.banner) banner();
}

// ---- main loop -----------------------------------------------------------------------------

void SimFirmware::run(double now_s) {
  now_s = std::max(now_s, last_run_s_);
  last_run_s_ = now_s;
  if (disconnect_) return;
  if (stall_until_s_) {
    if (now_s < *stall_until_s_) return;
    stall_until_s_.reset();
    event("stall_end", last_n_, 0, now_s);
  }
  if (opt_.thermal_runaway_at_s && !runaway_done_ && !halted_ &&
      now_s >= *opt_.thermal_runaway_at_s) {
    runaway_done_ = true;
    print("Error:Thermal Runaway, system stopped! Heater_ID: 0");
    event("thermal_runaway", last_n_, 0, now_s);
    kill(now_s);
  }
  if (halted_) {
    read_serial(now_s);
    return;
  }
  for (int guard = 0; guard < 1000000; ++guard) {
    poll_serial(now_s);
    if (dropping_ && rx_free() > 0) {
      event("overflow", std::nullopt, burst_, now_s);
      dropping_ = false;
    }
    if (disconnect_ || halted_ || stall_until_s_) return;
    autoreport(now_s);
    idle_timers(now_s);
    if (halted_) return;
    if (queue_.empty()) return;
    if (!step_head(now_s)) return;
    if (halted_ || queue_.empty()) return;
    queue_.pop_front();
  }
}

void SimFirmware::idle_timers(double now_s) {
  const auto fired = timers_.poll(now_s, hotend_.temperature_c(now_s), steppers_on_);
  if (fired.steppers_off) {
    steppers_on_ = false;  // the position is no longer held
    event("steppers_off", last_n_, 0, now_s);
  }
  // Klipper's timer also fires on a printer that is already idle and cold: only a firing that
  // switched something off is an event.
  const bool something_on = hotend_.target_c() > 0 || bed_.target_c() > 0 || fired.steppers_off;
  if (fired.heaters_off && (something_on || !timers_.klipper_style())) {
    // Marlin's timed_out() lowers but never raises; Klipper's TURN_OFF_HEATERS.
    if (!timers_.klipper_style()) print("Hotend Idle Timeout");
    hotend_.set_target(0, now_s);
    bed_.set_target(0, now_s);
    event("idle_timeout", last_n_, 0, now_s);
  }
  if (fired.kill) {
    print("Error:KILL caused by too much inactive time - current command: " + last_command_);
    event("inactivity_shutdown", last_n_, 0, now_s);
    kill(now_s);
  }
}

void SimFirmware::autoreport(double now_s) {
  if (autoreport_s_ <= 0 || now_s < next_autoreport_s_) return;
  print(heater_states(now_s));
  next_autoreport_s_ += autoreport_s_;
  if (next_autoreport_s_ <= now_s) next_autoreport_s_ = now_s + autoreport_s_;
}

double SimFirmware::next_wakeup_s(double now_s) const {
  if (disconnect_) return kInf;
  if (stall_until_s_) return *stall_until_s_;
  double t = kInf;
  if (opt_.thermal_runaway_at_s && !runaway_done_ && !halted_)
    t = std::min(t, *opt_.thermal_runaway_at_s);
  if (halted_) return rx_.empty() ? t : now_s;
  if (autoreport_s_ > 0) t = std::min(t, next_autoreport_s_);
  t = std::min(t, timers_.next_deadline_s());
  if (!rx_.empty() && queue_.size() < static_cast<std::size_t>(opt_.bufsize)) {
    if (next_serial_s_ > now_s)
      t = std::min(t, next_serial_s_);  // the next main loop
    else
      return now_s;
  }
  if (queue_.empty()) return t;
  const Command& c = queue_.front();
  switch (c.phase) {
    case Phase::begin:
    case Phase::finish:
      return now_s;
    case Phase::planner:
      if (planner_.size() + 1 < static_cast<std::size_t>(opt_.planner_blocks)) return now_s;
      t = std::min(t, planner_.front());
      break;
    case Phase::sync:
      t = std::min(t, planner_.empty() ? now_s : planner_.back());
      break;
    case Phase::timed:
    case Phase::user:
      t = std::min(t, c.deadline_s);
      if (c.phase == Phase::user && !wait_for_user_) return now_s;
      break;
    case Phase::heating: {
      if (!wait_for_heatup_) return now_s;
      const SimHeater& h = c.heater == 0 ? hotend_ : bed_;
      t = std::min(t, c.wait_cooling ? h.time_within_s(opt_.temp_window_c)
                                     : h.time_reaching_s(h.target_c() - opt_.temp_window_c));
      if (c.wait_scale > 0) t = std::min(t, c.wait_start_s + c.next_report * c.wait_scale);
      break;
    }
  }
  if (c.wait_scale > 0) t = std::min(t, c.wait_start_s + c.next_keepalive * c.wait_scale);
  return std::max(t, now_s);
}

// ---- command execution ---------------------------------------------------------------------

void SimFirmware::start_wait(Command& c, Phase phase, double now_s, double scale,
                             const char* busy) {
  c.phase = phase;
  c.wait_start_s = now_s;
  c.wait_scale = scale;
  c.next_keepalive = opt_.keepalive_s;  // Marlin's first keepalive comes one interval in
  c.next_report = 0;
  c.busy_text = busy;
}

void SimFirmware::keepalive(Command& c, double now_s, double end_s) {
  if (c.wait_scale <= 0 || opt_.keepalive_s <= 0) return;
  // Every keepalive due by now, but none at or after the end of the wait.
  const double sim = (std::min(now_s, end_s) - c.wait_start_s) / c.wait_scale;
  const double end_sim = (end_s - c.wait_start_s) / c.wait_scale;
  while (c.next_keepalive <= sim && c.next_keepalive < end_sim) {
    print(std::string("echo:") + c.busy_text);
    ++stats_.keepalives_sent;
    c.next_keepalive += opt_.keepalive_s;
  }
}

void SimFirmware::heater_reports(Command& c, double now_s) {
  if (c.wait_scale <= 0) {
    if (c.next_report == 0) print(heater_states(now_s));
    c.next_report = 1;
    return;
  }
  const double sim = (now_s - c.wait_start_s) / c.wait_scale;
  while (c.next_report <= sim) {  // M109/M190 print the heaters once a second while waiting
    print(heater_states(c.wait_start_s + c.next_report * c.wait_scale));
    c.next_report += 1.0;
  }
}

void SimFirmware::ok_to_send(const Command& c, double now_s) {
  if (opt_.drop_ok_rate > 0 && uniform() < opt_.drop_ok_rate) {
    ++stats_.dropped_oks;
    event("dropped_ok", c.line_number, 0, now_s);
    return;
  }
  std::string ok = "ok";
  const bool plain =
      opt_.plain_oks_from_line && c.line_number && *c.line_number >= *opt_.plain_oks_from_line;
  if (opt_.advanced_ok && !plain) {
    if (!c.buffer.empty() && c.buffer.front() == 'N') {
      ok += " N";
      for (std::size_t i = 1;
           i < c.buffer.size() && (std::isdigit(static_cast<unsigned char>(c.buffer[i])) ||
                                   c.buffer[i] == '-' || c.buffer[i] == '+');
           ++i)
        ok += c.buffer[i];
    }
    ok += " P" + std::to_string(planner_free(now_s));
    ok += " B" + std::to_string(opt_.bufsize - static_cast<int>(queue_.size()));
  }
  print(ok);
  ++stats_.oks_sent;
}

void SimFirmware::trace(const Command& c, double now_s) {
  ++executed_;
  stats_.lines_executed = executed_;
  if (!on_entry_) return;
  TraceEntry e;
  e.index = executed_;
  e.line_number = c.line_number;
  e.command = c.cmd;
  e.x = x_;
  e.y = y_;
  e.z = z_;
  e.e = e_;
  e.e_total = e_total_;
  e.feed_mm_min = feed_mm_min_;
  e.hotend_c = hotend_.temperature_c(now_s);
  e.hotend_target_c = hotend_.target_c();
  e.bed_c = bed_.temperature_c(now_s);
  e.bed_target_c = bed_.target_c();
  e.fan = fan_;
  e.relative_e = relative_e_;
  e.t_s = now_s;
  on_entry_(e);
}

void SimFirmware::finish(Command& c, double now_s, bool send_ok) {
  last_command_ = c.cmd;
  trace(c, now_s);
  if (send_ok) ok_to_send(c, now_s);
  c.phase = Phase::finish;
}

void SimFirmware::move(const Command& c, double now_s) {
  const SimParams p = SimParams::parse(args_of(c.cmd));
  auto axis = [&](char k, double current, bool relative) {
    if (!p.has(k)) return current;
    return relative ? current + p.get(k) : p.get(k);
  };
  if (p.has('F') && p.get('F') > 0) feed_mm_min_ = p.get('F');
  plan_move(axis('X', x_, relative_), axis('Y', y_, relative_), axis('Z', z_, relative_),
            axis('E', e_, relative_ || relative_e_), now_s);
}

// G2/G3 as Marlin's plan_arc: the arc is cut into segments (printer/marlin_arc.hpp), each a
// planner block; the command waits while the planner is full, and its ok comes after the last.
bool SimFirmware::plan_arc(Command& c, double now_s) {
  if (!c.arc_started) {
    c.arc_started = true;
    const SimParams p = SimParams::parse(args_of(c.cmd));
    auto axis = [&](char k, double current, bool relative) {
      if (!p.has(k)) return current;
      return relative ? current + p.get(k) : p.get(k);
    };
    if (p.has('F') && p.get('F') > 0) feed_mm_min_ = p.get('F');
    const ArcAxes start{x_, y_, z_, e_};
    const ArcAxes target{axis('X', x_, relative_), axis('Y', y_, relative_),
                         axis('Z', z_, relative_), axis('E', e_, relative_ || relative_e_)};
    const auto arc = MarlinArc::from_words(start, target, c.code == 2, p);
    if (!arc) {
      print("echo:G2/G3 needs I J or R with a distinct end");  // Marlin: "Arc radius error"
      return true;
    }
    if (!arc->fits_firmware()) {
      print("echo:Arc too long: more than 65535 segments");
      return true;
    }
    c.arc = arc->segments();
    ++stats_.arcs;
    stats_.arc_segments += static_cast<std::int64_t>(c.arc.size());
  }
  while (c.arc_next < c.arc.size()) {
    if (planner_count(now_s) + 1 >= static_cast<std::size_t>(opt_.planner_blocks)) return false;
    const ArcAxes& to = c.arc[c.arc_next++];
    plan_move(to.x, to.y, to.z, to.e, now_s);
  }
  return true;
}

void SimFirmware::plan_move(double nx, double ny, double nz, double ne, double now_s) {
  double distance =
      std::sqrt((nx - x_) * (nx - x_) + (ny - y_) * (ny - y_) + (nz - z_) * (nz - z_));
  if (distance < 1e-9) distance = std::abs(ne - e_);
  const double feed_mm_s = std::min(feed_mm_min_ / 60.0, opt_.max_feed_mm_s);
  const double duration_s = (distance > 0 && feed_mm_s > 0) ? distance / feed_mm_s : 0;
  stats_.sim_motion_s += duration_s;
  double end_s = now_s;
  if (duration_s > 0 && opt_.time_scale > 0) {
    // The planner ran dry: the last move ended before this one came.
    if (planner_count(now_s) == 0 && last_move_end_s_ > 0 && now_s > last_move_end_s_) {
      stats_.planner_gap_s += now_s - last_move_end_s_;
      ++stats_.planner_gaps;
    }
    const double start = planner_.empty() ? now_s : std::max(now_s, planner_.back());
    end_s = start + duration_s * opt_.time_scale;
    last_move_end_s_ = end_s;
    planner_.push_back(end_s);
  }
  if (distance > 0) timers_.note_motion(end_s, ne != e_);
  e_total_ += ne - e_;
  x_ = nx;
  y_ = ny;
  z_ = nz;
  e_ = ne;
  steppers_on_ = true;
}

bool SimFirmware::extended_command(Command& c, double now_s) {
  const std::string_view cmd = c.cmd;
  const auto word_end = cmd.find(' ');
  const std::string_view word = cmd.substr(0, word_end);
  const std::string_view rest = word_end == std::string_view::npos ? "" : cmd.substr(word_end + 1);
  auto value = [&](std::string_view key) -> std::optional<double> {
    const auto at = rest.find(std::string(key) + "=");
    if (at == std::string_view::npos) return std::nullopt;
    return std::strtod(std::string(rest.substr(at + key.size() + 1)).c_str(), nullptr);
  };
  if (word == "SET_IDLE_TIMEOUT" && timers_.klipper_style()) {
    if (auto timeout = value("TIMEOUT")) {
      timers_.set_idle_timeout(*timeout, now_s);
      char text[96];
      std::snprintf(text, sizeof text, "// idle_timeout: Timeout set to %.2f s", *timeout);
      print(text);
    }
    finish(c, now_s);
    return true;
  }
  if (word == "SET_KINEMATIC_POSITION" && timers_.klipper_style()) {
    if (auto v = value("X")) x_ = *v;
    if (auto v = value("Y")) y_ = *v;
    if (auto v = value("Z")) z_ = *v;
    steppers_on_ = true;
    finish(c, now_s);
    return true;
  }
  return false;
}

bool SimFirmware::step_head(double now_s) {
  Command& c = queue_.front();
  if (c.phase == Phase::begin && begin(c, now_s)) return true;
  for (;;) {
    switch (c.phase) {
      case Phase::begin:
      case Phase::finish:
        return true;
      case Phase::planner:
        return step_planner(c, now_s);
      case Phase::sync:
        if (auto finished = step_sync(c, now_s)) return *finished;
        break;  // a timed or user wait began: its phase runs at once
      case Phase::timed:
        return step_timed(c, now_s);
      case Phase::heating:
        return step_heating(c, now_s);
      case Phase::user:
        return step_user(c, now_s);
    }
  }
}

bool SimFirmware::step_planner(Command& c, double now_s) {
  if (!planner_.empty() && planner_.size() + 1 >= static_cast<std::size_t>(opt_.planner_blocks))
    keepalive(c, now_s, planner_.front());  // up to when a slot frees
  if (c.letter == 'G' && (c.code == 2 || c.code == 3)) {
    if (!plan_arc(c, now_s)) return false;
  } else {
    if (planner_count(now_s) + 1 >= static_cast<std::size_t>(opt_.planner_blocks)) return false;
    move(c, now_s);
  }
  finish(c, now_s);
  return true;
}

std::optional<bool> SimFirmware::step_sync(Command& c, double now_s) {
  if (!planner_.empty()) keepalive(c, now_s, planner_.back());
  if (planner_count(now_s) > 0) return false;
  const SimParams p = SimParams::parse(args_of(c.cmd));
  if (c.letter == 'G' && (c.code == 4 || c.code == 28)) {
    double duration_s = 0;
    if (c.code == 4) {
      duration_s = p.has('S') ? p.get('S') : p.get('P') / 1000.0;
    } else {
      duration_s = 1.0 + (std::abs(x_) + std::abs(y_)) / 50.0 + std::abs(z_) / 8.0;
    }
    stats_.sim_motion_s += duration_s;
    start_wait(c, Phase::timed, now_s, opt_.time_scale, kBusyProcessing);
    c.deadline_s = now_s + duration_s * opt_.time_scale;
    return std::nullopt;
  }
  if (c.letter == 'M' && c.code == 400) {
    finish(c, now_s);
    return true;
  }
  wait_for_user(c, now_s, p);
  return std::nullopt;
}

void SimFirmware::wait_for_user(Command& c, double now_s, const SimParams& p) {
  // M0/M1/M600: wait for the user (M108, M876 S<n>), M0 S<s>/P<ms> with a timeout
  double timeout_s = kInf;
  if (c.code != 600) {
    if (p.has('S')) timeout_s = p.get('S');
    if (p.has('P')) timeout_s = p.get('P') / 1000.0;
    std::string_view text = args_of(c.cmd);
    if (!text.empty() && !p.has('S') && !p.has('P')) print("echo:" + std::string(text));
  }
  if (opt_.prompt_support) {
    print("//action:prompt_end");
    print(c.code == 600 ? "//action:prompt_begin Nozzle Parked"
          : c.code == 1 ? "//action:prompt_begin M1 Stop"
                        : "//action:prompt_begin M0 Stop");
    print("//action:prompt_button Continue");
    print("//action:prompt_show");
  }
  wait_for_user_ = true;
  start_wait(c, Phase::user, now_s, 1.0, kBusyPausedForUser);
  c.deadline_s = now_s + timeout_s;
}

bool SimFirmware::step_timed(Command& c, double now_s) {
  // Keepalives up to the end of the wait even when we look late (a loaded machine).
  keepalive(c, now_s, c.deadline_s);
  if (now_s < c.deadline_s) return false;
  if (c.code == 28) {
    const SimParams p = SimParams::parse(args_of(c.cmd));
    const bool all = !p.seen('X') && !p.seen('Y') && !p.seen('Z');
    if (all || p.seen('X')) x_ = 0;
    if (all || p.seen('Y')) y_ = 0;
    if (all || p.seen('Z')) z_ = 0;
    steppers_on_ = true;
    timers_.note_motion(now_s, false);
  } else {
    timers_.note_dwell(now_s);
  }
  finish(c, now_s);
  return true;
}

bool SimFirmware::step_heating(Command& c, double now_s) {
  const SimHeater& h = c.heater == 0 ? hotend_ : bed_;
  // Done when the curve is within the window (analytically, so a late look at the clock neither
  // loses nor adds reports or keepalives).
  const double done_s = c.wait_cooling ? h.time_within_s(opt_.temp_window_c)
                                       : h.time_reaching_s(h.target_c() - opt_.temp_window_c);
  const double upto = std::min(now_s, done_s);
  heater_reports(c, upto);
  keepalive(c, now_s, done_s);
  if (now_s < done_s && wait_for_heatup_) return false;
  wait_for_heatup_ = false;
  timers_.note_motion(now_s, false);  // Marlin's heat waits keep the steppers' timers reset
  finish(c, now_s);
  return true;
}

bool SimFirmware::step_user(Command& c, double now_s) {
  if (wait_for_user_ && now_s < c.deadline_s) {
    keepalive(c, now_s);
    return false;
  }
  wait_for_user_ = false;
  if (opt_.prompt_support) print("//action:prompt_end");
  finish(c, now_s);
  return true;
}

}  // namespace zipfab::printer::sim

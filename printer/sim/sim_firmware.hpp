// SimFirmware: the Marlin-like firmware of the simulated printer, as a pure state machine (no I/O).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "printer/marlin_arc.hpp"
#include "printer/sim/sim_heater.hpp"
#include "printer/sim/sim_idle_timers.hpp"
#include "printer/sim/sim_options.hpp"
#include "printer/sim/sim_params.hpp"
#include "printer/sim/sim_trace.hpp"

namespace zipfab::printer::sim {

// Time is passed in by the caller as real seconds since the simulator started and must not
// decrease. The caller (SimPrinter) moves bytes between the wire and this object:
//   receive(bytes, t)  bytes arriving at the UART at time t (the RX interrupt: they go into the
//                      RX ring or are dropped when it is full; the emergency parser sees them)
//   run(t)             Marlin's loop()/idle() up to time t: reads lines from the RX ring into
//                      the command queue while it has room, executes commands, sends replies
//   take_output()      what the firmware printed since the last call
//   next_wakeup_s(t)   when run() has something to do without new input (infinity if nothing)
class SimFirmware {
 public:
  // What a command's handler did: the ok follows; a wait began; it replied itself.
  enum class Begun { done, waiting, answered };

  using EntrySink = std::function<void(const TraceEntry&)>;
  using EventSink = std::function<void(const TraceEvent&)>;

  SimFirmware(const SimOptions& options, EntrySink on_entry, EventSink on_event);

  void boot(double now_s);  // "start" and the banner
  void receive(std::string_view bytes, double now_s);
  void run(double now_s);
  double next_wakeup_s(double now_s) const;
  std::string take_output();

  std::size_t rx_free() const { return rx_capacity_ - rx_.size(); }
  bool disconnect_requested() const { return disconnect_; }
  bool halted() const { return halted_; }
  const SimStats& stats() const { return stats_; }

 private:
  enum class Phase { begin, sync, planner, timed, heating, user, finish };

  struct Command {
    std::string buffer;  // the line as stored by Marlin ("N12 G1 X5*71", comment already gone)
    std::optional<std::int64_t> line_number;
    std::string cmd;  // without N and checksum ("G1 X5")
    char letter = '?';
    int code = -1;
    Phase phase = Phase::begin;
    double wait_start_s = 0;    // real time the current wait began
    double wait_scale = 1;      // real s per simulated s of the current wait
    double deadline_s = 0;      // timed: real end; user: timeout (inf = none)
    double next_keepalive = 0;  // simulated s into the wait of the next "busy:" line
    double next_report = 0;     // simulated s into a heating wait of the next report
    int heater = 0;             // heating: 0 hotend, 1 bed
    bool wait_cooling = false;  // heating: M109/M190 R also waits while cooling
    const char* busy_text = "busy: processing";
    std::vector<ArcAxes> arc;  // G2/G3: the segments still to plan
    std::size_t arc_next = 0;  // the next of them
    bool arc_started = false;
  };

  // serial input
  void read_serial(double now_s);
  void poll_serial(double now_s);  // read_serial once per main loop (serial_poll_s)
  void handle_line(std::string line, double now_s);
  void maybe_corrupt(std::string& command, double now_s);
  std::optional<std::int64_t> check_numbered(const std::string& command, double now_s);
  bool line_faults(std::int64_t gcode_n, const std::string& command, double now_s,
                   bool& stall_after);
  static Command command_of(const std::string& command);
  void line_error(const char* message, double now_s);
  void emergency_parse(char c, double now_s);
  void early_command(const std::string& command, double now_s);

  // execution
  bool step_head(double now_s);  // true when the head command finished
  // step_head's phases; each is true when the command finished. step_sync is empty when it
  // began a timed or user wait (that phase runs next).
  bool step_planner(Command& c, double now_s);
  std::optional<bool> step_sync(Command& c, double now_s);
  void wait_for_user(Command& c, double now_s, const SimParams& p);  // M0/M1/M600
  bool step_timed(Command& c, double now_s);
  bool step_heating(Command& c, double now_s);
  bool step_user(Command& c, double now_s);
  bool begin(Command& c, double now_s);  // printer/sim/sim_commands.cpp

  // The commands (printer/sim/sim_commands.cpp), found by letter and number in one table.
  using Handler = Begun (SimFirmware::*)(Command&, const SimParams&, double now_s);
  static const std::map<std::pair<char, int>, Handler>& command_table();
  Begun unknown_command(Command& c);
  Begun accept(Command& c, const SimParams& p, double now_s);
  Begun g_move(Command& c, const SimParams& p, double now_s);
  Begun g_arc(Command& c, const SimParams& p, double now_s);
  Begun g_sync(Command& c, const SimParams& p, double now_s);
  Begun g_absolute(Command& c, const SimParams& p, double now_s);
  Begun g_relative(Command& c, const SimParams& p, double now_s);
  Begun g_set_position(Command& c, const SimParams& p, double now_s);
  Begun m_sync(Command& c, const SimParams& p, double now_s);
  Begun m_e_mode(Command& c, const SimParams& p, double now_s);
  Begun m_steppers_on(Command& c, const SimParams& p, double now_s);
  Begun m_steppers_off(Command& c, const SimParams& p, double now_s);
  Begun m_inactivity_shutdown(Command& c, const SimParams& p, double now_s);
  Begun m_idle_timeout(Command& c, const SimParams& p, double now_s);
  Begun m_quickstop(Command& c, const SimParams& p, double now_s);
  Begun m_set_temperature(Command& c, const SimParams& p, double now_s);
  Begun m_wait_temperature(Command& c, const SimParams& p, double now_s);
  Begun m_report_temperatures(Command& c, const SimParams& p, double now_s);
  Begun m_autoreport(Command& c, const SimParams& p, double now_s);
  Begun m_fan(Command& c, const SimParams& p, double now_s);
  Begun m_break_wait(Command& c, const SimParams& p, double now_s);
  Begun m_line_number(Command& c, const SimParams& p, double now_s);
  Begun m_kill(Command& c, const SimParams& p, double now_s);
  Begun m_position(Command& c, const SimParams& p, double now_s);
  Begun m_capabilities(Command& c, const SimParams& p, double now_s);
  Begun m_serial_print(Command& c, const SimParams& p, double now_s);
  Begun m_prompt_response(Command& c, const SimParams& p, double now_s);
  Begun m_sd_print(Command& c, const SimParams& p, double now_s);
  Begun m_restart(Command& c, const SimParams& p, double now_s);
  void finish(Command& c, double now_s, bool send_ok = true);
  void start_wait(Command& c, Phase phase, double now_s, double scale, const char* busy);
  void keepalive(Command& c, double now_s, double end_s = std::numeric_limits<double>::infinity());
  void heater_reports(Command& c, double now_s);
  void ok_to_send(const Command& c, double now_s);
  void move(const Command& c, double now_s);
  bool plan_arc(Command& c, double now_s);  // true when every segment is planned
  void plan_move(double x, double y, double z, double e, double now_s);
  void kill(double now_s);
  void reset(double now_s);
  void quickstop();
  void autoreport(double now_s);
  void idle_timers(double now_s);
  bool extended_command(Command& c, double now_s);  // Klipper-style SET_... commands

  // helpers
  void print(std::string_view line);  // appends line + "\n"
  std::string heater_states(double now_s) const;
  std::size_t planner_count(double now_s);
  int planner_free(double now_s);
  double uniform();
  void event(const char* name, std::optional<std::int64_t> line, std::int64_t count, double now_s);
  void trace(const Command& c, double now_s);
  void banner();

  SimOptions opt_;
  EntrySink on_entry_;
  EventSink on_event_;
  std::mt19937_64 rng_;
  std::mt19937_64 loop_rng_;  // the main loop's duration: apart from rng_, so faults stay put
  double next_serial_s_ = 0;
  std::string out_;
  double last_run_s_ = 0;

  // UART RX ring: RX_BUFFER_SIZE bytes hold RX_BUFFER_SIZE - 1 (one slot tells full from empty)
  std::size_t rx_capacity_;
  std::deque<char> rx_;
  bool dropping_ = false;   // inside a burst of dropped bytes
  std::int64_t burst_ = 0;  // bytes dropped in the current burst

  // line assembly (process_stream_char)
  std::string line_;
  bool skip_to_eol_ = false;
  std::int64_t last_n_ = 0;

  // emergency parser: the current incoming line as seen by the RX interrupt
  std::string ep_line_;

  std::deque<Command> queue_;
  std::deque<double> planner_;  // real end time of each planned move
  double last_move_end_s_ = 0;  // of the last move planned (0: none yet)

  // machine state
  double x_ = 0, y_ = 0, z_ = 0, e_ = 0, e_total_ = 0;
  double feed_mm_min_ = 1500;
  bool relative_ = false, relative_e_ = false;
  int fan_ = 0;
  bool steppers_on_ = false;
  SimHeater hotend_, bed_;
  SimIdleTimers timers_;
  std::string last_command_;  // what M85's kill message names
  double autoreport_s_ = 0, next_autoreport_s_ = 0;
  bool wait_for_user_ = false, wait_for_heatup_ = false;

  // faults
  bool halted_ = false;
  bool disconnect_ = false;
  bool runaway_done_ = false;
  bool reset_done_ = false, disconnect_done_ = false, stall_done_ = false, stray_done_ = false;
  std::optional<double> stall_until_s_;

  std::int64_t executed_ = 0;
  SimStats stats_;
};

}  // namespace zipfab::printer::sim

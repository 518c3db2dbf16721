// SimPrinter: a Marlin-like firmware on a pseudo terminal, with fault injection and a trace.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "printer/sim/sim_options.hpp"
#include "printer/sim/sim_trace.hpp"

namespace zipfab::printer::sim {

class SimFirmware;

// Owns the pty (master end) and runs the firmware single-threaded on poll().
//
//   SimPrinter sim(options);      // opens the pty now: slave_path() is valid at once
//   sim.start();                  // runs on its own thread (tests) ... or sim.run() (executable)
//   ... a host opens sim.slave_path() (or options.link_path) and talks to it ...
//   sim.stop();                   // or the destructor; writes the stats line to the trace
//
// The simulator keeps running across host opens and closes (like a USB printer that stays
// powered), until stop(), a disconnect fault, or the master end failing.
class SimPrinter {
 public:
  explicit SimPrinter(SimOptions options);  // throws std::runtime_error if openpty fails
  ~SimPrinter();
  SimPrinter(const SimPrinter&) = delete;
  SimPrinter& operator=(const SimPrinter&) = delete;

  // "/dev/pts/N"; with options.link_path set, the symlink points there.
  const std::string& slave_path() const;

  void run();    // blocks until stop() (from another thread or a signal handler) or disconnect
  void start();  // run() on a new thread
  void stop();   // async-signal-safe request; with start(), also joins the thread
  bool running() const;

  // Thread-safe snapshots, also valid after stop().
  SimStats stats() const;
  std::vector<TraceEntry> executed() const;
  std::vector<TraceEvent> events() const;

  // The steady_clock instant the event loop took as t = 0 (TraceEntry::t_s, TraceEvent::t_s
  // count from it), so a caller can set its own clock readings against the trace; a
  // default-constructed time_point until run() has begun.
  std::chrono::steady_clock::time_point started_at() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace zipfab::printer::sim

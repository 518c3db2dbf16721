// Bench: the simulated firmware with a hand-driven clock, for tests of its exact behaviour.
#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "printer/line_protocol.hpp"
#include "printer/sim/sim_firmware.hpp"

namespace zipfab::printer::sim {

inline std::string framed(std::int64_t n, const std::string& cmd) {
  return LineProtocol::frame(n, cmd) + "\n";
}

// A firmware with a hand-driven clock. Every reply is collected as a line.
class Bench {
 public:
  explicit Bench(SimOptions o = {}) : opt_(o) {
    fw_ = std::make_unique<SimFirmware>(
        opt_, [this](const TraceEntry& e) { entries.push_back(e); },
        [this](const TraceEvent& e) { events.push_back(e); });
    fw_->boot(0);
    banner = take();
  }

  // Bytes arrive now; the firmware runs; the replies are returned.
  std::vector<std::string> send(const std::string& bytes) {
    fw_->receive(bytes, t);
    fw_->run(t);
    return take();
  }

  // Lets time pass, waking the firmware whenever it asks to be woken.
  std::vector<std::string> advance_to(double t_end) {
    for (int guard = 0; guard < 1000000; ++guard) {
      const double next = fw_->next_wakeup_s(t);
      if (next > t_end) break;
      const bool stuck = next <= t;
      t = std::max(t, next);
      fw_->run(t);
      if (stuck && fw_->next_wakeup_s(t) <= t) break;
    }
    t = std::max(t, t_end);
    fw_->run(t);
    return take();
  }

  std::vector<std::string> take() {
    std::vector<std::string> lines;
    const std::string out = fw_->take_output();
    std::size_t start = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (out[i] == '\n') {
        lines.push_back(out.substr(start, i - start));
        start = i + 1;
      }
    }
    return lines;
  }

  SimFirmware& fw() { return *fw_; }
  const SimStats& stats() const { return fw_->stats(); }

  double t = 0;
  std::vector<std::string> banner;
  std::vector<TraceEntry> entries;
  std::vector<TraceEvent> events;

 private:
  SimOptions opt_;
  std::unique_ptr<SimFirmware> fw_;
};

}  // namespace zipfab::printer::sim

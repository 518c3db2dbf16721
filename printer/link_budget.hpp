// LinkBudget: the line rate each layer of a print needs (commands per second of its estimated
// time) against what a serial link carries in the ping-pong window, the one every printer has
// and the one zipfab falls back to on a noisy line (docs/protocol.md, section 6).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace zipfab::printer {

// What one layer of the G-code costs the link, counted by the writer.
struct LayerLoad {
  int index = 0;
  std::size_t commands = 0;  // lines sent to the printer (no comments, no host lines)
  std::size_t bytes = 0;     // of those lines, newlines included, before numbering
  double time_s = 0;         // estimated print time of the layer
};

class LinkBudget {
 public:
  // Each line as the streamer sends it: "N<n> " and "*<checksum>" around it, and "ok\n" back.
  static constexpr double numbering_bytes = 11;
  static constexpr double reply_bytes = 3;

  struct Layer {
    int index = 0;
    double lines_per_s = 0;
    double ping_pong_lines_s = 0;  // what the link carries for lines of this layer's length
    double share() const { return ping_pong_lines_s > 0 ? lines_per_s / ping_pong_lines_s : 0; }
  };

  LinkBudget(const std::vector<LayerLoad>& loads, double baud, double reply_latency_ms);

  // Lines per second one at a time: each line and its ok cross the wire (10 bits a byte), then
  // the printer takes reply_latency_ms to answer. bench/stream measured 256 lines/s at 115200
  // baud without latency and 118 with 4 ms, for 30-byte lines; this gives 268 and 129.
  static double ping_pong_lines_s(double baud, double line_bytes, double reply_latency_ms);

  const std::vector<Layer>& layers() const { return layers_; }
  // The layer that needs the largest share of the link; nullopt for a print without layers.
  std::optional<Layer> busiest() const;
  double baud() const { return baud_; }
  double reply_latency_ms() const { return reply_latency_ms_; }

  // {baud, reply_latency_ms, busiest_layer, lines_per_s, ping_pong_lines_s, share}
  nlohmann::json to_json() const;
  // One line for the slice summary ("" without layers).
  std::string summary_line() const;
  // "" unless a layer needs more than the link carries one line at a time.
  std::string warning() const;
  bool over_capacity() const;

 private:
  double baud_, reply_latency_ms_;
  std::vector<Layer> layers_;
};

}  // namespace zipfab::printer

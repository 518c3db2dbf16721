#include "printer/link_budget.hpp"

#include <fmt/format.h>

#include <cmath>

namespace zipfab::printer {

namespace {

double rounded(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

// A layer shorter than this (a Z move and nothing else) says nothing about the link.
constexpr double min_layer_time_s = 0.01;

}  // namespace

double LinkBudget::ping_pong_lines_s(double baud, double line_bytes, double reply_latency_ms) {
  const double wire_s = (line_bytes + numbering_bytes + reply_bytes) * 10 / baud;
  return 1 / (wire_s + reply_latency_ms / 1000);
}

LinkBudget::LinkBudget(const std::vector<LayerLoad>& loads, double baud, double reply_latency_ms)
    : baud_(baud), reply_latency_ms_(reply_latency_ms) {
  for (const auto& load : loads) {
    if (load.commands == 0 || load.time_s < min_layer_time_s) continue;
    const double line_bytes = static_cast<double>(load.bytes) / static_cast<double>(load.commands);
    layers_.push_back({load.index, static_cast<double>(load.commands) / load.time_s,
                       ping_pong_lines_s(baud, line_bytes, reply_latency_ms)});
  }
}

std::optional<LinkBudget::Layer> LinkBudget::busiest() const {
  std::optional<Layer> out;
  for (const auto& layer : layers_)
    if (!out || layer.share() > out->share()) out = layer;
  return out;
}

bool LinkBudget::over_capacity() const {
  const auto top = busiest();
  return top && top->share() > 1;
}

nlohmann::json LinkBudget::to_json() const {
  nlohmann::json out = {{"baud", baud_}, {"reply_latency_ms", reply_latency_ms_}};
  const auto top = busiest();
  out["busiest_layer"] = top ? nlohmann::json(top->index) : nlohmann::json(nullptr);
  out["lines_per_s"] = top ? rounded(top->lines_per_s, 1) : 0.0;
  out["ping_pong_lines_s"] = top ? rounded(top->ping_pong_lines_s, 1) : 0.0;
  out["share"] = top ? rounded(top->share(), 3) : 0.0;
  return out;
}

std::string LinkBudget::summary_line() const {
  const auto top = busiest();
  if (!top) return "";
  return fmt::format(
      "  link: the busiest layer, {}, needs {:.0f} lines/s: {:.0f} % of what {:g} baud carries "
      "one line at a time ({:.0f} lines/s with {:g} ms replies)\n",
      top->index, top->lines_per_s, 100 * top->share(), baud_, top->ping_pong_lines_s,
      reply_latency_ms_);
}

std::string LinkBudget::warning() const {
  std::size_t over = 0;
  for (const auto& layer : layers_) over += layer.share() > 1 ? 1 : 0;
  const auto top = busiest();
  if (over == 0 || !top) return "";
  return fmt::format(
      "warning: {} layer(s) need more lines a second than {:g} baud carries one line at a time "
      "(layer {}: {:.0f} of {:.0f} lines/s); the planner will run empty there and the head "
      "slow down unless the printer takes the credit window (ADVANCED_OK). Raise "
      "path_resolution_mm or path_deviation_mm, or lower the speeds.\n",
      over, baud_, top->index, top->lines_per_s, top->ping_pong_lines_s);
}

}  // namespace zipfab::printer

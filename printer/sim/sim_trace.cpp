#include "printer/sim/sim_trace.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace zipfab::printer::sim {

namespace {

using json = nlohmann::ordered_json;

// Five decimals: enough for 0.01 mm moves and 1e-5 mm of E, and short (0.3, not
// 0.30000000000000004).
double r5(double v) {
  const double r = std::round(v * 1e5) / 1e5;
  return r == 0 ? 0.0 : r;  // no "-0"
}

template <typename T>
json optional_json(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

template <typename T>
std::optional<T> optional_from(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return it->get<T>();
}

}  // namespace

std::string trace_line(const TraceEntry& e) {
  json j;
  j["type"] = "cmd";
  j["i"] = e.index;
  j["n"] = optional_json(e.line_number);
  j["cmd"] = e.command;
  j["x"] = r5(e.x);
  j["y"] = r5(e.y);
  j["z"] = r5(e.z);
  j["e"] = r5(e.e);
  j["e_total"] = r5(e.e_total);
  j["f"] = r5(e.feed_mm_min);
  j["t_c"] = std::round(e.hotend_c * 100) / 100;
  j["t_target_c"] = e.hotend_target_c;
  j["b_c"] = std::round(e.bed_c * 100) / 100;
  j["b_target_c"] = e.bed_target_c;
  j["fan"] = e.fan;
  j["rel_e"] = e.relative_e;
  j["t_s"] = std::round(e.t_s * 1e4) / 1e4;
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string trace_line(const TraceEvent& e) {
  json j;
  j["type"] = "event";
  j["event"] = e.event;
  j["line"] = optional_json(e.line);
  j["count"] = e.count;
  j["t_s"] = std::round(e.t_s * 1e4) / 1e4;
  return j.dump();
}

std::string trace_line(const SimStats& s) {
  json j;
  j["type"] = "stats";
  j["lines_received"] = s.lines_received;
  j["lines_executed"] = s.lines_executed;
  j["bytes_received"] = s.bytes_received;
  j["rx_overflow_bytes"] = s.rx_overflow_bytes;
  j["rx_overflows"] = s.rx_overflows;
  j["checksum_errors"] = s.checksum_errors;
  j["line_number_errors"] = s.line_number_errors;
  j["other_line_errors"] = s.other_line_errors;
  j["resends_requested"] = s.resends_requested;
  j["corrupted_lines"] = s.corrupted_lines;
  j["dropped_oks"] = s.dropped_oks;
  j["oks_sent"] = s.oks_sent;
  j["flushed_bytes"] = s.flushed_bytes;
  j["resets"] = s.resets;
  j["unnumbered_lines"] = s.unnumbered_lines;
  j["keepalives_sent"] = s.keepalives_sent;
  j["sim_motion_s"] = std::round(s.sim_motion_s * 1e3) / 1e3;
  j["planner_gap_s"] = std::round(s.planner_gap_s * 1e3) / 1e3;
  j["planner_gaps"] = s.planner_gaps;
  j["arcs"] = s.arcs;
  j["arc_segments"] = s.arc_segments;
  j["halted"] = s.halted;
  j["disconnected"] = s.disconnected;
  return j.dump();
}

SimTrace SimTrace::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open trace file " + path);
  SimTrace trace;
  std::string text;
  std::size_t line_no = 0;
  while (std::getline(in, text)) {
    ++line_no;
    if (text.empty()) continue;
    json j;
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": not JSON: " + e.what());
    }
    const std::string type = j.value("type", "");
    if (type == "cmd") {
      TraceEntry e;
      e.index = j.value("i", std::int64_t{0});
      e.line_number = optional_from<std::int64_t>(j, "n");
      e.command = j.value("cmd", "");
      e.x = j.value("x", 0.0);
      e.y = j.value("y", 0.0);
      e.z = j.value("z", 0.0);
      e.e = j.value("e", 0.0);
      e.e_total = j.value("e_total", 0.0);
      e.feed_mm_min = j.value("f", 0.0);
      e.hotend_c = j.value("t_c", 0.0);
      e.hotend_target_c = j.value("t_target_c", 0.0);
      e.bed_c = j.value("b_c", 0.0);
      e.bed_target_c = j.value("b_target_c", 0.0);
      e.fan = j.value("fan", 0);
      e.relative_e = j.value("rel_e", false);
      e.t_s = j.value("t_s", 0.0);
      trace.commands.push_back(std::move(e));
    } else if (type == "event") {
      TraceEvent e;
      e.event = j.value("event", "");
      e.line = optional_from<std::int64_t>(j, "line");
      e.count = j.value("count", std::int64_t{0});
      e.t_s = j.value("t_s", 0.0);
      trace.events.push_back(std::move(e));
    } else if (type == "stats") {
      SimStats s;
      s.lines_received = j.value("lines_received", std::int64_t{0});
      s.lines_executed = j.value("lines_executed", std::int64_t{0});
      s.bytes_received = j.value("bytes_received", std::int64_t{0});
      s.rx_overflow_bytes = j.value("rx_overflow_bytes", std::int64_t{0});
      s.rx_overflows = j.value("rx_overflows", std::int64_t{0});
      s.checksum_errors = j.value("checksum_errors", std::int64_t{0});
      s.line_number_errors = j.value("line_number_errors", std::int64_t{0});
      s.other_line_errors = j.value("other_line_errors", std::int64_t{0});
      s.resends_requested = j.value("resends_requested", std::int64_t{0});
      s.corrupted_lines = j.value("corrupted_lines", std::int64_t{0});
      s.dropped_oks = j.value("dropped_oks", std::int64_t{0});
      s.oks_sent = j.value("oks_sent", std::int64_t{0});
      s.flushed_bytes = j.value("flushed_bytes", std::int64_t{0});
      s.resets = j.value("resets", std::int64_t{0});
      s.unnumbered_lines = j.value("unnumbered_lines", std::int64_t{0});
      s.keepalives_sent = j.value("keepalives_sent", std::int64_t{0});
      s.sim_motion_s = j.value("sim_motion_s", 0.0);
      s.planner_gap_s = j.value("planner_gap_s", 0.0);
      s.planner_gaps = j.value("planner_gaps", std::int64_t{0});
      s.arcs = j.value("arcs", std::int64_t{0});
      s.arc_segments = j.value("arc_segments", std::int64_t{0});
      s.halted = j.value("halted", false);
      s.disconnected = j.value("disconnected", false);
      trace.stats = s;
    } else {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": unknown record type");
    }
  }
  return trace;
}

}  // namespace zipfab::printer::sim

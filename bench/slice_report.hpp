// bench/slice's results and report: what each tool did on each part (time, memory, filament,
// G-code lines), the tables it prints, the goals of issues 2 and 17 and their JSON.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bench/bench_process.hpp"
#include "bench/gcode_figures.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::bench {

struct Part {
  std::string name;
  std::string label;
  geometry::TriangleMesh mesh;
  std::filesystem::path stl;
};

struct Tool {
  std::string key;    // zipfab, prusaslicer, curaengine
  std::string label;  // as printed
};

struct Filament {
  std::optional<double> reported_mm;  // what the tool itself says
  std::string source;                 // where reported_mm came from
  std::optional<double> gcode_net_mm;
  std::optional<double> repair_s;  // zipfab: its manifest's mesh_repair.seconds
  std::optional<GcodeFigures> gcode;
};

struct Measurement {
  std::string status = "not run";  // "ok" or why not
  std::string detail;              // the failing tool's last stderr line
  std::vector<ProcessResult> runs;
  double wall_s = 0, peak_mib = 0, cpu_s = 0;  // medians over the runs
  Filament filament;
  std::vector<std::string> argv;
  bool ok() const { return status == "ok"; }
};

inline double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto mid = values.size() / 2;
  return values.size() % 2 ? values[mid] : (values[mid - 1] + values[mid]) / 2;
}

struct Ratio {
  std::optional<double> time, memory;
};

inline Ratio ratio(const Measurement& zipfab, const Measurement& other) {
  Ratio r;
  if (!zipfab.ok() || !other.ok()) return r;
  if (other.wall_s > 0) r.time = zipfab.wall_s / other.wall_s;
  if (other.peak_mib > 0) r.memory = zipfab.peak_mib / other.peak_mib;
  return r;
}

inline std::string fmt_opt(const std::optional<double>& value, const char* spec) {
  return value ? fmt::format(fmt::runtime(spec), *value) : "—";
}

using Results = std::map<std::string, std::map<std::string, Measurement>>;  // part → tool →

inline const Measurement& result_of(const Results& results, const std::string& part,
                                    const std::string& tool) {
  static const Measurement absent{};
  const auto p = results.find(part);
  if (p == results.end()) return absent;
  const auto t = p->second.find(tool);
  return t == p->second.end() ? absent : t->second;
}

inline void print_time_table(const std::vector<Part>& parts, const Results& results, int runs) {
  auto cell = [](const Measurement& m) {
    if (m.ok()) return fmt::format("{:7.3f} s {:6.1f} MiB", m.wall_s, m.peak_mib);
    return fmt::format("{:>20}", m.status == "not run" ? "not run" : "failed");
  };
  std::cout << fmt::format("\nMedians of {} run(s): wall time / peak RSS of the whole process.\n\n",
                           runs);
  std::cout << fmt::format("{:<18} {:>9} | {:^20} | {:^20} | {:^20} | {:^14} | {:^14}\n", "part",
                           "triangles", "zipfab", "PrusaSlicer", "CuraEngine", "zipfab/Prusa",
                           "zipfab/Cura");
  std::cout << fmt::format(
      "{:<18} {:>9} | {:^20} | {:^20} | {:^20} | {:>6}  {:>6} | {:>6}  {:>6}\n", "", "", "", "", "",
      "time", "mem", "time", "mem");
  std::cout << std::string(131, '-') << "\n";
  for (const auto& part : parts) {
    const auto& z = result_of(results, part.name, "zipfab");
    const auto& p = result_of(results, part.name, "prusaslicer");
    const auto& c = result_of(results, part.name, "curaengine");
    const Ratio zp = ratio(z, p), zc = ratio(z, c);
    std::cout << fmt::format("{:<18} {:>9} | {} | {} | {} | {:>6}  {:>6} | {:>6}  {:>6}\n",
                             part.label, part.mesh.triangle_count(), cell(z), cell(p), cell(c),
                             fmt_opt(zp.time, "{:.2f}"), fmt_opt(zp.memory, "{:.2f}"),
                             fmt_opt(zc.time, "{:.2f}"), fmt_opt(zc.memory, "{:.2f}"));
  }
}

// CPU time is much less sensitive to other work on the machine than wall time.
inline void print_cpu_table(const std::vector<Part>& parts, const Results& results) {
  std::cout
      << "\nCPU time (user + sys, medians), less sensitive to machine load than wall time:\n\n";
  std::cout << fmt::format("{:<18} | {:>9} | {:>11} | {:>10} | {:>12} | {:>11}\n", "part", "zipfab",
                           "PrusaSlicer", "CuraEngine", "zipfab/Prusa", "zipfab/Cura");
  std::cout << std::string(87, '-') << "\n";
  for (const auto& part : parts) {
    const auto& z = result_of(results, part.name, "zipfab");
    const auto& p = result_of(results, part.name, "prusaslicer");
    const auto& c = result_of(results, part.name, "curaengine");
    auto cpu = [](const Measurement& m) {
      return m.ok() ? std::optional<double>(m.cpu_s) : std::nullopt;
    };
    auto over = [&](const Measurement& other) {
      return z.ok() && other.ok() && other.cpu_s > 0 ? std::optional<double>(z.cpu_s / other.cpu_s)
                                                     : std::nullopt;
    };
    std::cout << fmt::format("{:<18} | {:>9} | {:>11} | {:>10} | {:>12} | {:>11}\n", part.label,
                             fmt_opt(cpu(z), "{:.3f} s"), fmt_opt(cpu(p), "{:.3f} s"),
                             fmt_opt(cpu(c), "{:.3f} s"), fmt_opt(over(p), "{:.2f}"),
                             fmt_opt(over(c), "{:.2f}"));
  }
}

inline void print_filament_table(const std::vector<Part>& parts, const Results& results) {
  std::cout << "\nFilament each tool reports, mm (net E of its G-code in brackets):\n\n";
  std::cout << fmt::format("{:<18} | {:^23} | {:^23} | {:^23} | {:>9}\n", "part", "zipfab",
                           "PrusaSlicer", "CuraEngine", "spread");
  std::cout << std::string(108, '-') << "\n";
  for (const auto& part : parts) {
    std::string row = fmt::format("{:<18}", part.label);
    std::vector<double> figures;
    for (const char* key : {"zipfab", "prusaslicer", "curaengine"}) {
      const auto& m = result_of(results, part.name, key);
      if (m.ok() && m.filament.reported_mm) {
        figures.push_back(*m.filament.reported_mm);
        row += fmt::format(" | {:>10.1f} [{:>10}]", *m.filament.reported_mm,
                           fmt_opt(m.filament.gcode_net_mm, "{:.1f}"));
      } else {
        row += fmt::format(" | {:>23}", m.ok() ? "unknown" : "—");
      }
    }
    std::string spread = "—";
    if (figures.size() >= 2) {
      const auto [lo, hi] = std::minmax_element(figures.begin(), figures.end());
      spread = fmt::format("{:.1f} %", 100.0 * (*hi - *lo) / *lo);
    }
    std::cout << row << fmt::format(" | {:>9}\n", spread);
  }
}

// What each G-code costs the serial link (issue 17): every command is a line sent and
// acknowledged, and short extrusions are the ones a link cannot feed fast enough.
inline void print_lines_table(const std::vector<Part>& parts, const Results& results) {
  std::cout
      << "\nG-code lines: commands / extrusion moves (median length, moves under 0.2 mm):\n\n";
  std::cout << fmt::format("{:<18} | {:^29} | {:^29} | {:^29} | {:>11}\n", "part", "zipfab",
                           "PrusaSlicer", "CuraEngine", "zipfab/Cura");
  std::cout << std::string(130, '-') << "\n";
  for (const auto& part : parts) {
    std::string row = fmt::format("{:<18}", part.label);
    for (const char* key : {"zipfab", "prusaslicer", "curaengine"}) {
      const auto& m = result_of(results, part.name, key);
      if (m.ok() && m.filament.gcode) {
        const auto& g = *m.filament.gcode;
        row += fmt::format(" | {:>7} {:>7} ({:4.2f}, {:>5})", g.commands, g.extrusions,
                           g.median_extrusion_mm, g.short_extrusions);
      } else {
        row += fmt::format(" | {:>29}", "—");
      }
    }
    const auto& z = result_of(results, part.name, "zipfab").filament.gcode;
    const auto& c = result_of(results, part.name, "curaengine").filament.gcode;
    std::optional<double> over;
    if (z && c && c->extrusions > 0) over = double(z->extrusions) / double(c->extrusions);
    std::cout << row << fmt::format(" | {:>11}\n", fmt_opt(over, "{:.2f}"));
  }
}

// The repair is inside zipfab's run above; on its own (a sound mesh costs one topology pass,
// the noisy soup the weld and the rest):
inline void print_repair_table(const std::vector<Part>& parts, const Results& results) {
  std::cout << "\nzipfab's mesh repair, inside its slice (the manifest's mesh_repair.seconds):\n\n";
  for (const auto& part : parts) {
    const auto& z = result_of(results, part.name, "zipfab");
    if (!z.ok() || !z.filament.repair_s) continue;
    std::cout << fmt::format("{:<18} | {:>8.3f} s | {:>5.1f} % of zipfab's wall time\n", part.label,
                             *z.filament.repair_s, 100 * *z.filament.repair_s / z.wall_s);
  }
}

inline void print_failures(const std::vector<Part>& parts, const std::vector<Tool>& tools,
                           const Results& results) {
  bool any_failure = false;
  for (const auto& part : parts)
    for (const auto& tool : tools) {
      const auto& m = result_of(results, part.name, tool.key);
      if (m.ok()) continue;
      if (!any_failure) std::cout << "\nFailures:\n";
      any_failure = true;
      std::cout << fmt::format("  {} on {}: {}{}\n", tool.label, part.name, m.status,
                               m.detail.empty() ? "" : ": " + m.detail);
    }
}

struct Goal {
  std::string text;
  std::optional<bool> met;  // nullopt: a tool failed, cannot tell
  std::string detail;
};

template <class Passes, class Figure>
Goal judge(const std::vector<Part>& parts, const Results& results, const std::string& text,
           const std::string& other_key, Passes passes, Figure figure) {
  Goal goal{text, true, ""};
  std::vector<std::string> missed, unknown;
  for (const auto& part : parts) {
    const auto& z = result_of(results, part.name, "zipfab");
    const auto& o = result_of(results, part.name, other_key);
    if (!z.ok() || !o.ok()) {
      unknown.push_back(part.name);
      continue;
    }
    if (!passes(z, o)) missed.push_back(fmt::format("{} {}", part.name, figure(z, o)));
  }
  auto join = [](const std::vector<std::string>& items) {
    std::string out;
    for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
    return out;
  };
  if (!missed.empty()) {
    goal.met = false;
    goal.detail = "missed on: " + join(missed);
  } else if (!unknown.empty()) {
    goal.met = std::nullopt;
    goal.detail = "no figure for: " + join(unknown);
  }
  return goal;
}

inline std::vector<Goal> judge_goals(const std::vector<Part>& parts, const Results& results) {
  using M = const Measurement&;
  std::vector<Goal> goals;
  goals.push_back(judge(
      parts, results, "zipfab faster than CuraEngine on every part", "curaengine",
      [](M z, M o) { return z.wall_s < o.wall_s; },
      [](M z, M o) { return fmt::format("({:.3f} s vs {:.3f} s)", z.wall_s, o.wall_s); }));
  goals.push_back(judge(
      parts, results, "zipfab at most 1/3 of PrusaSlicer's time on every part", "prusaslicer",
      [](M z, M o) { return z.wall_s * 3 <= o.wall_s; },
      [](M z, M o) {
        return fmt::format("({:.3f} s vs {:.3f} s / 3 = {:.3f} s)", z.wall_s, o.wall_s,
                           o.wall_s / 3);
      }));
  goals.push_back(judge(
      parts, results, "zipfab peak memory no more than CuraEngine's on every part", "curaengine",
      [](M z, M o) { return z.peak_mib <= o.peak_mib; },
      [](M z, M o) { return fmt::format("({:.1f} MiB vs {:.1f} MiB)", z.peak_mib, o.peak_mib); }));
  auto extrusions = [](M m) { return m.filament.gcode ? m.filament.gcode->extrusions : 0; };
  goals.push_back(judge(
      parts, results, "zipfab writes no more extrusion moves than CuraEngine on every part",
      "curaengine", [&](M z, M o) { return extrusions(z) <= extrusions(o); },
      [&](M z, M o) { return fmt::format("({} vs {})", extrusions(z), extrusions(o)); }));
  return goals;
}

inline void print_goals(const std::vector<Goal>& goals) {
  std::cout << "\nGoals (issues 2 and 17):\n";
  for (const auto& goal : goals) {
    const std::string verdict = !goal.met ? "unknown" : *goal.met ? "met" : "NOT MET";
    std::cout << fmt::format("  [{:^7}] {}{}\n", verdict, goal.text,
                             goal.detail.empty() ? "" : " — " + goal.detail);
  }
}

inline nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

inline nlohmann::json tool_json(const Measurement& m, double timeout_s) {
  nlohmann::json t;
  t["status"] = m.status;
  if (!m.detail.empty()) t["detail"] = m.detail;
  t["command"] = m.argv;
  for (const auto& r : m.runs)
    t["runs"].push_back({{"wall_s", r.wall_s},
                         {"peak_rss_mib", r.peak_rss_mib},
                         {"cpu_s", r.user_s + r.sys_s},
                         {"status", r.describe(timeout_s)}});
  if (!m.ok()) return t;
  t["median_wall_s"] = m.wall_s;
  t["median_peak_rss_mib"] = m.peak_mib;
  t["median_cpu_s"] = m.cpu_s;
  t["filament_mm"] = optional_json(m.filament.reported_mm);
  t["filament_source"] = m.filament.source;
  t["gcode_net_e_mm"] = optional_json(m.filament.gcode_net_mm);
  if (const auto& g = m.filament.gcode)
    t["gcode"] = {{"commands", g->commands},
                  {"extrusions", g->extrusions},
                  {"arcs", g->arcs},
                  {"extrusions_under_0_2_mm", g->short_extrusions},
                  {"median_extrusion_mm", g->median_extrusion_mm}};
  return t;
}

}  // namespace zipfab::bench

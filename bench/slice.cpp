// bench/slice: slices the same three STLs with zipfab, PrusaSlicer and CuraEngine at matched
// settings (../shared/anchors) and prints wall time, peak memory, their ratios and the goals of
// issue 2. A program run by hand, never a test: the figures depend on the machine's load.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_process.hpp"
#include "bench/gcode_figures.hpp"
#include "bench/slice_parts.hpp"
#include "bench/slice_report.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_reader.hpp"
#include "geometry/mesh_repair.hpp"
#include "geometry/stl_writer.hpp"
#include "geometry/triangle_mesh.hpp"

namespace fs = std::filesystem;
using namespace zipfab::bench;
using zipfab::bench::make_arc;
using zipfab::bench::make_box;
using zipfab::bench::make_noisy_plate;
using zipfab::bench::make_plate;
using zipfab::bench::ProcessResult;
using zipfab::bench::ProcessRun;
using zipfab::geometry::TriangleMesh;
using zipfab::geometry::Vec3;

namespace {

constexpr double filament_diameter = 1.75;  // anchors: 1.75 mm PLA

// --- options ---------------------------------------------------------------------------------

struct Options {
  fs::path work = "/tmp/zipfab-bench-slice";
  fs::path anchors = fs::path(ZIPFAB_SOURCE_DIR) / ".." / "shared" / "anchors";
  fs::path zipfab = fs::path(ZIPFAB_BINARY_DIR) / "tools" / "zipfab";
  std::string prusa = "prusa-slicer";
  std::string cura = "CuraEngine";
  int runs = 3;
  double timeout_s = 600;
  std::optional<fs::path> json;
  std::vector<std::string> parts;  // empty: all
  std::vector<std::string> tools;  // empty: all
  std::vector<fs::path> files;     // --files: real meshes, sliced instead of the generated parts
  std::vector<std::string> zipfab_settings;  // --zipfab-set KEY=VALUE: also passed to zipfab
};

const char* usage_text =
    "usage: slice [--work DIR] [--runs N] [--anchors DIR] [--json FILE] [--zipfab PATH]\n"
    "             [--prusa PATH] [--cura PATH] [--timeout S] [--parts box,arc,plate,noisy]\n"
    "             [--tools zipfab,prusaslicer,curaengine] [--files A.stl,B.3mf,...] [--shapes]\n"
    "             [--zipfab-set KEY=VALUE ...] (e.g. arc_fitting=true)\n"
    "Slices a 20x10x3 mm box, 12 blocks on an arc and a 200k-triangle wavy plate (or the files of\n"
    "--files, or with --shapes PrusaSlicer's own shapes, /usr/share/PrusaSlicer/shapes/*.stl)\n"
    "with zipfab, PrusaSlicer and CuraEngine at the matched anchor settings; prints medians of N\n"
    "runs of wall and CPU time and peak RSS, their ratios, the filament each reports, the G-code\n"
    "lines each writes, and the goals of issues 2 and 17.\n";

const fs::path prusaslicer_shapes = "/usr/share/PrusaSlicer/shapes";

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// Returns nullopt after printing the problem (exit code 2).
std::optional<Options> parse_options(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << usage_text;
      std::exit(0);
    }
    if (arg == "--shapes") {
      std::error_code error;
      std::vector<fs::path> shapes;
      for (const auto& entry : fs::directory_iterator(prusaslicer_shapes, error))
        if (entry.path().extension() == ".stl") shapes.push_back(entry.path());
      if (shapes.empty()) {
        std::cerr << "slice: --shapes: no STL in " << prusaslicer_shapes.string()
                  << " (the prusa-slicer package installs them)\n";
        return std::nullopt;
      }
      std::sort(shapes.begin(), shapes.end());
      options.files.insert(options.files.end(), shapes.begin(), shapes.end());
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << "slice: " << arg << ": unknown option or missing value\n" << usage_text;
      return std::nullopt;
    }
    const std::string value = argv[++i];
    try {
      if (arg == "--work")
        options.work = value;
      else if (arg == "--anchors")
        options.anchors = value;
      else if (arg == "--json")
        options.json = value;
      else if (arg == "--zipfab")
        options.zipfab = value;
      else if (arg == "--prusa")
        options.prusa = value;
      else if (arg == "--cura")
        options.cura = value;
      else if (arg == "--runs")
        options.runs = std::stoi(value);
      else if (arg == "--timeout")
        options.timeout_s = std::stod(value);
      else if (arg == "--parts")
        options.parts = split_commas(value);
      else if (arg == "--tools")
        options.tools = split_commas(value);
      else if (arg == "--zipfab-set")
        options.zipfab_settings.push_back(value);
      else if (arg == "--files")
        for (const auto& file : split_commas(value)) options.files.emplace_back(file);
      else {
        std::cerr << "slice: unknown option " << arg << "\n" << usage_text;
        return std::nullopt;
      }
    } catch (const std::exception&) {
      std::cerr << "slice: " << arg << ": not a number: " << value << "\n";
      return std::nullopt;
    }
  }
  if (options.runs < 1) {
    std::cerr << "slice: --runs must be at least 1\n";
    return std::nullopt;
  }
  return options;
}

// --- the tools -------------------------------------------------------------------------------

const std::vector<Tool> all_tools = {
    {"zipfab", "zipfab"}, {"prusaslicer", "PrusaSlicer"}, {"curaengine", "CuraEngine"}};

// zipfab's settings matched to the anchors (../shared/anchors/README.md).
const std::vector<std::string> zipfab_anchor_settings = {
    "layer_height=0.3",
    "first_layer_height=0.3",
    "line_width=0.4",
    "wall_count=2",
    "top_layers=3",
    "bottom_layers=3",
    "infill_density=20",
    "infill_angle_deg=45",
    "first_layer_speed_mm_s=25",
    "outer_wall_speed_mm_s=50",
    "inner_wall_speed_mm_s=50",
    "skin_speed_mm_s=50",
    "infill_speed_mm_s=50",
    "travel_speed_mm_s=150",
    "retract_length=1",
    "retract_speed_mm_s=35",
    "relative_e=false",
    "hotend_temperature_c=210",
    "first_layer_hotend_temperature_c=210",
    "bed_temperature_c=60",
    "first_layer_bed_temperature_c=60",
};

struct Invocation {
  std::vector<std::string> argv;
  fs::path gcode;     // where the G-code is expected
  fs::path manifest;  // zipfab only
};

Invocation invocation(const Tool& tool, const Part& part, const Options& options,
                      const fs::path& out_dir) {
  Invocation call;
  if (tool.key == "zipfab") {
    call.argv = {options.zipfab.string(),
                 "slice",
                 part.stl.string(),
                 "--printer",
                 "generic-marlin",
                 "--material",
                 "pla"};
    for (const auto& setting : zipfab_anchor_settings) {
      call.argv.push_back("--set");
      call.argv.push_back(setting);
    }
    for (const auto& setting : options.zipfab_settings) {
      call.argv.push_back("--set");
      call.argv.push_back(setting);
    }
    call.argv.push_back("-o");
    call.argv.push_back(out_dir.string());
    call.gcode = out_dir / (part.stl.stem().string() + ".gcode");
    call.manifest = out_dir / (part.stl.stem().string() + ".manifest.json");
  } else if (tool.key == "prusaslicer") {
    call.gcode = out_dir / (part.name + ".gcode");
    call.argv = {options.prusa,
                 "--datadir",
                 (options.work / "prusa-datadir").string(),
                 "--load",
                 (options.anchors / "prusa_anchor.ini").string(),
                 "--export-gcode",
                 "-o",
                 call.gcode.string(),
                 part.stl.string()};
  } else {
    call.gcode = out_dir / (part.name + ".gcode");
    call.argv = {options.cura,
                 "slice",
                 "-v",
                 "-j",
                 (options.anchors / "cura_anchor.resolved.def.json").string(),
                 "-l",
                 part.stl.string(),
                 "-o",
                 call.gcode.string()};
  }
  return call;
}

// --- reading what the tools did --------------------------------------------------------------

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Filament read_filament(const Tool& tool, const Invocation& call, const fs::path& stderr_path) {
  Filament filament;
  filament.gcode = GcodeFigures::read(call.gcode);
  if (filament.gcode) filament.gcode_net_mm = filament.gcode->net_e_mm;
  try {
    if (tool.key == "zipfab") {
      const auto manifest = nlohmann::json::parse(read_text(call.manifest));
      if (manifest.contains("filament_mm")) {
        filament.reported_mm = manifest.at("filament_mm").get<double>();
        filament.source = "manifest filament_mm";
      }
      if (manifest.contains("mesh_repair"))
        filament.repair_s = manifest.at("mesh_repair").value("seconds", 0.0);
    } else if (tool.key == "prusaslicer") {
      const std::string text = read_text(call.gcode);
      const std::string key = "; filament used [mm] =";
      if (const auto at = text.rfind(key); at != std::string::npos) {
        filament.reported_mm = std::strtod(text.c_str() + at + key.size(), nullptr);
        filament.source = "G-code '; filament used [mm]'";
      }
    } else {
      // The header says "Filament used: 0m" (a placeholder); the real volume is on stderr.
      const std::string text = read_text(stderr_path);
      const std::string key = "Filament (mm^3):";
      if (const auto at = text.rfind(key); at != std::string::npos) {
        const double volume = std::strtod(text.c_str() + at + key.size(), nullptr);
        const double area = std::numbers::pi * filament_diameter * filament_diameter / 4;
        filament.reported_mm = volume / area;
        filament.source = "stderr 'Filament (mm^3)' / filament area";
      }
    }
  } catch (const std::exception&) {
    // An unreadable manifest leaves reported_mm empty: the G-code figure still stands.
  }
  if (!filament.reported_mm && filament.gcode_net_mm) {
    filament.reported_mm = filament.gcode_net_mm;
    filament.source = "net E of the G-code";
  }
  return filament;
}

std::string last_line(const fs::path& path) {
  std::ifstream in(path);
  std::string last;
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  if (last.size() > 160) last = last.substr(0, 157) + "...";
  return last;
}

// --- measuring -------------------------------------------------------------------------------

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = 0;
  in >> one;
  return one;
}

bool wanted(const std::vector<std::string>& list, const std::string& name) {
  return list.empty() || std::find(list.begin(), list.end(), name) != list.end();
}

// The generated parts (written as STL into the work dir) or the files of --files; nullopt after
// printing why not.
std::optional<std::vector<Part>> make_parts(const Options& options) {
  std::vector<Part> parts;
  const bool generated = options.files.empty();
  if (generated && wanted(options.parts, "box"))
    parts.push_back({"box", "box 20×10×3", make_box(), {}});
  if (generated && wanted(options.parts, "arc"))
    parts.push_back({"arc", "12 blocks on arc", make_arc(), {}});
  if (generated && wanted(options.parts, "plate"))
    parts.push_back({"plate", "wavy plate 150²", make_plate(), {}});
  if (generated && wanted(options.parts, "noisy"))
    parts.push_back({"noisy", "same, noisy soup", make_noisy_plate(), {}});
  // Real meshes (the PrusaSlicer package's shapes): read as zipfab reads them, sliced as they are.
  for (const auto& file : options.files) {
    try {
      parts.push_back({file.stem().string(), file.stem().string().substr(0, 18),
                       zipfab::geometry::MeshReader::read(file.string()), file});
    } catch (const std::exception& e) {
      std::cerr << "slice: " << e.what() << "\n";
      return std::nullopt;
    }
  }
  if (parts.empty()) {
    std::cerr << "slice: --parts names none of box, arc, plate, noisy\n";
    return std::nullopt;
  }
  for (auto& part : parts) {
    if (!part.stl.empty()) continue;  // a file of --files
    part.stl = options.work / (part.name + ".stl");
    try {
      // The noisy plate is printable once repaired, as zipfab slice repairs it.
      zipfab::geometry::MeshCheck::check(zipfab::geometry::MeshRepair::repair(part.mesh, {}).mesh,
                                         zipfab::geometry::BuildVolume{});
      zipfab::geometry::StlWriter::write_binary(part.mesh, part.stl.string());
    } catch (const std::exception& e) {
      std::cerr << "slice: generated part " << part.name << " is not printable: " << e.what()
                << "\n";
      return std::nullopt;
    }
  }
  return parts;
}

// The runs of every tool on one part, interleaved so that a change in machine load hits all
// three alike; the medians go into results.
void measure_part(const Part& part, const std::vector<Tool>& tools, const Options& options,
                  Results& results) {
  std::error_code error;
  std::map<std::string, Invocation> calls;
  for (const auto& tool : tools) {
    const fs::path out_dir = options.work / "out" / tool.key / part.name;
    fs::create_directories(out_dir, error);
    calls[tool.key] = invocation(tool, part, options, out_dir);
    results[part.name][tool.key].argv = calls[tool.key].argv;
  }
  for (int run = 0; run < options.runs; ++run) {
    for (const auto& tool : tools) {
      auto& m = results[part.name][tool.key];
      if (run > 0 && m.status != "ok") continue;  // a failed tool is not retried
      const auto& call = calls[tool.key];
      fs::remove(call.gcode, error);
      if (!call.manifest.empty()) fs::remove(call.manifest, error);
      const auto stem = fmt::format("{}-{}-run{}", part.name, tool.key, run + 1);
      const fs::path out_log = options.work / "logs" / (stem + ".out");
      const fs::path err_log = options.work / "logs" / (stem + ".err");
      std::cout << fmt::format("  {:<6} {:<12} run {}/{} ... ", part.name, tool.label, run + 1,
                               options.runs)
                << std::flush;
      const auto result = ProcessRun::run(call.argv, out_log, err_log, options.timeout_s);
      m.runs.push_back(result);
      if (!result.ok()) {
        m.status = result.describe(options.timeout_s);
        if (result.started) {
          std::string last = last_line(err_log);
          if (last.empty()) last = last_line(out_log);
          m.detail = (last.empty() ? "" : "\"" + last + "\" ") + "(log " + err_log.string() + ")";
        }
      } else if (!fs::exists(call.gcode)) {
        m.status = "no G-code written";
        m.detail = call.gcode.string();
      } else {
        m.status = "ok";
        if (run + 1 == options.runs) m.filament = read_filament(tool, call, err_log);
      }
      std::cout << fmt::format("{} ({:.3f} s, {:.1f} MiB)\n", m.status, result.wall_s,
                               result.peak_rss_mib);
    }
  }
  for (const auto& tool : tools) {
    auto& m = results[part.name][tool.key];
    if (!m.ok()) continue;
    std::vector<double> wall, peak, cpu;
    for (const auto& r : m.runs) {
      wall.push_back(r.wall_s);
      peak.push_back(r.peak_rss_mib);
      cpu.push_back(r.user_s + r.sys_s);
    }
    m.wall_s = median(wall);
    m.peak_mib = median(peak);
    m.cpu_s = median(cpu);
  }
}

bool write_json(const Options& options, const std::vector<Part>& parts,
                const std::vector<Tool>& tools, const Results& results,
                const std::vector<Goal>& goals, double load_before, double load_after) {
  nlohmann::json out;
  out["runs"] = options.runs;
  out["work_dir"] = options.work.string();
  out["load_average_before"] = load_before;
  out["load_average_after"] = load_after;
  out["cpus"] = std::thread::hardware_concurrency();
  out["zipfab_settings"] = zipfab_anchor_settings;
  for (const auto& part : parts) {
    nlohmann::json p;
    p["name"] = part.name;
    p["label"] = part.label;
    p["stl"] = part.stl.string();
    p["triangles"] = part.mesh.triangle_count();
    p["volume_mm3"] = part.mesh.signed_volume();
    for (const auto& tool : tools)
      p["tools"][tool.key] = tool_json(result_of(results, part.name, tool.key), options.timeout_s);
    const auto& z = result_of(results, part.name, "zipfab");
    const Ratio zp = ratio(z, result_of(results, part.name, "prusaslicer"));
    const Ratio zc = ratio(z, result_of(results, part.name, "curaengine"));
    p["ratios"] = {{"zipfab_over_prusaslicer_time", optional_json(zp.time)},
                   {"zipfab_over_prusaslicer_memory", optional_json(zp.memory)},
                   {"zipfab_over_curaengine_time", optional_json(zc.time)},
                   {"zipfab_over_curaengine_memory", optional_json(zc.memory)}};
    out["parts"].push_back(p);
  }
  for (const auto& goal : goals)
    out["goals"].push_back({{"goal", goal.text},
                            {"met", goal.met ? nlohmann::json(*goal.met) : nlohmann::json(nullptr)},
                            {"detail", goal.detail}});
  std::ofstream file(*options.json);
  file << out.dump(2) << "\n";
  if (!file) {
    std::cerr << "slice: cannot write " << options.json->string() << "\n";
    return false;
  }
  std::cout << "JSON written to " << options.json->string() << "\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const auto parsed = parse_options(argc, argv);
  if (!parsed) return 2;
  const Options options = *parsed;
  std::error_code error;
  fs::create_directories(options.work / "logs", error);
  fs::create_directories(options.work / "prusa-datadir", error);
  if (error) {
    std::cerr << "slice: cannot create " << options.work << ": " << error.message() << "\n";
    return 1;
  }
  for (const char* anchor : {"prusa_anchor.ini", "cura_anchor.resolved.def.json"}) {
    if (!fs::exists(options.anchors / anchor)) {
      std::cerr << "slice: " << (options.anchors / anchor).string()
                << " not found (give the anchors folder with --anchors DIR)\n";
      return 2;
    }
  }
  const auto parts = make_parts(options);
  if (!parts) return options.files.empty() ? 1 : 2;
  std::vector<Tool> tools;
  for (const auto& tool : all_tools)
    if (wanted(options.tools, tool.key)) tools.push_back(tool);

  const double load_before = load_average();
  std::cout << fmt::format(
      "bench/slice: {} run(s) per tool and part, work dir {}, load {:.2f}, {} CPUs\n", options.runs,
      options.work.string(), load_before, std::thread::hardware_concurrency());
  Results results;
  for (const auto& part : *parts) measure_part(part, tools, options, results);

  print_time_table(*parts, results, options.runs);
  print_cpu_table(*parts, results);
  print_filament_table(*parts, results);
  print_lines_table(*parts, results);
  print_repair_table(*parts, results);
  print_failures(*parts, tools, results);
  const auto goals = judge_goals(*parts, results);
  print_goals(goals);
  const double load_after = load_average();
  std::cout << fmt::format("\nLoad average (1 min): {:.2f} before, {:.2f} after.\n", load_before,
                           load_after);
  if (std::max(load_before, load_after) > std::thread::hardware_concurrency())
    std::cout << "Warning: the machine was busy with other work; wall times are inflated and "
                 "noisy. Re-run when it is idle (or compare CPU times).\n";
  if (options.json && !write_json(options, *parts, tools, results, goals, load_before, load_after))
    return 1;
  return 0;
}

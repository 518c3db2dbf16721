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
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_reader.hpp"
#include "geometry/mesh_repair.hpp"
#include "geometry/stl_writer.hpp"
#include "geometry/triangle_mesh.hpp"

namespace fs = std::filesystem;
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
};

const char* usage_text =
    "usage: slice [--work DIR] [--runs N] [--anchors DIR] [--json FILE] [--zipfab PATH]\n"
    "             [--prusa PATH] [--cura PATH] [--timeout S] [--parts box,arc,plate,noisy]\n"
    "             [--tools zipfab,prusaslicer,curaengine] [--files A.stl,B.3mf,...]\n"
    "Slices a 20x10x3 mm box, 12 blocks on an arc and a 200k-triangle wavy plate with zipfab,\n"
    "PrusaSlicer and CuraEngine at the matched anchor settings; prints medians of N runs of wall\n"
    "time and peak RSS, the ratios zipfab/PrusaSlicer and zipfab/CuraEngine, the filament each\n"
    "reports, and the goals of issue 2.\n";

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

// --- the parts -------------------------------------------------------------------------------

void add_quad(TriangleMesh& mesh, std::uint32_t a, std::uint32_t b, std::uint32_t c,
              std::uint32_t d) {
  mesh.add_triangle(a, b, c);
  mesh.add_triangle(a, c, d);
}

// A box sx × sy × sz standing on z = 0, centred on (cx, cy), its x axis turned by angle_rad.
void add_box(TriangleMesh& mesh, double cx, double cy, double angle_rad, double sx, double sy,
             double sz) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  std::uint32_t v[8];
  for (int k = 0; k < 8; ++k) {  // corner k: bit 0 = +x, bit 1 = +y, bit 2 = top
    const double lx = (k & 1 ? 0.5 : -0.5) * sx;
    const double ly = (k & 2 ? 0.5 : -0.5) * sy;
    v[k] = mesh.add_vertex({cx + c * lx - s * ly, cy + s * lx + c * ly, k & 4 ? sz : 0.0});
  }
  // Counter-clockwise seen from outside.
  add_quad(mesh, v[0], v[2], v[3], v[1]);  // bottom
  add_quad(mesh, v[4], v[5], v[7], v[6]);  // top
  add_quad(mesh, v[0], v[1], v[5], v[4]);  // -y
  add_quad(mesh, v[2], v[6], v[7], v[3]);  // +y
  add_quad(mesh, v[0], v[4], v[6], v[2]);  // -x
  add_quad(mesh, v[1], v[3], v[7], v[5]);  // +x
}

void center_xy(TriangleMesh& mesh) {
  const auto box = mesh.bounding_box();
  mesh.translate(-(box.min_x + box.max_x) / 2, -(box.min_y + box.max_y) / 2, -box.min_z);
}

// Parts are centred on the XY origin: CuraEngine adds half the bed to STL coordinates.
TriangleMesh make_box() {
  TriangleMesh mesh("box");
  add_box(mesh, 0, 0, 0, 20, 10, 3);
  return mesh;
}

// 12 blocks 8 × 6 × 4 mm, long side along an arc of radius 40 mm, 15° apart: 10.5 mm pitch on
// the centre line, 1.7 mm gap at the inner corners, so no two blocks touch.
TriangleMesh make_arc() {
  TriangleMesh mesh("arc");
  constexpr int blocks = 12;
  constexpr double radius = 40, step = 15.0 * std::numbers::pi / 180.0;
  for (int i = 0; i < blocks; ++i) {
    const double a = (i - (blocks - 1) / 2.0) * step + std::numbers::pi / 2;
    add_box(mesh, radius * std::cos(a), radius * std::sin(a), a + std::numbers::pi / 2, 8, 6, 4);
  }
  center_xy(mesh);
  return mesh;
}

// The anchors' plate (../shared/anchors/README.md: 200,700 triangles): 150 × 150 mm, a flat
// bottom at z = 0 and a waving top z = 3 + 2·sin(x/10)·cos(y/10) (1 … 5 mm), both on the same
// regular grid of 223 × 223 squares (2 triangles each), joined by side walls through the grid's
// boundary vertices: closed, manifold, no T-junctions. 4·223² + 8·223 = 200,700 triangles. The
// 2 mm amplitude is what reproduces the anchors' CuraEngine and PrusaSlicer peak memory.
TriangleMesh make_plate() {
  TriangleMesh mesh("plate");
  constexpr std::uint32_t n = 223;
  constexpr double size = 150, half = size / 2;
  mesh.reserve(2 * (n + 1) * (n + 1), 4 * n * n + 8 * n);
  auto coord = [&](std::uint32_t i) { return -half + size * i / n; };
  auto top_z = [](double x, double y) { return 3.0 + 2.0 * std::sin(x / 10) * std::cos(y / 10); };
  for (std::uint32_t j = 0; j <= n; ++j)
    for (std::uint32_t i = 0; i <= n; ++i)
      mesh.add_vertex({coord(i), coord(j), top_z(coord(i), coord(j))});
  for (std::uint32_t j = 0; j <= n; ++j)
    for (std::uint32_t i = 0; i <= n; ++i) mesh.add_vertex({coord(i), coord(j), 0});
  auto top = [&](std::uint32_t i, std::uint32_t j) { return j * (n + 1) + i; };
  auto bottom = [&](std::uint32_t i, std::uint32_t j) { return (n + 1) * (n + 1) + top(i, j); };
  for (std::uint32_t j = 0; j < n; ++j) {
    for (std::uint32_t i = 0; i < n; ++i) {
      add_quad(mesh, top(i, j), top(i + 1, j), top(i + 1, j + 1), top(i, j + 1));  // facing up
      add_quad(mesh, bottom(i, j), bottom(i, j + 1), bottom(i + 1, j + 1), bottom(i + 1, j));
    }
  }
  // The boundary, counter-clockwise seen from above, as (i, j) grid points.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> loop;
  for (std::uint32_t i = 0; i < n; ++i) loop.emplace_back(i, 0);
  for (std::uint32_t j = 0; j < n; ++j) loop.emplace_back(n, j);
  for (std::uint32_t i = n; i > 0; --i) loop.emplace_back(i, n);
  for (std::uint32_t j = n; j > 0; --j) loop.emplace_back(0, j);
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const auto [i0, j0] = loop[k];
    const auto [i1, j1] = loop[(k + 1) % loop.size()];
    add_quad(mesh, bottom(i0, j0), bottom(i1, j1), top(i1, j1), top(i0, j0));  // facing out
  }
  return mesh;
}

// The plate as an exporter with float noise writes it: every facet's corners its own, each moved
// by up to 2e-5 mm (a fixed sequence), so that nothing is shared until the repair welds it.
TriangleMesh make_noisy_plate() {
  const TriangleMesh plate = make_plate();
  TriangleMesh soup("noisy plate");
  soup.reserve(3 * plate.triangle_count(), plate.triangle_count());
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto noise = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return 2e-5 * (static_cast<double>(state % 2001) / 1000.0 - 1);
  };
  for (const auto& t : plate.triangles()) {
    std::uint32_t first = 0;
    for (int k = 0; k < 3; ++k) {
      Vec3 v = plate.vertices()[t[k]];
      v.x += noise();
      v.y += noise();
      const auto index = soup.add_vertex(v);
      if (k == 0) first = index;
    }
    soup.add_triangle(first, first + 1, first + 2);
  }
  return soup;
}

struct Part {
  std::string name;
  std::string label;
  TriangleMesh mesh;
  fs::path stl;
};

// --- the tools -------------------------------------------------------------------------------

struct Tool {
  std::string key;    // zipfab, prusaslicer, curaengine
  std::string label;  // as printed
};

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

// Net filament pushed by a G-code file: the E axis, following M82/M83 and G92 E resets.
std::optional<double> gcode_net_extrusion_mm(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  bool relative = false;
  double e = 0, total_before_resets = 0;
  bool any = false;
  for (std::string line; std::getline(in, line);) {
    const auto semicolon = line.find(';');
    if (semicolon != std::string::npos) line.resize(semicolon);
    std::istringstream words(line);
    std::string command;
    if (!(words >> command)) continue;
    if (command == "M82") relative = false;
    if (command == "M83") relative = true;
    const bool move = command == "G0" || command == "G1";
    const bool reset = command == "G92";
    if (!move && !reset) continue;
    for (std::string word; words >> word;) {
      if (word.size() < 2 || (word[0] != 'E' && word[0] != 'e')) continue;
      const double value = std::strtod(word.c_str() + 1, nullptr);
      if (reset) {
        total_before_resets += e - value;
        e = value;
      } else {
        e = relative ? e + value : value;
        any = true;
      }
    }
  }
  if (!any) return std::nullopt;
  return total_before_resets + e;
}

struct Filament {
  std::optional<double> reported_mm;  // what the tool itself says
  std::string source;                 // where reported_mm came from
  std::optional<double> gcode_net_mm;
  std::optional<double> repair_s;  // zipfab: its manifest's mesh_repair.seconds
};

Filament read_filament(const Tool& tool, const Invocation& call, const fs::path& stderr_path) {
  Filament filament;
  filament.gcode_net_mm = gcode_net_extrusion_mm(call.gcode);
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

struct Measurement {
  std::string status = "not run";  // "ok" or why not
  std::string detail;              // the failing tool's last stderr line
  std::vector<ProcessResult> runs;
  double wall_s = 0, peak_mib = 0, cpu_s = 0;  // medians over the runs
  Filament filament;
  std::vector<std::string> argv;
  bool ok() const { return status == "ok"; }
};

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto mid = values.size() / 2;
  return values.size() % 2 ? values[mid] : (values[mid - 1] + values[mid]) / 2;
}

struct Ratio {
  std::optional<double> time, memory;
};

Ratio ratio(const Measurement& zipfab, const Measurement& other) {
  Ratio r;
  if (!zipfab.ok() || !other.ok()) return r;
  if (other.wall_s > 0) r.time = zipfab.wall_s / other.wall_s;
  if (other.peak_mib > 0) r.memory = zipfab.peak_mib / other.peak_mib;
  return r;
}

std::string fmt_opt(const std::optional<double>& value, const char* spec) {
  return value ? fmt::format(fmt::runtime(spec), *value) : "—";
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = 0;
  in >> one;
  return one;
}

}  // namespace

int main(int argc, char** argv) {
  const auto parsed = parse_options(argc, argv);
  if (!parsed) return 2;
  const Options options = *parsed;
  auto wanted = [](const std::vector<std::string>& list, const std::string& name) {
    return list.empty() || std::find(list.begin(), list.end(), name) != list.end();
  };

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

  // 1. The parts.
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
      return 2;
    }
  }
  if (parts.empty()) {
    std::cerr << "slice: --parts names none of box, arc, plate, noisy\n";
    return 2;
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
      return 1;
    }
  }
  std::vector<Tool> tools;
  for (const auto& tool : all_tools)
    if (wanted(options.tools, tool.key)) tools.push_back(tool);

  const double load_before = load_average();
  std::cout << fmt::format(
      "bench/slice: {} run(s) per tool and part, work dir {}, load {:.2f}, {} CPUs\n", options.runs,
      options.work.string(), load_before, std::thread::hardware_concurrency());

  // 2./3. Slice: per part, the runs of the tools interleaved so a change in machine load
  // hits all three alike.
  std::map<std::string, std::map<std::string, Measurement>> results;  // part → tool →
  for (const auto& part : parts) {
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

  // 4. The tables.
  auto get = [&](const std::string& part, const std::string& tool) -> const Measurement& {
    static const Measurement absent{};
    const auto p = results.find(part);
    if (p == results.end()) return absent;
    const auto t = p->second.find(tool);
    return t == p->second.end() ? absent : t->second;
  };
  auto cell = [](const Measurement& m) {
    if (m.ok()) return fmt::format("{:7.3f} s {:6.1f} MiB", m.wall_s, m.peak_mib);
    return fmt::format("{:>20}", m.status == "not run" ? "not run" : "failed");
  };

  std::cout << fmt::format("\nMedians of {} run(s): wall time / peak RSS of the whole process.\n\n",
                           options.runs);
  std::cout << fmt::format("{:<18} {:>9} | {:^20} | {:^20} | {:^20} | {:^14} | {:^14}\n", "part",
                           "triangles", "zipfab", "PrusaSlicer", "CuraEngine", "zipfab/Prusa",
                           "zipfab/Cura");
  std::cout << fmt::format(
      "{:<18} {:>9} | {:^20} | {:^20} | {:^20} | {:>6}  {:>6} | {:>6}  {:>6}\n", "", "", "", "", "",
      "time", "mem", "time", "mem");
  std::cout << std::string(131, '-') << "\n";
  for (const auto& part : parts) {
    const auto& z = get(part.name, "zipfab");
    const auto& p = get(part.name, "prusaslicer");
    const auto& c = get(part.name, "curaengine");
    const Ratio zp = ratio(z, p), zc = ratio(z, c);
    std::cout << fmt::format("{:<18} {:>9} | {} | {} | {} | {:>6}  {:>6} | {:>6}  {:>6}\n",
                             part.label, part.mesh.triangle_count(), cell(z), cell(p), cell(c),
                             fmt_opt(zp.time, "{:.2f}"), fmt_opt(zp.memory, "{:.2f}"),
                             fmt_opt(zc.time, "{:.2f}"), fmt_opt(zc.memory, "{:.2f}"));
  }

  // CPU time is much less sensitive to other work on the machine than wall time.
  std::cout
      << "\nCPU time (user + sys, medians), less sensitive to machine load than wall time:\n\n";
  std::cout << fmt::format("{:<18} | {:>9} | {:>11} | {:>10} | {:>12} | {:>11}\n", "part", "zipfab",
                           "PrusaSlicer", "CuraEngine", "zipfab/Prusa", "zipfab/Cura");
  std::cout << std::string(87, '-') << "\n";
  for (const auto& part : parts) {
    const auto& z = get(part.name, "zipfab");
    const auto& p = get(part.name, "prusaslicer");
    const auto& c = get(part.name, "curaengine");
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

  std::cout << "\nFilament each tool reports, mm (net E of its G-code in brackets):\n\n";
  std::cout << fmt::format("{:<18} | {:^23} | {:^23} | {:^23} | {:>9}\n", "part", "zipfab",
                           "PrusaSlicer", "CuraEngine", "spread");
  std::cout << std::string(108, '-') << "\n";
  for (const auto& part : parts) {
    std::string row = fmt::format("{:<18}", part.label);
    std::vector<double> figures;
    for (const char* key : {"zipfab", "prusaslicer", "curaengine"}) {
      const auto& m = get(part.name, key);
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

  // The repair is inside zipfab's run above; on its own (a sound mesh costs one topology pass,
  // the noisy soup the weld and the rest):
  std::cout << "\nzipfab's mesh repair, inside its slice (the manifest's mesh_repair.seconds):\n\n";
  for (const auto& part : parts) {
    const auto& z = get(part.name, "zipfab");
    if (!z.ok() || !z.filament.repair_s) continue;
    std::cout << fmt::format("{:<18} | {:>8.3f} s | {:>5.1f} % of zipfab's wall time\n", part.label,
                             *z.filament.repair_s, 100 * *z.filament.repair_s / z.wall_s);
  }

  bool any_failure = false;
  for (const auto& part : parts)
    for (const auto& tool : tools) {
      const auto& m = get(part.name, tool.key);
      if (m.ok()) continue;
      if (!any_failure) std::cout << "\nFailures:\n";
      any_failure = true;
      std::cout << fmt::format("  {} on {}: {}{}\n", tool.label, part.name, m.status,
                               m.detail.empty() ? "" : ": " + m.detail);
    }

  // The goals of issue 2, on every part.
  struct Goal {
    std::string text;
    std::optional<bool> met;  // nullopt: a tool failed, cannot tell
    std::string detail;
  };
  std::vector<Goal> goals;
  auto judge = [&](const std::string& text, const std::string& other_key, auto passes,
                   auto figure) {
    Goal goal{text, true, ""};
    std::vector<std::string> missed, unknown;
    for (const auto& part : parts) {
      const auto& z = get(part.name, "zipfab");
      const auto& o = get(part.name, other_key);
      if (!z.ok() || !o.ok()) {
        unknown.push_back(part.name);
        continue;
      }
      if (!passes(z, o)) missed.push_back(fmt::format("{} {}", part.name, figure(z, o)));
    }
    if (!missed.empty()) {
      goal.met = false;
      goal.detail = "missed on: ";
      for (std::size_t i = 0; i < missed.size(); ++i) goal.detail += (i ? ", " : "") + missed[i];
    } else if (!unknown.empty()) {
      goal.met = std::nullopt;
      goal.detail = "no figure for: ";
      for (std::size_t i = 0; i < unknown.size(); ++i) goal.detail += (i ? ", " : "") + unknown[i];
    }
    goals.push_back(goal);
  };
  judge(
      "zipfab faster than CuraEngine on every part", "curaengine",
      [](const Measurement& z, const Measurement& o) { return z.wall_s < o.wall_s; },
      [](const Measurement& z, const Measurement& o) {
        return fmt::format("({:.3f} s vs {:.3f} s)", z.wall_s, o.wall_s);
      });
  judge(
      "zipfab at most 1/3 of PrusaSlicer's time on every part", "prusaslicer",
      [](const Measurement& z, const Measurement& o) { return z.wall_s * 3 <= o.wall_s; },
      [](const Measurement& z, const Measurement& o) {
        return fmt::format("({:.3f} s vs {:.3f} s / 3 = {:.3f} s)", z.wall_s, o.wall_s,
                           o.wall_s / 3);
      });
  judge(
      "zipfab peak memory no more than CuraEngine's on every part", "curaengine",
      [](const Measurement& z, const Measurement& o) { return z.peak_mib <= o.peak_mib; },
      [](const Measurement& z, const Measurement& o) {
        return fmt::format("({:.1f} MiB vs {:.1f} MiB)", z.peak_mib, o.peak_mib);
      });
  std::cout << "\nGoals (issue 2):\n";
  for (const auto& goal : goals) {
    const std::string verdict = !goal.met ? "unknown" : *goal.met ? "met" : "NOT MET";
    std::cout << fmt::format("  [{:^7}] {}{}\n", verdict, goal.text,
                             goal.detail.empty() ? "" : " — " + goal.detail);
  }
  const double load_after = load_average();
  std::cout << fmt::format("\nLoad average (1 min): {:.2f} before, {:.2f} after.\n", load_before,
                           load_after);
  if (std::max(load_before, load_after) > std::thread::hardware_concurrency())
    std::cout << "Warning: the machine was busy with other work; wall times are inflated and "
                 "noisy. Re-run when it is idle (or compare CPU times).\n";

  // 5. JSON.
  if (options.json) {
    nlohmann::json out;
    out["runs"] = options.runs;
    out["work_dir"] = options.work.string();
    out["load_average_before"] = load_before;
    out["load_average_after"] = load_after;
    out["cpus"] = std::thread::hardware_concurrency();
    out["zipfab_settings"] = zipfab_anchor_settings;
    auto optional_json = [](const std::optional<double>& v) {
      return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
    };
    for (const auto& part : parts) {
      nlohmann::json p;
      p["name"] = part.name;
      p["label"] = part.label;
      p["stl"] = part.stl.string();
      p["triangles"] = part.mesh.triangle_count();
      p["volume_mm3"] = part.mesh.signed_volume();
      for (const auto& tool : tools) {
        const auto& m = get(part.name, tool.key);
        nlohmann::json t;
        t["status"] = m.status;
        if (!m.detail.empty()) t["detail"] = m.detail;
        t["command"] = m.argv;
        for (const auto& r : m.runs)
          t["runs"].push_back({{"wall_s", r.wall_s},
                               {"peak_rss_mib", r.peak_rss_mib},
                               {"cpu_s", r.user_s + r.sys_s},
                               {"status", r.describe(options.timeout_s)}});
        if (m.ok()) {
          t["median_wall_s"] = m.wall_s;
          t["median_peak_rss_mib"] = m.peak_mib;
          t["median_cpu_s"] = m.cpu_s;
          t["filament_mm"] = optional_json(m.filament.reported_mm);
          t["filament_source"] = m.filament.source;
          t["gcode_net_e_mm"] = optional_json(m.filament.gcode_net_mm);
        }
        p["tools"][tool.key] = t;
      }
      const auto& z = get(part.name, "zipfab");
      const Ratio zp = ratio(z, get(part.name, "prusaslicer"));
      const Ratio zc = ratio(z, get(part.name, "curaengine"));
      p["ratios"] = {{"zipfab_over_prusaslicer_time", optional_json(zp.time)},
                     {"zipfab_over_prusaslicer_memory", optional_json(zp.memory)},
                     {"zipfab_over_curaengine_time", optional_json(zc.time)},
                     {"zipfab_over_curaengine_memory", optional_json(zc.memory)}};
      out["parts"].push_back(p);
    }
    for (const auto& goal : goals)
      out["goals"].push_back(
          {{"goal", goal.text},
           {"met", goal.met ? nlohmann::json(*goal.met) : nlohmann::json(nullptr)},
           {"detail", goal.detail}});
    std::ofstream file(*options.json);
    file << out.dump(2) << "\n";
    if (!file) {
      std::cerr << "slice: cannot write " << options.json->string() << "\n";
      return 1;
    }
    std::cout << "JSON written to " << options.json->string() << "\n";
  }
  return 0;
}

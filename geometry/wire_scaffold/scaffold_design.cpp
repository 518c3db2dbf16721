#include "geometry/wire_scaffold/scaffold_design.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/input_error.hpp"
#include "geometry/design_reader.hpp"
#include "geometry/vec3_ops.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

// Coordinates and direction components within a kilometre: anything larger is a typo, and its
// squares would overflow the analysis.
constexpr double kMaxCoordinate_mm = 1e6;

Vec3 vector3(const DesignReader& reader, const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence() || node.size() != 3) reader.fail(node, key, "expected [x, y, z]");
  const Vec3 v{reader.real(node[0], key), reader.real(node[1], key), reader.real(node[2], key)};
  for (double c : {v.x, v.y, v.z})
    if (std::abs(c) > kMaxCoordinate_mm)
      reader.fail(node, key, fmt::format("{} is beyond ±{:g} mm", c, kMaxCoordinate_mm));
  return v;
}

Vec3 unit3(const DesignReader& reader, const YAML::Node& node, const std::string& key) {
  const Vec3 v = vector3(reader, node, key);
  if (norm(v) < 1e-9) reader.fail(node, key, "a direction must not be zero");
  return normalized(v);
}

// `nodes: z_max` (or top / z_min / bottom) or `nodes: [i, ...]`, with an optional tol_mm beside.
NodeSelection selection(const DesignReader& reader, const YAML::Node& map, const std::string& key,
                        const char* nodes_key) {
  NodeSelection out;
  out.where = reader.where(map) + ": " + key;
  const auto nodes = map[nodes_key];
  if (!nodes) reader.fail(map, key + "." + nodes_key, "missing (required): z_min, z_max or a list");
  if (auto tol = map["tol_mm"]) {
    out.tolerance_mm = reader.real(tol, key + ".tol_mm");
    if (out.tolerance_mm < 0) reader.fail(tol, key + ".tol_mm", "must not be negative");
  }
  const std::string nodes_name = key + "." + nodes_key;
  if (nodes.IsScalar()) {
    static const std::map<std::string, std::string> names = {
        {"z_min", "z_min"}, {"bottom", "z_min"}, {"z_max", "z_max"}, {"top", "z_max"}};
    auto it = names.find(nodes.Scalar());
    if (it == names.end())
      reader.fail(nodes, nodes_name,
                  fmt::format("unknown selection '{}' (z_min, bottom, z_max, top, or a list of "
                              "node numbers)",
                              nodes.Scalar()));
    out.select = it->second;
    return out;
  }
  if (!nodes.IsSequence() || nodes.size() == 0)
    reader.fail(nodes, nodes_name, "expected z_min, z_max or a non-empty list of node numbers");
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const std::string item = fmt::format("{}[{}]", nodes_name, k);
    out.nodes.push_back(reader.integer(nodes[k], item, 0, std::numeric_limits<int>::max()));
    out.node_keys.push_back(reader.where(nodes[k]) + ": " + item);
  }
  return out;
}

void parse_input(const DesignReader& reader, ScaffoldDesign& design) {
  const auto input = reader.root()["input"];
  if (!input) {
    if (design.mode != ScaffoldMode::explicit_graph)
      reader.missing("input", "the mesh the scaffold is made from");
    return;
  }
  if (!input.IsMap()) reader.fail(input, "input", "expected a map {mesh, units, scale}");
  reader.reject_unknown(input, "input.", {"mesh", "units", "scale"});
  if (!input["mesh"]) reader.fail(input, "input.mesh", "missing (required)");
  design.mesh_file = reader.text(input["mesh"], "input.mesh");
  design.mesh_line = DesignReader::line_of(input["mesh"]);
  double unit_mm = 1;
  if (auto units = input["units"]) {
    static const std::map<std::string, double> known = {
        {"mm", 1}, {"cm", 10}, {"m", 1000}, {"in", 25.4}};
    auto it = known.find(reader.text(units, "input.units"));
    if (it == known.end())
      reader.fail(units, "input.units",
                  fmt::format("unknown unit '{}' (mm, cm, m, in)", units.Scalar()));
    unit_mm = it->second;
  }
  double scale = 1;
  if (auto node = input["scale"]) {
    scale = reader.real(node, "input.scale");
    if (scale <= 0) reader.fail(node, "input.scale", "must be positive");
  }
  design.mesh_scale = unit_mm * scale;
}

void parse_rods(const DesignReader& reader, ScaffoldDesign& design) {
  const auto rods = reader.required("rods");
  if (!rods.IsMap()) reader.fail(rods, "rods", "expected a map {diameter_mm, material}");
  reader.reject_unknown(rods, "rods.", {"diameter_mm", "material"});
  if (!rods["diameter_mm"]) reader.fail(rods, "rods.diameter_mm", "missing (required)");
  design.rod_diameter_mm = reader.real(rods["diameter_mm"], "rods.diameter_mm");
  const double d = design.rod_diameter_mm;
  if (d < ScaffoldDesign::min_rod_diameter_mm - 1e-9 ||
      d > ScaffoldDesign::max_rod_diameter_mm + 1e-9)
    reader.fail(
        rods["diameter_mm"], "rods.diameter_mm",
        fmt::format("{} mm is outside the rods' range {} … {} mm", d,
                    ScaffoldDesign::min_rod_diameter_mm, ScaffoldDesign::max_rod_diameter_mm));
  if (auto node = rods["material"]) design.rod_material = reader.text(node, "rods.material");
}

SectionPlane section(const DesignReader& reader, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) reader.fail(node, key, "expected a map {point, normal, N, phase_deg}");
  reader.reject_unknown(node, key + ".", {"point", "normal", "N", "phase_deg"});
  SectionPlane plane;
  for (const char* required : {"point", "normal"})
    if (!node[required]) reader.fail(node, key + "." + required, "missing (required)");
  plane.point_mm = vector3(reader, node["point"], key + ".point");
  plane.normal = unit3(reader, node["normal"], key + ".normal");
  if (auto n = node["N"]) plane.points = reader.integer(n, key + ".N", 3, 64);
  if (auto phase = node["phase_deg"]) plane.phase_deg = reader.real(phase, key + ".phase_deg");
  return plane;
}

void parse_explicit(const DesignReader& reader, const YAML::Node& node, ScaffoldDesign& design) {
  if (!node || !node.IsMap())
    reader.fail(node ? node : reader.root()["scaffold"], "scaffold.explicit",
                "explicit mode needs scaffold.explicit: {nodes: [[x, y, z], ...], edges: [[a, "
                "b], ...]}");
  reader.reject_unknown(node, "scaffold.explicit.", {"nodes", "edges"});
  const auto nodes = node["nodes"], edges = node["edges"];
  if (!nodes || !nodes.IsSequence() || nodes.size() == 0)
    reader.fail(nodes ? nodes : node, "scaffold.explicit.nodes", "expected a list of [x, y, z]");
  if (!edges || !edges.IsSequence() || edges.size() == 0)
    reader.fail(edges ? edges : node, "scaffold.explicit.edges", "expected a list of [a, b]");
  for (std::size_t k = 0; k < nodes.size(); ++k)
    design.nodes_mm.push_back(
        vector3(reader, nodes[k], fmt::format("scaffold.explicit.nodes[{}]", k)));
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const std::string key = fmt::format("scaffold.explicit.edges[{}]", k);
    if (!edges[k].IsSequence() || edges[k].size() != 2)
      reader.fail(edges[k], key, "expected [a, b], two node numbers");
    const int last = static_cast<int>(nodes.size()) - 1;
    design.edges.push_back(
        {reader.integer(edges[k][0], key, 0, last), reader.integer(edges[k][1], key, 0, last)});
  }
}

void parse_scaffold(const DesignReader& reader, ScaffoldDesign& design) {
  const auto scaffold = reader.required("scaffold");
  if (!scaffold.IsMap()) reader.fail(scaffold, "scaffold", "expected a map with mode");
  reader.reject_unknown(scaffold, "scaffold.",
                        {"mode", "auto", "sections", "reference_x", "explicit"});
  if (!scaffold["mode"])
    reader.fail(scaffold, "scaffold.mode", "missing (required): auto, sections or explicit");
  const std::string mode = reader.text(scaffold["mode"], "scaffold.mode");
  if (mode == "auto") {
    design.mode = ScaffoldMode::simplified;
    if (auto node = scaffold["auto"]) {
      if (!node.IsMap()) reader.fail(node, "scaffold.auto", "expected {target_vertices: N}");
      reader.reject_unknown(node, "scaffold.auto.", {"target_vertices"});
      if (auto target = node["target_vertices"])
        design.target_vertices = static_cast<std::size_t>(
            reader.integer(target, "scaffold.auto.target_vertices", 4, 100000));
    }
  } else if (mode == "sections") {
    design.mode = ScaffoldMode::sections;
    const auto sections = scaffold["sections"];
    if (!sections || !sections.IsSequence() || sections.size() < 2)
      reader.fail(sections ? sections : scaffold, "scaffold.sections",
                  "sections mode needs a list of at least two planes {point, normal, N}");
    for (std::size_t k = 0; k < sections.size(); ++k)
      design.sections.push_back(
          section(reader, sections[k], fmt::format("scaffold.sections[{}]", k)));
    if (auto x = scaffold["reference_x"])
      design.reference_x = unit3(reader, x, "scaffold.reference_x");
  } else if (mode == "explicit") {
    design.mode = ScaffoldMode::explicit_graph;
    parse_explicit(reader, scaffold["explicit"], design);
  } else {
    reader.fail(scaffold["mode"], "scaffold.mode",
                fmt::format("unknown mode '{}' (auto, sections, explicit)", mode));
  }
}

void parse_constraints(const DesignReader& reader, ScaffoldDesign& design) {
  const auto node = reader.root()["constraints"];
  if (!node) return;
  if (!node.IsMap()) reader.fail(node, "constraints", "expected {min_wire_mm, min_angle_deg}");
  reader.reject_unknown(node, "constraints.", {"min_wire_mm", "min_angle_deg"});
  if (auto v = node["min_wire_mm"])
    design.rules.min_rod_mm = reader.real(v, "constraints.min_wire_mm");
  if (auto v = node["min_angle_deg"])
    design.rules.min_angle_deg = reader.real(v, "constraints.min_angle_deg");
  try {
    design.rules.validate(reader.where(node) + ": constraints");
  } catch (const InputError& error) {
    throw DesignError(error.what());
  }
}

LoadSpec load(const DesignReader& reader, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) reader.fail(node, key, "expected {nodes, total_N or each_N, dir}");
  reader.reject_unknown(node, key + ".", {"nodes", "tol_mm", "total_N", "each_N", "dir"});
  LoadSpec spec;
  spec.on = selection(reader, node, key, "nodes");
  for (const char* name : {"total_N", "each_N"})
    if (auto v = node[name]) {
      const double value = reader.real(v, key + "." + name);
      if (value <= 0) reader.fail(v, key + "." + name, "a load must be positive (give its dir)");
      (std::string(name) == "total_N" ? spec.total_N : spec.each_N) = value;
    }
  if (spec.total_N.has_value() == spec.each_N.has_value())
    reader.fail(node, key, "give exactly one of total_N (shared by the nodes) and each_N");
  if (auto dir = node["dir"]) spec.direction = unit3(reader, dir, key + ".dir");
  return spec;
}

void parse_analysis(const DesignReader& reader, ScaffoldDesign& design) {
  const auto analysis = reader.required("analysis");
  if (!analysis.IsMap()) reader.fail(analysis, "analysis", "expected {ground, loads}");
  reader.reject_unknown(analysis, "analysis.", {"ground", "loads"});
  const auto ground = analysis["ground"];
  if (!ground) reader.fail(analysis, "analysis.ground", "missing (required)");
  if (!ground.IsMap()) reader.fail(ground, "analysis.ground", "expected {select or nodes, bc}");
  reader.reject_unknown(ground, "analysis.ground.", {"select", "nodes", "tol_mm", "bc"});
  if (ground["select"] && ground["nodes"])
    reader.fail(ground, "analysis.ground", "give select or nodes, not both");
  design.ground =
      selection(reader, ground, "analysis.ground", ground["select"] ? "select" : "nodes");
  if (auto bc = ground["bc"]) {
    const std::string text = reader.text(bc, "analysis.ground.bc");
    if (text != "pinned" && text != "fixed")
      reader.fail(bc, "analysis.ground.bc", fmt::format("unknown '{}' (pinned, fixed)", text));
    design.ground_support = text == "fixed" ? Support::fixed : Support::pinned;
  }
  const auto loads = analysis["loads"];
  if (!loads || !loads.IsSequence() || loads.size() == 0)
    reader.fail(loads ? loads : analysis, "analysis.loads",
                "expected a list of loads {nodes, total_N or each_N, dir}");
  for (std::size_t k = 0; k < loads.size(); ++k)
    design.loads.push_back(load(reader, loads[k], fmt::format("analysis.loads[{}]", k)));
}

// refine.apply: [{type: 1..3, triangle: [i, j, k]}, ...], i the node refined.
void parse_named(const DesignReader& reader, const YAML::Node& apply, ScaffoldDesign& design) {
  if (!apply.IsSequence())
    reader.fail(apply, "refine.apply", "expected a list of {type, triangle: [i, j, k]}");
  for (std::size_t n = 0; n < apply.size(); ++n) {
    const auto item = apply[n];
    const std::string key = fmt::format("refine.apply[{}]", n);
    if (!item.IsMap()) reader.fail(item, key, "expected {type: 1, 2 or 3, triangle: [i, j, k]}");
    reader.reject_unknown(item, key + ".", {"type", "triangle"});
    for (const char* required : {"type", "triangle"})
      if (!item[required]) reader.fail(item, key + "." + required, "missing (required)");
    NamedRefinement named;
    named.type = reader.integer(item["type"], key + ".type", 1, 3);
    const auto triangle = item["triangle"];
    if (!triangle.IsSequence() || triangle.size() != 3)
      reader.fail(triangle, key + ".triangle",
                  "expected [i, j, k]: the node refined, then two of its neighbours");
    const int high = std::numeric_limits<int>::max();
    named.i = reader.integer(triangle[0], key + ".triangle", 0, high);
    named.j = reader.integer(triangle[1], key + ".triangle", 0, high);
    named.k = reader.integer(triangle[2], key + ".triangle", 0, high);
    named.where = reader.where(item) + ": " + key;
    design.named.push_back(named);
  }
}

std::optional<RankBy> rank_from(const std::string& text) {
  for (RankBy rank : {RankBy::average_stress, RankBy::max_stress})
    if (text == to_string(rank)) return rank;
  return std::nullopt;
}

void parse_refine_and_connectors(const DesignReader& reader, ScaffoldDesign& design) {
  if (auto refine = reader.root()["refine"]) {
    if (!refine.IsMap()) reader.fail(refine, "refine", "expected {max_iters, pick}");
    reader.reject_unknown(refine, "refine.", {"max_iters", "pick", "rank", "apply"});
    if (auto apply = refine["apply"]) parse_named(reader, apply, design);
    if (auto v = refine["rank"]) {
      const auto rank = rank_from(reader.text(v, "refine.rank"));
      if (!rank)
        reader.fail(v, "refine.rank",
                    fmt::format("unknown '{}' (average_stress, max_stress)", v.Scalar()));
      design.rank = *rank;
    }
    if (auto v = refine["max_iters"])
      design.max_iterations = reader.integer(v, "refine.max_iters", 0, 1000);
    if (auto v = refine["pick"]; v && reader.text(v, "refine.pick") != "top")
      reader.fail(v, "refine.pick",
                  "only 'top' (the best-ranked candidate) is built; choose one by hand with "
                  "explicit mode");
  }
  if (auto node = reader.root()["connectors"]) {
    if (!node.IsMap()) reader.fail(node, "connectors", "expected {fit_clearance_mm, emboss}");
    reader.reject_unknown(node, "connectors.", {"fit_clearance_mm", "emboss", "coupon"});
    if (auto v = node["fit_clearance_mm"]) {
      design.fit_clearance_mm = reader.real(v, "connectors.fit_clearance_mm");
      if (design.fit_clearance_mm < 0 || design.fit_clearance_mm > 1)
        reader.fail(v, "connectors.fit_clearance_mm", "must be in 0 … 1 mm (the coupon: 0–0.30)");
    }
    if (auto v = node["emboss"]) design.emboss = reader.flag(v, "connectors.emboss");
    if (auto v = node["coupon"]) design.coupon = reader.flag(v, "connectors.coupon");
  }
}

// The nodes a selection names in a built graph (at least one), located errors otherwise.
std::vector<int> selected(const NodeSelection& on, const std::vector<Vec3>& nodes_mm) {
  std::vector<int> out;
  const int count = static_cast<int>(nodes_mm.size());
  if (on.select.empty()) {
    for (std::size_t k = 0; k < on.nodes.size(); ++k) {
      if (on.nodes[k] >= count)
        throw InputError(
            fmt::format("{}: node {} does not exist (the scaffold has {} nodes, "
                        "0–{})",
                        on.node_keys[k], on.nodes[k], count, count - 1));
      if (std::find(out.begin(), out.end(), on.nodes[k]) == out.end()) out.push_back(on.nodes[k]);
    }
    return out;
  }
  double extreme = on.select == "z_min" ? std::numeric_limits<double>::infinity()
                                        : -std::numeric_limits<double>::infinity();
  for (const auto& p : nodes_mm)
    extreme = on.select == "z_min" ? std::min(extreme, p.z) : std::max(extreme, p.z);
  for (int k = 0; k < count; ++k)
    if (std::abs(nodes_mm[k].z - extreme) <= on.tolerance_mm) out.push_back(k);
  return out;
}

}  // namespace

ScaffoldDesign ScaffoldDesign::parse(const DesignReader& reader) {
  ScaffoldDesign design;
  design.source = reader.source();
  parse_scaffold(reader, design);
  parse_input(reader, design);
  parse_rods(reader, design);
  parse_constraints(reader, design);
  parse_analysis(reader, design);
  parse_refine_and_connectors(reader, design);
  design.validate();
  return design;
}

void ScaffoldDesign::validate() const {
  const double d = rod_diameter_mm;
  if (!(d >= min_rod_diameter_mm - 1e-9 && d <= max_rod_diameter_mm + 1e-9))
    throw DesignError(
        fmt::format("{}: rods.diameter_mm: {} mm is outside the rods' range {} … {} mm", source, d,
                    min_rod_diameter_mm, max_rod_diameter_mm));
  if (rod_material.empty()) throw DesignError(fmt::format("{}: rods.material: empty", source));
  if (mode == ScaffoldMode::simplified && target_vertices < 4)
    throw DesignError(fmt::format(
        "{}: scaffold.auto.target_vertices: {} (a closed scaffold has at least 4 nodes)", source,
        target_vertices));
  if (max_iterations < 0)
    throw DesignError(fmt::format("{}: refine.max_iters: {} is negative", source, max_iterations));
  if (!(fit_clearance_mm >= 0 && fit_clearance_mm <= 1))
    throw DesignError(fmt::format("{}: connectors.fit_clearance_mm: {} mm is outside 0 … 1 mm",
                                  source, fit_clearance_mm));
}

bool ScaffoldDesign::apply_set(const std::string& key, const std::string& value) {
  if (key == "rods.diameter_mm") {
    rod_diameter_mm = DesignReader::real_text(value, key);
  } else if (key == "rods.material") {
    if (value.empty()) throw DesignError(fmt::format("--set {}: empty value", key));
    rod_material = value;
  } else if (key == "scaffold.target_vertices") {
    target_vertices = static_cast<std::size_t>(DesignReader::integer_text(value, key, 4, 100000));
  } else if (key == "refine.max_iters") {
    max_iterations = DesignReader::integer_text(value, key, 0, 1000);
  } else if (key == "refine.rank") {
    const auto parsed = rank_from(value);
    if (!parsed)
      throw DesignError(
          fmt::format("--set {}: unknown '{}' (average_stress, max_stress)", key, value));
    rank = *parsed;
  } else if (key == "connectors.fit_clearance_mm") {
    fit_clearance_mm = DesignReader::real_text(value, key);
  } else if (key == "connectors.coupon") {
    coupon = DesignReader::flag_text(value, key);
  } else {
    return false;
  }
  return true;
}

void apply_supports_and_loads(const ScaffoldDesign& design, FrameModel& model) {
  const auto ground = selected(design.ground, model.nodes_mm);
  for (int node : ground) model.supports.push_back({node, design.ground_support});
  for (const auto& load : design.loads) {
    const auto nodes = selected(load.on, model.nodes_mm);
    const double each =
        load.each_N ? *load.each_N : *load.total_N / static_cast<double>(nodes.size());
    for (int node : nodes) {
      if (std::find(ground.begin(), ground.end(), node) != ground.end())
        throw InputError(
            fmt::format("{}: node {} is on the ground (analysis.ground): a load there "
                        "goes straight into a support",
                        load.on.where, node));
      model.loads.push_back({node, load.direction * each});
    }
  }
}

}  // namespace zipfab::geometry::wire_scaffold

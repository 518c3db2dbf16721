// FeaReport: the scaffold, its solution and its refinements as JSON, and the scaffold read back.
#include "geometry/wire_scaffold/fea_report.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/input_error.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

using nlohmann::json;

json xyz(const Vec3& v) {
  return json::array({v.x, v.y, v.z});
}

json candidate_json(const CandidateResult& candidate) {
  return {{"type", candidate.type},
          {"triangle", {candidate.i, candidate.j, candidate.k}},
          {"average_stress_MPa", candidate.average_stress_MPa},
          {"max_stress_MPa", candidate.max_stress_MPa},
          {"added_length_mm", candidate.added_length_mm},
          {"compliance_Nmm", candidate.compliance_Nmm},
          {"raises_compliance", candidate.raises_compliance}};
}

json step_json(const RefinementStep& step) {
  json candidates = json::array();
  for (const auto& candidate : step.candidates) candidates.push_back(candidate_json(candidate));
  return {{"node", step.node},
          {"max_stress_before_MPa", step.max_stress_before_MPa},
          {"compliance_before_Nmm", step.compliance_before_Nmm},
          {"candidates", candidates},
          {"chosen", step.chosen < 0 ? json(nullptr) : json(step.chosen)},
          {"compliance_rejections", step.compliance_rejections},
          {"max_stress_after_MPa", step.max_stress_after_MPa},
          {"compliance_after_Nmm", step.compliance_after_Nmm}};
}

const json& member(const json& object, const std::string& key, const std::string& where) {
  if (!object.is_object() || !object.contains(key))
    throw InputError(fmt::format("{}: the report has no '{}'", where, key));
  return object.at(key);
}

double number(const json& value, const std::string& key, const std::string& where) {
  if (!value.is_number()) throw InputError(fmt::format("{}: '{}' is not a number", where, key));
  return value.get<double>();
}

Vec3 vec3(const json& value, const std::string& key, const std::string& where) {
  if (!value.is_array() || value.size() != 3)
    throw InputError(fmt::format("{}: '{}' is not [x, y, z]", where, key));
  return {number(value[0], key, where), number(value[1], key, where), number(value[2], key, where)};
}

int index(const json& value, const std::string& key, const std::string& where) {
  if (!value.is_number_integer())
    throw InputError(fmt::format("{}: '{}' is not a node number", where, key));
  return value.get<int>();
}

}  // namespace

json FeaReport::scaffold_json(const FrameModel& model, double yield_MPa) {
  json nodes = json::array();
  for (const auto& node : model.nodes_mm) nodes.push_back(xyz(node));
  json rods = json::array();
  for (const auto& [a, b] : model.rods) rods.push_back({a, b});
  json supports = json::array();
  for (const auto& [node, support] : model.supports)
    supports.push_back(
        {{"node", node}, {"condition", support == Support::fixed ? "fixed" : "pinned"}});
  json loads = json::array();
  for (const auto& load : model.loads)
    loads.push_back({{"node", load.node}, {"force_N", xyz(load.force_N)}});
  return {{"nodes_mm", nodes},
          {"rods", rods},
          {"rod",
           {{"section", "solid round"},
            {"diameter_mm", model.section.diameter_mm},
            {"E_MPa", model.section.E_MPa},
            {"G_MPa", model.section.G_MPa},
            {"yield_MPa", yield_MPa}}},
          {"supports", supports},
          {"loads", loads},
          {"element", "Euler-Bernoulli 3D frame, rigid joints, 6 DOF a node"}};
}

json FeaReport::solution_json(const FrameModel& model, const FrameSolution& solution) {
  json displacements = json::array();
  for (const auto& d : solution.displacement) displacements.push_back(d);
  json reactions = json::array();
  for (const auto& [node, support] : model.supports) {
    const auto& r = solution.reaction[static_cast<std::size_t>(node)];
    reactions.push_back(
        {{"node", node}, {"force_N", {r[0], r[1], r[2]}}, {"moment_Nmm", {r[3], r[4], r[5]}}});
  }
  const auto& stress = solution.node_stress_MPa;
  const double max_stress = stress.empty() ? 0.0 : *std::max_element(stress.begin(), stress.end());
  return {{"displacements", displacements},
          {"displacement_order", "ux uy uz (mm) rx ry rz (rad), global axes"},
          {"reactions", reactions},
          {"node_stress_MPa", stress},
          {"stress",
           "von Mises at the rod ends: sqrt(s^2 + 3 t^2), s = |N|/A + |M| (d/2)/I, "
           "t = |T| (d/2)/J; a node takes the largest of its rod ends"},
          {"max_displacement_mm", solution.max_displacement_mm},
          {"max_stress_MPa", max_stress},
          {"compliance_Nmm", solution.compliance_Nmm}};
}

json FeaReport::of(const RefinementReport& report, double yield_MPa) {
  json steps = json::array();
  for (const auto& step : report.steps) steps.push_back(step_json(step));
  return {{"format", "zipfab fea-report"},
          {"version", format_version},
          {"units", {{"length", "mm"}, {"force", "N"}, {"moment", "N*mm"}, {"stress", "MPa"}}},
          {"scaffold", scaffold_json(report.model, yield_MPa)},
          {"solution", solution_json(report.model, report.solution)},
          {"refinement",
           {{"stop", to_string(report.stop)},
            {"rank", to_string(report.rank)},
            {"stuck_node", report.stuck_node < 0 ? json(nullptr) : json(report.stuck_node)},
            {"max_stress_before_MPa", report.max_stress_before_MPa},
            {"max_stress_after_MPa", report.max_stress_after_MPa},
            {"below_yield", report.max_stress_after_MPa <= yield_MPa},
            {"compliance_rejections", report.compliance_rejections},
            {"steps", steps}}}};
}

FrameModel FeaReport::scaffold_of(const json& report, const std::string& where) {
  const json& scaffold = member(report, "scaffold", where);
  FrameModel model;
  for (const auto& node : member(scaffold, "nodes_mm", where))
    model.nodes_mm.push_back(vec3(node, "nodes_mm", where));
  for (const auto& rod : member(scaffold, "rods", where)) {
    if (!rod.is_array() || rod.size() != 2)
      throw InputError(fmt::format("{}: a rod is not [a, b]", where));
    model.rods.emplace_back(index(rod[0], "rods", where), index(rod[1], "rods", where));
  }
  const json& rod = member(scaffold, "rod", where);
  model.section.diameter_mm = number(member(rod, "diameter_mm", where), "diameter_mm", where);
  model.section.E_MPa = number(member(rod, "E_MPa", where), "E_MPa", where);
  model.section.G_MPa = number(member(rod, "G_MPa", where), "G_MPa", where);
  for (const auto& support : member(scaffold, "supports", where)) {
    const json& condition_value = member(support, "condition", where);
    const std::string condition =
        condition_value.is_string() ? condition_value.get<std::string>() : condition_value.dump();
    if (condition != "pinned" && condition != "fixed")
      throw InputError(
          fmt::format("{}: support condition '{}' is not pinned or fixed", where, condition));
    model.supports.emplace_back(index(member(support, "node", where), "node", where),
                                condition == "fixed" ? Support::fixed : Support::pinned);
  }
  for (const auto& load : member(scaffold, "loads", where))
    model.loads.push_back({index(member(load, "node", where), "node", where),
                           vec3(member(load, "force_N", where), "force_N", where)});
  model.validate(where);
  return model;
}

}  // namespace zipfab::geometry::wire_scaffold

#include "profiles/region_rules.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "core/excerpt.hpp"
#include "core/input_error.hpp"

namespace zipfab::profiles {

namespace {
constexpr std::array<std::string_view, 4> region_names{"plain", "lower", "placeholder", "upper"};
constexpr std::array<std::string_view, feature_count> feature_names{"outer_wall", "inner_wall",
                                                                    "skin", "infill"};

std::string at(const std::string& where, const YAML::Node& node) {
  return node.Mark().line >= 0 ? fmt::format("{}:{}", where, node.Mark().line + 1) : where;
}

[[noreturn]] void fail(const std::string& where, const YAML::Node& node, const std::string& what) {
  throw InputError(fmt::format("{}: region_rules: {}", at(where, node), what));
}

template <typename Value>
Value scalar_as(const YAML::Node& node, const std::string& where, const char* field,
                const char* type) {
  try {
    if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
    return node.as<Value>();
  } catch (const YAML::Exception&) {
    fail(where, node, fmt::format("`{}` must be {}", field, type));
  }
}
}  // namespace

std::string_view to_string(Region region) {
  return region_names[static_cast<int>(region)];
}
std::string_view to_string(Feature feature) {
  return feature_names[static_cast<int>(feature)];
}

std::optional<Region> region_from_string(std::string_view text) {
  for (std::size_t i = 0; i < region_names.size(); ++i)
    if (region_names[i] == text) return static_cast<Region>(i);
  return std::nullopt;
}

std::optional<Feature> feature_from_string(std::string_view text) {
  for (std::size_t i = 0; i < feature_names.size(); ++i)
    if (feature_names[i] == text) return static_cast<Feature>(i);
  return std::nullopt;
}

RegionRules RegionRules::from_yaml(const YAML::Node& node, const std::string& where) {
  if (node.IsNull()) return RegionRules{};
  if (!node.IsSequence()) fail(where, node, "must be a list of rules");
  std::vector<RegionRule> rules;
  for (const auto& item : node) {
    if (!item.IsMap()) fail(where, item, "each rule must be a mapping");
    RegionRule rule;
    bool has_region = false;
    for (const auto& field : item) {
      if (!field.first.IsScalar()) fail(where, field.first, "a rule field must be a name");
      const std::string& key = field.first.Scalar();
      const auto& value = field.second;
      if (key == "region") {
        auto name = scalar_as<std::string>(value, where, "region", "a region name");
        auto region = region_from_string(name);
        if (!region)
          fail(where, value,
               fmt::format("unknown region `{}` (plain, lower, placeholder, upper)", name));
        rule.region = *region;
        has_region = true;
      } else if (key == "layer") {
        rule.layer = scalar_as<int>(value, where, "layer", "a layer index (integer)");
        if (*rule.layer < 0) fail(where, value, "`layer` must be 0 or more");
      } else if (key == "wall_count") {
        rule.wall_count = scalar_as<int>(value, where, "wall_count", "an integer");
        if (*rule.wall_count < 0 || *rule.wall_count > 50)
          fail(where, value, "`wall_count` must be 0 … 50");
      } else if (key == "infill") {
        rule.infill = scalar_as<bool>(value, where, "infill", "true or false");
      } else if (key == "skin") {
        rule.skin = scalar_as<bool>(value, where, "skin", "true or false");
      } else if (key == "extrude") {
        rule.extrude = scalar_as<bool>(value, where, "extrude", "true or false");
      } else if (key == "flow") {
        if (!value.IsMap())
          fail(where, value, "`flow` must map feature types to a multiplier or `bond`");
        for (const auto& flow : value) {
          if (!flow.first.IsScalar()) fail(where, flow.first, "a feature type must be a name");
          const std::string& feature_name = flow.first.Scalar();
          auto feature = feature_from_string(feature_name);
          if (!feature)
            fail(where, flow.first,
                 fmt::format("unknown feature type `{}` (outer_wall, inner_wall, skin, infill)",
                             excerpt(feature_name)));
          FlowValue flow_value;
          if (flow.second.IsScalar() && flow.second.Scalar() == "bond") {
            flow_value.bond = true;
          } else {
            flow_value.multiplier =
                scalar_as<double>(flow.second, where, "flow", "a number or `bond`");
            if (!(flow_value.multiplier >= 0 && flow_value.multiplier <= 5))
              fail(where, flow.second, fmt::format("flow of `{}` must be 0 … 5", feature_name));
          }
          rule.flow[static_cast<int>(*feature)] = flow_value;
        }
      } else {
        fail(where, field.first,
             fmt::format(
                 "unknown rule field `{}` (region, layer, wall_count, infill, skin, extrude, flow)",
                 excerpt(key)));
      }
    }
    if (!has_region) fail(where, item, "a rule needs a `region`");
    rules.push_back(rule);
  }
  return RegionRules(std::move(rules));
}

std::string RegionRules::to_yaml() const {
  std::string out;
  for (const auto& rule : rules_) {
    std::string fields = fmt::format("region: {}", to_string(rule.region));
    if (rule.layer) fields += fmt::format(", layer: {}", *rule.layer);
    if (rule.extrude) fields += fmt::format(", extrude: {}", *rule.extrude);
    if (rule.wall_count) fields += fmt::format(", wall_count: {}", *rule.wall_count);
    if (rule.infill) fields += fmt::format(", infill: {}", *rule.infill);
    if (rule.skin) fields += fmt::format(", skin: {}", *rule.skin);
    std::string flows;
    for (int i = 0; i < feature_count; ++i) {
      if (!rule.flow[i]) continue;
      flows += fmt::format(
          "{}{}: {}", flows.empty() ? "" : ", ", feature_names[i],
          rule.flow[i]->bond ? std::string("bond") : fmt::format("{:g}", rule.flow[i]->multiplier));
    }
    if (!flows.empty()) fields += ", flow: {" + flows + "}";
    out += (out.empty() ? "" : "\n") + ("- {" + fields + "}");
  }
  return out.empty() ? "[]" : out;
}

LayerRule RegionRules::resolve(Region region, int region_layer, const RuleContext& context) const {
  LayerRule result;
  result.wall_count = context.wall_count;
  const double bond =
      (1.0 + context.mesh_thickness / context.layer_height) * context.mesh_bond_factor;
  for (const auto& rule : rules_) {
    if (rule.region != region) continue;
    if (rule.layer && *rule.layer != region_layer) continue;
    if (rule.wall_count) result.wall_count = *rule.wall_count;
    if (rule.infill) result.infill = *rule.infill;
    if (rule.skin) result.skin = *rule.skin;
    if (rule.extrude) result.extrude = *rule.extrude;
    for (int i = 0; i < feature_count; ++i)
      if (rule.flow[i]) result.flow[i] = rule.flow[i]->bond ? bond : rule.flow[i]->multiplier;
  }
  return result;
}

}  // namespace zipfab::profiles

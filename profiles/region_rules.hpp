// RegionRules: per region and per layer inside a region, walls, infill, skin and flow per feature.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace YAML {
class Node;
}

namespace zipfab::profiles {

// The regions a layer can belong to: `plain` without a mesh; lower/placeholder/upper with one.
enum class Region { plain, lower, placeholder, upper };
// The extrusion feature types the rules act on.
enum class Feature { outer_wall, inner_wall, skin, infill };
inline constexpr int feature_count = 4;

std::string_view to_string(Region region);
std::string_view to_string(Feature feature);
std::optional<Region> region_from_string(std::string_view text);
std::optional<Feature> feature_from_string(std::string_view text);

// A flow value in a rule: a plain multiplier, or `bond`, which means
// (1 + mesh_thickness / layer_height) * mesh_bond_factor for the layer it applies to.
struct FlowValue {
  bool bond = false;
  double multiplier = 1.0;
};

// One rule; unset fields leave what earlier rules (or the standard settings) gave.
struct RegionRule {
  Region region = Region::plain;
  std::optional<int> layer;  // index of the layer inside its region; unset = every layer
  std::optional<int> wall_count;
  std::optional<bool> infill;
  std::optional<bool> skin;
  std::optional<bool> extrude;  // false: nothing is printed, the nozzle does not go there
  std::array<std::optional<FlowValue>, feature_count> flow{};
};

// What the rules resolve to for one layer.
struct LayerRule {
  int wall_count = 2;
  bool infill = true;
  bool skin = true;
  bool extrude = true;
  std::array<double, feature_count> flow{1.0, 1.0, 1.0, 1.0};  // indexed by Feature

  double flow_of(Feature feature) const { return flow[static_cast<int>(feature)]; }
};

struct RuleContext {
  int wall_count = 2;  // the standard `wall_count` setting
  double mesh_thickness = 0;
  double layer_height = 0.3;  // of the layer the rule is resolved for
  double mesh_bond_factor = 1.10;
};

class RegionRules {
 public:
  RegionRules() = default;
  explicit RegionRules(std::vector<RegionRule> rules) : rules_(std::move(rules)) {}

  // Parses the YAML list form; errors name `where` (file:line) and the rule's field.
  static RegionRules from_yaml(const YAML::Node& node, const std::string& where);
  std::string to_yaml() const;  // the same list form, one rule per line

  // Applies every matching rule in order (later rules win) over the standard settings.
  LayerRule resolve(Region region, int region_layer, const RuleContext& context) const;

  const std::vector<RegionRule>& rules() const { return rules_; }

 private:
  std::vector<RegionRule> rules_;
};

}  // namespace zipfab::profiles

#include "profiles/settings.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "profiles/settings_table.hpp"

namespace zipfab::profiles {

namespace {

const SettingDef& def_of(std::string_view key, const std::string& where) {
  const SettingDef* def = find_setting(key);
  if (def == nullptr)
    throw SettingsError(
        fmt::format("{}: unknown setting `{}` (see `zipfab settings`)", where, key));
  return *def;
}

[[noreturn]] void type_error(const std::string& where, const SettingDef& def,
                             const std::string& text, std::string_view expected) {
  throw SettingsError(fmt::format("{}: {}: `{}` is not {}", where, def.name, text, expected));
}

void check_range(const std::string& where, const SettingDef& def, double value) {
  if (value < def.min || value > def.max)
    throw SettingsError(fmt::format("{}: {}: {} is out of range {} … {}{}{}", where, def.name,
                                    value, def.min, def.max, def.unit.empty() ? "" : " ",
                                    def.unit));
}

SettingValue parse_node(const SettingDef& def, const YAML::Node& node, const std::string& where) {
  if (def.type == SettingType::rules) return RegionRules::from_yaml(node, where);
  if (!node.IsScalar()) {
    type_error(where, def, node.IsNull() ? "(empty)" : "(a list or mapping)",
               fmt::format("a {} value", to_string(def.type)));
  }
  const std::string text = node.Scalar();
  switch (def.type) {
    case SettingType::integer: {
      std::int64_t value = 0;
      try {
        value = node.as<std::int64_t>();
      } catch (const YAML::Exception&) {
        type_error(where, def, text, "an integer");
      }
      check_range(where, def, static_cast<double>(value));
      return value;
    }
    case SettingType::real: {
      double value = 0;
      try {
        value = node.as<double>();
      } catch (const YAML::Exception&) {
        type_error(where, def, text, "a number");
      }
      if (!std::isfinite(value)) type_error(where, def, text, "a finite number");
      check_range(where, def, value);
      return value;
    }
    case SettingType::boolean:
      try {
        return node.as<bool>();
      } catch (const YAML::Exception&) {
        type_error(where, def, text, "true or false");
      }
    case SettingType::choice: {
      for (auto choice : def.choices)
        if (choice == text) return text;
      std::string allowed;
      for (auto choice : def.choices)
        allowed += (allowed.empty() ? "" : ", ") + std::string(choice);
      type_error(where, def, text, fmt::format("one of {}", allowed));
    }
    case SettingType::string:
    case SettingType::text:
    case SettingType::rules:
      break;
  }
  return text;
}

}  // namespace

Settings Settings::defaults() {
  static const Settings cached = [] {
    // A key read as the wrong type would throw deep inside a slice: refuse at once instead.
    if (const auto mismatches = setting_key_mismatches(); !mismatches.empty())
      throw std::logic_error("profiles/setting_keys.hpp: " + mismatches.front());
    Settings settings;
    for (const auto& def : settings_table()) {
      YAML::Node node = YAML::Load(std::string(def.default_value));
      // A string default such as "none" stays a string even where YAML would read it otherwise.
      if (def.type == SettingType::string || def.type == SettingType::text)
        node = YAML::Node(std::string(def.default_value));
      settings.entries_[std::string(def.name)] =
          SettingEntry{&def, parse_node(def, node, "default"), "default"};
    }
    return settings;
  }();
  return cached;
}

const SettingEntry& Settings::entry(std::string_view key) const {
  auto it = entries_.find(key);
  if (it == entries_.end())
    throw std::logic_error(fmt::format("setting `{}` is not in the table", key));
  return it->second;
}

namespace {
template <typename Value>
const Value& get_as(const Settings& settings, std::string_view key, std::string_view type_name) {
  const auto& value = settings.entry(key).value;
  if (const auto* typed = std::get_if<Value>(&value)) return *typed;
  throw std::logic_error(fmt::format("setting `{}` read as {}", key, type_name));
}
}  // namespace

std::int64_t Settings::get_int(std::string_view key) const {
  return get_as<std::int64_t>(*this, key, "integer");
}

double Settings::get_real(std::string_view key) const {
  const auto& value = entry(key).value;
  if (const auto* integer = std::get_if<std::int64_t>(&value)) return static_cast<double>(*integer);
  return get_as<double>(*this, key, "real");
}

bool Settings::get_bool(std::string_view key) const {
  return get_as<bool>(*this, key, "boolean");
}

const std::string& Settings::get_string(std::string_view key) const {
  return get_as<std::string>(*this, key, "string");
}

const RegionRules& Settings::region_rules() const {
  return get_as<RegionRules>(*this, "region_rules", "rules");
}

void Settings::set(std::string_view key, SettingValue value, const std::string& origin) {
  const SettingDef& def = def_of(key, origin);
  entries_[std::string(key)] = SettingEntry{&def, std::move(value), origin};
}

void Settings::set_from_node(std::string_view key, const YAML::Node& node,
                             const std::string& where) {
  const SettingDef& def = def_of(key, where);
  entries_[std::string(key)] = SettingEntry{&def, parse_node(def, node, where), where};
}

void Settings::set_from_text(std::string_view key, std::string_view text,
                             const std::string& where) {
  const SettingDef& def = def_of(key, where);
  YAML::Node node;
  if (def.type == SettingType::string || def.type == SettingType::text) {
    node = YAML::Node(std::string(text));
  } else {
    try {
      node = YAML::Load(std::string(text));
    } catch (const YAML::Exception& error) {
      throw SettingsError(
          fmt::format("{}: {}: cannot parse `{}`: {}", where, key, text, error.msg));
    }
  }
  entries_[std::string(key)] = SettingEntry{&def, parse_node(def, node, where), where};
}

std::string Settings::value_text(const SettingEntry& entry) {
  return std::visit(
      [](const auto& value) -> std::string {
        using V = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<V, bool>) {
          return value ? "true" : "false";
        } else if constexpr (std::is_same_v<V, std::string>) {
          return value;
        } else if constexpr (std::is_same_v<V, RegionRules>) {
          return value.to_yaml();
        } else {
          return fmt::format("{}", value);
        }
      },
      entry.value);
}

std::string Settings::expand_template(std::string_view text, const std::string& where) const {
  std::string out;
  out.reserve(text.size());
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') ++line;
    if (text[i] != '{') {
      out += text[i];
      continue;
    }
    auto close = text.find('}', i);
    if (close == std::string_view::npos)
      throw SettingsError(fmt::format("{}: line {}: `{{` without a closing `}}`", where, line));
    auto name = text.substr(i + 1, close - i - 1);
    auto it = entries_.find(name);
    if (it == entries_.end() || it->second.def->type == SettingType::text ||
        it->second.def->type == SettingType::rules)
      throw SettingsError(
          fmt::format("{}: line {}: unknown placeholder `{{{}}}`", where, line, name));
    out += value_text(it->second);
    i = close;
  }
  return out;
}

}  // namespace zipfab::profiles

// RodMaterial: one rod profile read and checked, every key located by file and line.
#include "profiles/rod_material.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <string_view>
#include <vector>

#include "core/closest_name.hpp"
#include "core/input_error.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::profiles {

namespace {

constexpr std::array<std::string_view, 4> kKeys = {"name", "E_GPa", "G_GPa", "yield_MPa"};

YAML::Node read_root(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw InputError(fmt::format("{}: cannot read the file", file));
  } catch (const YAML::Exception& error) {
    throw InputError(
        fmt::format("{}:{}: not valid YAML: {}", file, error.mark.line + 1, error.msg));
  }
  if (!root.IsMap())
    throw InputError(
        fmt::format("{}:{}: a rod profile is a mapping of name, E_GPa, G_GPa and "
                    "yield_MPa",
                    file, root.Mark().line + 1));
  return root;
}

void check_keys(const YAML::Node& root, const std::string& file) {
  const std::vector<std::string_view> known(kKeys.begin(), kKeys.end());
  for (const auto& item : root) {
    const std::string key = item.first.Scalar();
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    const std::string best = closest_name(key, known);
    throw InputError(
        fmt::format("{}:{}: {}: not a rod profile key{} (keys: name, E_GPa, G_GPa, "
                    "yield_MPa)",
                    file, item.first.Mark().line + 1, key,
                    best.empty() ? "" : fmt::format(" (did you mean `{}`?)", best)));
  }
}

double positive(const YAML::Node& root, std::string_view key, const std::string& file) {
  const YAML::Node value = root[std::string(key)];
  if (!value)
    throw InputError(
        fmt::format("{}: {}: missing (a rod profile needs name, E_GPa, G_GPa and "
                    "yield_MPa)",
                    file, key));
  const std::string where = fmt::format("{}:{}: {}", file, value.Mark().line + 1, key);
  double number = 0;
  try {
    number = value.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(fmt::format("{}: '{}' is not a number", where,
                                 value.IsScalar() ? value.Scalar() : std::string("a list")));
  }
  if (!std::isfinite(number) || number <= 0)
    throw InputError(fmt::format("{}: {} is not a positive number", where, value.Scalar()));
  return number;
}

}  // namespace

RodMaterial RodMaterial::read(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root = read_root(file);
  check_keys(root, file);
  RodMaterial material;
  material.file = path;
  const YAML::Node name = root["name"];
  material.name = name && name.IsScalar() ? name.Scalar() : path.stem().string();
  material.E_MPa = positive(root, "E_GPa", file) * 1000;
  material.G_MPa = positive(root, "G_GPa", file) * 1000;
  material.yield_MPa = positive(root, "yield_MPa", file);
  // Isotropic metals have 0 < ν < 0.5 (steel 0.26..0.30): outside it, a modulus is in the wrong
  // unit or the two are swapped.
  const double nu = material.poisson_ratio();
  if (!(nu > 0 && nu < 0.5))
    throw InputError(fmt::format(
        "{}:{}: G_GPa: E {} GPa and G {} GPa give a Poisson's ratio of {:.2f}, but a metal's is "
        "between 0 and 0.5 (steel: E 200, G 79.3); is a modulus in MPa, or are they swapped?",
        file, root["G_GPa"].Mark().line + 1, material.E_MPa / 1000, material.G_MPa / 1000, nu));
  if (material.yield_MPa > material.E_MPa / 50)
    throw InputError(fmt::format(
        "{}:{}: yield_MPa: {} MPa is more than E/50 ({} GPa): is it in "
        "the wrong unit?",
        file, root["yield_MPa"].Mark().line + 1, material.yield_MPa, material.E_MPa / 1000));
  return material;
}

RodMaterial RodMaterial::find(const ProfileLoader& loader, const std::string& name_or_file) {
  return read(loader.resolve("rod", name_or_file));
}

}  // namespace zipfab::profiles

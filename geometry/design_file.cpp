#include "geometry/design_file.hpp"

#include <fmt/format.h>

#include <set>

#include "geometry/design_reader.hpp"
#include "geometry/text_file.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::geometry {

namespace {

// A design's name names its output files and the layout: no path separators or controls.
std::string checked_name(const std::string& name, const std::string& where) {
  for (char c : name)
    if (c == '/' || c == '\\' || static_cast<unsigned char>(c) < 32)
      throw DesignError(
          fmt::format("{}: name: must not contain '/', '\\' or control characters", where));
  return name;
}

std::string& profile_field(DesignHeader& header, const std::string& key) {
  return key == "printer" ? header.printer : key == "material" ? header.material : header.mesh;
}

}  // namespace

const std::vector<std::string>& DesignHeader::keys() {
  static const std::vector<std::string> keys = {"zipfab",   "kind", "name", "printer",
                                                "material", "mesh", "set"};
  return keys;
}

DesignFile DesignFile::load(const std::string& path, const DesignKindRegistry& kinds) {
  const auto text = read_text_file(path);
  if (!text) throw DesignError(fmt::format("{}: cannot read the design file", path));
  DesignFile design = parse(*text, path, kinds);
  design.header_.base_dir = std::filesystem::absolute(path).parent_path();
  return design;
}

DesignFile DesignFile::parse(const std::string& text, const std::string& source,
                             const DesignKindRegistry& kinds) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& error) {
    throw DesignError(
        fmt::format("{}:{}: not valid YAML: {}", source, error.mark.line + 1, error.msg));
  }
  if (!root.IsMap()) throw DesignError(fmt::format("{}: a design file is a YAML map", source));
  const DesignReader reader(source, root);

  DesignFile design;
  DesignHeader& header = design.header_;
  header.source = source;
  header.base_dir = std::filesystem::current_path();
  if (auto node = reader.required("zipfab"); !node.IsScalar() || node.Scalar() != "1")
    reader.fail(node, "zipfab",
                fmt::format("unsupported design file version '{}' (this zipfab reads 1)",
                            node.IsScalar() ? node.Scalar() : std::string("?")));
  {
    auto node = reader.required("kind");
    header.kind = reader.text(node, "kind");
    design.kind_ = kinds.find(header.kind);
    if (!design.kind_)
      reader.fail(node, "kind",
                  fmt::format("unknown kind '{}' (known: {})", header.kind, kinds.names_text()));
  }
  const DesignKind& kind = *design.kind_;
  std::set<std::string> known(DesignHeader::keys().begin(), DesignHeader::keys().end());
  for (const auto& key : kind.body_keys()) known.insert(key);
  reader.reject_unknown(root, "", known);

  header.name =
      checked_name(reader.text(reader.required("name"), "name"), reader.where(root["name"]));
  const ProfileNeeds needs = kind.profile_needs();
  for (auto [key, needed] :
       {std::pair{"printer", needs.printer}, std::pair{"material", needs.material},
        std::pair{"mesh", needs.mesh}}) {
    if (auto node = root[key])
      profile_field(header, key) = reader.text(node, key);
    else if (needed)
      reader.missing(key);
  }
  if (auto node = root["set"]) {
    if (!node.IsMap()) reader.fail(node, "set", "expected a map of setting: value");
    for (const auto& item : node) {
      const std::string key = item.first.Scalar();
      if (!item.second.IsScalar() && !item.second.IsNull())
        reader.fail(item.second, "set." + key, "expected a single value");
      header.overrides.push_back(key + "=" + (item.second.IsNull() ? "" : item.second.Scalar()));
    }
  }
  design.body_ = kind.parse(reader, header);
  design.body_->validate();
  return design;
}

void DesignFile::apply_set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw DesignError(fmt::format("--set '{}': expected key=value", assignment));
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  const bool header_key = key == "name" || key == "printer" || key == "material" || key == "mesh";
  if (header_key && value.empty()) throw DesignError(fmt::format("--set {}: empty value", key));
  try {
    if (key == "name") {
      header_.name = checked_name(value, "--set name=" + value);
    } else if (header_key) {
      profile_field(header_, key) = value;
    } else if (body_->apply_set(key, value)) {
      body_->validate();
    } else {
      header_.overrides.push_back(assignment);
    }
  } catch (const DesignError& error) {
    const std::string what = error.what();
    if (what.rfind("--set", 0) == 0) throw;
    throw DesignError(fmt::format("--set {}: {}", assignment, what));
  }
}

profiles::Settings DesignFile::settings(const profiles::ProfileLoader& loader) const {
  const DesignHeader& h = header_;
  for (auto [key, value] : {std::pair{"printer", h.printer}, std::pair{"material", h.material},
                            std::pair{"mesh", h.mesh}}) {
    if (value.empty()) continue;
    try {
      loader.resolve(key, value);
    } catch (const InputError& error) {
      throw DesignError(fmt::format("{}: {}: {}", h.source, key, error.what()));
    }
  }
  try {
    return loader.load({h.printer, h.material, h.mesh, h.overrides});
  } catch (const DesignError&) {
    throw;
  } catch (const InputError& error) {
    throw DesignError(fmt::format("{}: {}", h.source, error.what()));
  }
}

DesignBuild DesignFile::build(const profiles::ProfileLoader& loader) const {
  return kind_->build(*this, settings(loader), loader);
}

}  // namespace zipfab::geometry

// DesignFile: a design file (version 1) as parsed: the common header every kind shares, the
// kind it names and that kind's body; --set and the profiles it loads.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "geometry/design_error.hpp"
#include "geometry/design_kind.hpp"
#include "geometry/design_kind_registry.hpp"

namespace zipfab::profiles {
class ProfileLoader;
}

namespace zipfab::geometry {

// The keys every design file has: zipfab, kind, name, printer, material, mesh, set.
struct DesignHeader {
  std::string source;  // the file it came from, named in every message
  std::string kind;
  std::string name;     // no '/', '\' or control characters: it names files
  std::string printer;  // profile names or YAML paths; empty: not given
  std::string material;
  std::string mesh;
  std::vector<std::string> overrides;  // setting overrides "key=value": `set:` then --set
  // Where the body's relative file names (a scaffold's mesh) are found: the design file's
  // directory (load), the working directory (parse), or what the caller sets (zipfabd: the
  // directory the design was submitted from, not its copy in the job's input/).
  std::filesystem::path base_dir;

  static const std::vector<std::string>& keys();
};

class DesignFile {
 public:
  // Reads and parses a design file; DesignError "file:line: key: why". An unknown kind names
  // the known ones.
  static DesignFile load(const std::string& path,
                         const DesignKindRegistry& kinds = DesignKindRegistry::installed());
  // Parses text; `source` names it in messages.
  static DesignFile parse(const std::string& text, const std::string& source,
                          const DesignKindRegistry& kinds = DesignKindRegistry::installed());

  // --set key=value: `name`, `printer`, `material`, `mesh`, a key of the kind's body, or else a
  // setting override. Re-validates; DesignError "--set key=value: why".
  void apply_set(const std::string& assignment);
  void set_base_dir(std::filesystem::path dir) { header_.base_dir = std::move(dir); }

  // The header's profiles (each must exist) layered with its overrides; DesignError naming the
  // file and the key at fault.
  profiles::Settings settings(const profiles::ProfileLoader& loader) const;
  // The kind's build of this design with settings(loader).
  DesignBuild build(const profiles::ProfileLoader& loader) const;

  const DesignHeader& header() const { return header_; }
  const DesignKind& kind() const { return *kind_; }
  template <typename Body>
  const Body& body() const {
    return dynamic_cast<const Body&>(*body_);
  }

 private:
  DesignHeader header_;
  const DesignKind* kind_ = nullptr;
  std::unique_ptr<DesignBody> body_;
};

}  // namespace zipfab::geometry

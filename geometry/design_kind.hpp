// DesignKind: one kind of design file (`kind:` in its YAML): the keys of its body, how it parses
// them, and the build (prints, artifacts, manifest) it makes of a parsed design.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "geometry/design_build.hpp"

namespace zipfab::profiles {
class ProfileLoader;
}

namespace zipfab::geometry {

class DesignFile;
class DesignReader;
struct DesignHeader;

// Which profiles of the common header a kind needs (missing ones are errors).
struct ProfileNeeds {
  bool printer = true;
  bool material = true;
  bool mesh = false;
};

// A kind's part of a design file, parsed by the kind.
class DesignBody {
 public:
  virtual ~DesignBody() = default;
  // --set KEY=VALUE for one of the body's keys: applies it and returns true (DesignError for a
  // value it cannot take); false when KEY is not the body's (it is then a setting override).
  virtual bool apply_set(const std::string& key, const std::string& value) = 0;
  // Checks the body as a whole (after parsing and after every --set); DesignError naming the key.
  virtual void validate() const = 0;
};

class DesignKind {
 public:
  virtual ~DesignKind() = default;
  virtual std::string name() const = 0;         // the YAML `kind:` value, "structcurve"
  virtual std::string description() const = 0;  // one line for help texts
  virtual ProfileNeeds profile_needs() const = 0;
  // The top-level keys of the body (besides the common header's); any other key is an error.
  virtual std::vector<std::string> body_keys() const = 0;
  // The body keys --set may change (for help texts and docs).
  virtual std::vector<std::string> set_keys() const = 0;
  // Reads the body from the file (the header is parsed already): DesignError "file:line: key:
  // why" on the first problem.
  virtual std::unique_ptr<DesignBody> parse(const DesignReader& reader,
                                            const DesignHeader& header) const = 0;
  // The design's build. `settings` are the header's profiles and overrides (DesignFile::
  // settings); each print takes them as they are or changes them. `loader` finds the kind's own
  // profiles (a scaffold's rod material). DesignError (or another InputError) for a design that
  // cannot be made, naming the file and what is at fault.
  virtual DesignBuild build(const DesignFile& design, const profiles::Settings& settings,
                            const profiles::ProfileLoader& loader) const = 0;
};

}  // namespace zipfab::geometry

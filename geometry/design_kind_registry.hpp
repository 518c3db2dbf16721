// DesignKindRegistry: the design kinds a program knows, by their YAML `kind:` name.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/design_kind.hpp"

namespace zipfab::geometry {

class DesignKindRegistry {
 public:
  // The registry the CLI, the daemon and the bench read: the built-in kinds (design_kinds.cpp)
  // and any a program adds at its start, before it starts threads (the tests' kinds).
  static DesignKindRegistry& installed();

  // std::logic_error when a kind of that name is there already.
  void add(std::unique_ptr<DesignKind> kind);
  const DesignKind* find(std::string_view name) const;  // nullptr if unknown
  std::vector<std::string> names() const;               // sorted
  std::string names_text() const;                       // "boxes, structcurve"

 private:
  std::vector<std::unique_ptr<DesignKind>> kinds_;
};

// One line per built-in kind (geometry/design_kinds.cpp): the only generic file that names them.
void add_builtin_design_kinds(DesignKindRegistry& registry);

}  // namespace zipfab::geometry

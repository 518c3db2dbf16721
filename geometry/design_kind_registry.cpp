#include "geometry/design_kind_registry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace zipfab::geometry {

DesignKindRegistry& DesignKindRegistry::installed() {
  static DesignKindRegistry registry = [] {
    DesignKindRegistry kinds;
    add_builtin_design_kinds(kinds);
    return kinds;
  }();
  return registry;
}

void DesignKindRegistry::add(std::unique_ptr<DesignKind> kind) {
  if (find(kind->name()))
    throw std::logic_error(fmt::format("design kind '{}' is registered twice", kind->name()));
  kinds_.push_back(std::move(kind));
}

const DesignKind* DesignKindRegistry::find(std::string_view name) const {
  for (const auto& kind : kinds_)
    if (kind->name() == name) return kind.get();
  return nullptr;
}

std::vector<std::string> DesignKindRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& kind : kinds_) out.push_back(kind->name());
  std::sort(out.begin(), out.end());
  return out;
}

std::string DesignKindRegistry::names_text() const {
  std::string out;
  for (const auto& name : names()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace zipfab::geometry

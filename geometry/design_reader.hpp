// DesignReader: located reading of a design file's YAML, for its header and for each kind's
// body: every problem is a DesignError "file:line: key: why".
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "geometry/design_error.hpp"

namespace zipfab::geometry {

class DesignReader {
 public:
  DesignReader(std::string source, YAML::Node root)
      : source_(std::move(source)), root_(std::move(root)) {}

  const std::string& source() const { return source_; }
  const YAML::Node& root() const { return root_; }

  // 1-based line of a node (0 if unknown) and "file:line" (or "file").
  static int line_of(const YAML::Node& node);
  std::string where(const YAML::Node& node) const;

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& why) const;
  // "file: key: missing (required)" for a key that is not there (it has no line).
  [[noreturn]] void missing(const std::string& key, const std::string& what = {}) const;
  // A top-level key of the file, or missing(key).
  YAML::Node required(const std::string& key) const;

  double real(const YAML::Node& node, const std::string& key) const;       // finite
  std::string text(const YAML::Node& node, const std::string& key) const;  // non-empty scalar
  // A whole number in [low, high]: "file:line: key: 2.5 is not a whole number in 1 … 3".
  int integer(const YAML::Node& node, const std::string& key, int low, int high) const;
  bool flag(const YAML::Node& node, const std::string& key) const;  // true/false, yes/no, on/off
  // Fails on the first key of `map` not in `known`, listing the known ones.
  void reject_unknown(const YAML::Node& map, const std::string& prefix,
                      const std::set<std::string>& known) const;

  // The value of --set KEY=TEXT as a finite number; DesignError naming the key.
  static double real_text(const std::string& text, const std::string& key);
  // The same for a whole number in [low, high], and for a flag as YAML reads one.
  static int integer_text(const std::string& text, const std::string& key, int low, int high);
  static bool flag_text(const std::string& text, const std::string& key);

 private:
  std::string source_;
  YAML::Node root_;
};

}  // namespace zipfab::geometry

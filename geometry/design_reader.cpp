#include "geometry/design_reader.hpp"

#include <fmt/format.h>

#include <cmath>

namespace zipfab::geometry {

int DesignReader::line_of(const YAML::Node& node) {
  const auto mark = node.Mark();
  return mark.line < 0 ? 0 : mark.line + 1;
}

std::string DesignReader::where(const YAML::Node& node) const {
  const int line = line_of(node);
  return line > 0 ? fmt::format("{}:{}", source_, line) : source_;
}

void DesignReader::fail(const YAML::Node& node, const std::string& key,
                        const std::string& why) const {
  throw DesignError(fmt::format("{}: {}: {}", where(node), key, why));
}

void DesignReader::missing(const std::string& key, const std::string& what) const {
  throw DesignError(fmt::format("{}: {}: missing (required){}", source_, key,
                                what.empty() ? std::string() : ": " + what));
}

YAML::Node DesignReader::required(const std::string& key) const {
  YAML::Node node = root_[key];
  if (!node) missing(key);
  return node;
}

double DesignReader::real(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "expected a number");
  double value = 0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(node, key, fmt::format("'{}' is not a number", node.Scalar()));
  }
  if (!std::isfinite(value)) fail(node, key, fmt::format("'{}' is not finite", node.Scalar()));
  return value;
}

std::string DesignReader::text(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar() || node.Scalar().empty()) fail(node, key, "expected a non-empty text");
  return node.Scalar();
}

namespace {

bool whole_in(double value, int low, int high) {
  return value == std::floor(value) && value >= low && value <= high;
}

}  // namespace

int DesignReader::integer(const YAML::Node& node, const std::string& key, int low, int high) const {
  const double value = real(node, key);
  if (!whole_in(value, low, high))
    fail(node, key, fmt::format("{} is not a whole number in {} … {}", value, low, high));
  return static_cast<int>(value);
}

bool DesignReader::flag(const YAML::Node& node, const std::string& key) const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value))
    fail(node, key, "expected true or false");
  return value;
}

void DesignReader::reject_unknown(const YAML::Node& map, const std::string& prefix,
                                  const std::set<std::string>& known) const {
  for (const auto& item : map) {
    const std::string key = item.first.Scalar();
    if (!known.contains(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(item.first, prefix + key, fmt::format("unknown key (known: {})", list));
    }
  }
}

double DesignReader::real_text(const std::string& text, const std::string& key) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(value))
    throw DesignError(fmt::format("--set {}: '{}' is not a finite number", key, text));
  return value;
}

int DesignReader::integer_text(const std::string& text, const std::string& key, int low, int high) {
  const double value = real_text(text, key);
  if (!whole_in(value, low, high))
    throw DesignError(
        fmt::format("--set {}: {} is not a whole number in {} … {}", key, value, low, high));
  return static_cast<int>(value);
}

bool DesignReader::flag_text(const std::string& text, const std::string& key) {
  bool value = false;
  if (!YAML::convert<bool>::decode(YAML::Node(text), value))
    throw DesignError(fmt::format("--set {}: expected true or false", key));
  return value;
}

}  // namespace zipfab::geometry

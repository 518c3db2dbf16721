#include "core/closest_name.hpp"

#include <algorithm>

namespace zipfab {

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string closest_name(std::string_view key, const std::vector<std::string_view>& names) {
  std::string_view best;
  std::size_t best_distance = 4;
  for (auto name : names) {
    // The length difference bounds the distance from below: a 1 MB key costs nothing.
    const std::size_t longer = std::max(key.size(), name.size());
    if (longer - std::min(key.size(), name.size()) >= best_distance) continue;
    auto d = edit_distance(key, name);
    if (d < best_distance) best_distance = d, best = name;
  }
  return std::string(best);
}

}  // namespace zipfab

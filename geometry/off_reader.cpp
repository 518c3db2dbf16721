#include "geometry/off_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string_view>
#include <vector>

#include "geometry/mesh_check.hpp"
#include "geometry/soup_builder.hpp"
#include "geometry/text_file.hpp"

namespace zipfab::geometry {

namespace {

// The data lines of a text file: comments (#) and blank lines skipped, numbered for messages.
class Lines {
 public:
  Lines(std::string path, std::string text) : path_(std::move(path)), text_(std::move(text)) {}

  // The next data line's numbers and words, or false at the end.
  bool next(std::vector<std::string>& tokens) {
    while (at_ < text_.size()) {
      const auto end = std::min(text_.find('\n', at_), text_.size());
      std::string_view line(text_.data() + at_, end - at_);
      at_ = end + 1;
      ++number_;
      if (const auto hash = line.find('#'); hash != std::string_view::npos)
        line = line.substr(0, hash);
      tokens.clear();
      std::istringstream words{std::string(line)};
      for (std::string word; words >> word;) tokens.push_back(word);
      if (!tokens.empty()) return true;
    }
    return false;
  }
  // Lines left, an upper bound on the points and facets still to come.
  std::size_t left() const {
    return at_ >= text_.size() ? 0
                               : static_cast<std::size_t>(std::count(
                                     text_.begin() + static_cast<long>(at_), text_.end(), '\n')) +
                                     1;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw MeshError(fmt::format("{}:{}: {}", path_, number_, what));
  }
  double real(const std::string& token) const {
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') fail(fmt::format("'{}' is not a number", token));
    return value;
  }
  std::size_t count(const std::string& token) const {
    const double value = real(token);
    if (value < 0 || value != std::floor(value) || value > 4e9)
      fail(fmt::format("'{}' is not a count", token));
    return static_cast<std::size_t>(value);
  }

 private:
  std::string path_;
  std::string text_;
  std::size_t at_ = 0;
  std::size_t number_ = 0;
};

std::string file_text(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) throw MeshError(fmt::format("{}: cannot open", path));
  return std::move(*text);
}

}  // namespace

TriangleMesh OffReader::read(const std::string& path) {
  Lines lines(path, file_text(path));
  std::vector<std::string> t;
  if (!lines.next(t) || t[0].size() < 3 || t[0].compare(t[0].size() - 3, 3, "OFF") != 0)
    throw MeshError(fmt::format("{}: not an OFF file (it must start with OFF)", path));
  if (std::find(t.begin(), t.end(), "BINARY") != t.end())
    lines.fail("binary OFF is not read: save it as ASCII OFF, STL or 3MF");
  if (t.size() == 1 && !lines.next(t)) lines.fail("the point and facet counts are missing");
  if (t[0].find("OFF") != std::string::npos) t.erase(t.begin());
  if (t.size() < 2) lines.fail("the point and facet counts are missing");
  const std::size_t points = lines.count(t[0]), facets = lines.count(t[1]);
  if (points + facets > lines.left())
    lines.fail(fmt::format("the header says {} points and {} facets, the file has {} lines left",
                           points, facets, lines.left()));
  SoupBuilder soup(path);
  soup.reserve(points, facets);
  for (std::size_t i = 0; i < points; ++i) {
    if (!lines.next(t) || t.size() < 3) lines.fail(fmt::format("point {}: x y z expected", i + 1));
    soup.add_point(lines.real(t[0]), lines.real(t[1]), lines.real(t[2]));
  }
  std::vector<std::size_t> corners;
  for (std::size_t f = 0; f < facets; ++f) {
    if (!lines.next(t)) lines.fail(fmt::format("facet {} is missing", f + 1));
    const std::size_t n = lines.count(t[0]);
    if (n + 1 > t.size())
      lines.fail(fmt::format("facet {} says {} corners and gives {}", f + 1, n, t.size() - 1));
    corners.clear();
    for (std::size_t k = 1; k <= n; ++k) corners.push_back(lines.count(t[k]));
    soup.add_polygon(corners, f + 1);
  }
  if (facets == 0) throw MeshError(fmt::format("{}: empty mesh: it has no facets", path));
  return soup.take();
}

}  // namespace zipfab::geometry

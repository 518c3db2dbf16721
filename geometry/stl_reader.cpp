#include "geometry/stl_reader.hpp"

#include <fmt/format.h>

#include <sys/stat.h>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string_view>
#include <vector>

namespace zipfab::geometry {

namespace {

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// Exact welding: an open-addressing hash table on the float bits of each vertex.
class VertexWelder {
 public:
  VertexWelder(TriangleMesh& mesh, std::size_t expected_vertices) : mesh_(mesh) {
    std::size_t size = 1024;
    while (size < expected_vertices * 2) size *= 2;
    table_.assign(size, empty_slot);
    keys_.reserve(expected_vertices);
  }

  std::uint32_t index_of(std::array<float, 3> p) {
    for (auto& c : p) {
      if (c == 0.0f) c = 0.0f;  // -0 and +0 are one point
    }
    std::array<std::uint32_t, 3> bits;
    std::memcpy(bits.data(), p.data(), sizeof bits);
    std::size_t mask = table_.size() - 1;
    std::size_t slot = hash(bits) & mask;
    while (table_[slot] != empty_slot) {
      if (keys_[table_[slot]] == bits) return table_[slot];
      slot = (slot + 1) & mask;
    }
    const auto index = static_cast<std::uint32_t>(keys_.size());
    keys_.push_back(bits);
    table_[slot] = index;
    mesh_.add_vertex({p[0], p[1], p[2]});
    if (keys_.size() * 2 > table_.size()) grow();
    return index;
  }

 private:
  static constexpr std::uint32_t empty_slot = 0xffffffffu;

  static std::size_t hash(const std::array<std::uint32_t, 3>& bits) {
    std::uint64_t h = (std::uint64_t{bits[0]} << 32 | bits[1]) * 0x9e3779b97f4a7c15ull;
    h ^= (h >> 29) + std::uint64_t{bits[2]} * 0xbf58476d1ce4e5b9ull;
    h ^= h >> 32;
    return static_cast<std::size_t>(h);
  }

  void grow() {
    std::vector<std::uint32_t> table(table_.size() * 2, empty_slot);
    const std::size_t mask = table.size() - 1;
    for (std::uint32_t i = 0; i < keys_.size(); ++i) {
      std::size_t slot = hash(keys_[i]) & mask;
      while (table[slot] != empty_slot) slot = (slot + 1) & mask;
      table[slot] = i;
    }
    table_.swap(table);
  }

  TriangleMesh& mesh_;
  std::vector<std::uint32_t> table_;
  std::vector<std::array<std::uint32_t, 3>> keys_;
};

bool finite(const std::array<float, 3>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

TriangleMesh read_binary(std::FILE* file, const std::string& path, std::uint32_t count) {
  TriangleMesh mesh(path);
  mesh.reserve(count / 2 + 8, count);
  VertexWelder welder(mesh, count / 2 + 8);
  if (std::fseek(file, 84, SEEK_SET) != 0) throw StlError(fmt::format("{}: cannot seek", path));
  constexpr std::size_t chunk = 4096;
  std::vector<unsigned char> buffer(chunk * 50);
  std::uint32_t done = 0;
  while (done < count) {
    const std::size_t n = std::min<std::size_t>(chunk, count - done);
    if (std::fread(buffer.data(), 50, n, file) != n)
      throw StlError(fmt::format("{}: read error in binary STL at triangle {}", path, done));
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned char* record = buffer.data() + i * 50 + 12;  // skip the normal
      std::array<std::uint32_t, 3> index{};
      for (int k = 0; k < 3; ++k) {
        std::array<float, 3> p;
        std::memcpy(p.data(), record + 12 * k, 12);  // STL is little-endian, as are our hosts
        if (!finite(p))
          throw StlError(
              fmt::format("{}: triangle {} has a non-finite coordinate", path, done + i));
        index[k] = welder.index_of(p);
      }
      mesh.add_triangle(index[0], index[1], index[2]);
    }
    done += static_cast<std::uint32_t>(n);
  }
  return mesh;
}

// Tokens of an ASCII STL, with the line each came from.
class Tokens {
 public:
  Tokens(std::FILE* file, const std::string& path) : file_(file), path_(path) {}
  ~Tokens() { std::free(line_); }
  Tokens(const Tokens&) = delete;
  Tokens& operator=(const Tokens&) = delete;

  // The next token, or empty at the end of the file.
  std::string_view next() {
    for (;;) {
      while (pos_ < len_ && std::isspace(static_cast<unsigned char>(line_[pos_]))) ++pos_;
      if (pos_ < len_) {
        const std::size_t start = pos_;
        while (pos_ < len_ && !std::isspace(static_cast<unsigned char>(line_[pos_]))) ++pos_;
        return {line_ + start, pos_ - start};
      }
      const ssize_t got = ::getline(&line_, &capacity_, file_);
      if (got < 0) return {};
      len_ = static_cast<std::size_t>(got);
      pos_ = 0;
      ++line_number_;
    }
  }
  void skip_rest_of_line() { pos_ = len_; }
  int line() const { return line_number_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw StlError(fmt::format("{}:{}: {}", path_, line_number_, what));
  }

  void expect(std::string_view keyword) {
    const auto token = next();
    if (!equal(token, keyword))
      fail(token.empty() ? fmt::format("unexpected end of file, expected '{}'", keyword)
                         : fmt::format("expected '{}', found '{}'", keyword, token));
  }

  float number() {
    auto token = next();
    if (token.empty()) fail("unexpected end of file, expected a number");
    if (token.front() == '+') token.remove_prefix(1);
    float value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size())
      fail(fmt::format("bad number '{}'", token));
    if (!std::isfinite(value)) fail(fmt::format("non-finite number '{}'", token));
    return value;
  }

  static bool equal(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
    return true;
  }

 private:
  std::FILE* file_;
  const std::string& path_;
  char* line_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t len_ = 0;
  std::size_t pos_ = 0;
  int line_number_ = 0;
};

TriangleMesh read_ascii(std::FILE* file, const std::string& path, std::size_t file_size) {
  if (std::fseek(file, 0, SEEK_SET) != 0) throw StlError(fmt::format("{}: cannot seek", path));
  TriangleMesh mesh(path);
  const std::size_t expected_triangles = file_size / 250 + 8;  // ~250 bytes per ASCII facet
  mesh.reserve(expected_triangles / 2, expected_triangles);
  VertexWelder welder(mesh, expected_triangles / 2);
  Tokens tokens(file, path);
  int solids = 0;
  for (auto token = tokens.next(); !token.empty(); token = tokens.next()) {
    if (!Tokens::equal(token, "solid"))
      tokens.fail(fmt::format("expected 'solid', found '{}'", token));
    ++solids;
    tokens.skip_rest_of_line();  // the solid's name
    for (;;) {
      token = tokens.next();
      if (token.empty()) tokens.fail("unexpected end of file, expected 'endsolid'");
      if (Tokens::equal(token, "endsolid")) {
        tokens.skip_rest_of_line();
        break;
      }
      if (!Tokens::equal(token, "facet"))
        tokens.fail(fmt::format("expected 'facet' or 'endsolid', found '{}'", token));
      tokens.expect("normal");
      for (int k = 0; k < 3; ++k) tokens.number();  // recomputed from the vertices when needed
      tokens.expect("outer");
      tokens.expect("loop");
      std::array<std::uint32_t, 3> index{};
      for (int k = 0; k < 3; ++k) {
        tokens.expect("vertex");
        std::array<float, 3> p;
        for (auto& c : p) c = tokens.number();
        index[k] = welder.index_of(p);
      }
      const auto end_loop = tokens.next();
      if (Tokens::equal(end_loop, "vertex"))
        tokens.fail("facet with more than 3 vertices (only triangles are allowed)");
      if (!Tokens::equal(end_loop, "endloop"))
        tokens.fail(end_loop.empty() ? "unexpected end of file, expected 'endloop'"
                                     : fmt::format("expected 'endloop', found '{}'", end_loop));
      tokens.expect("endfacet");
      mesh.add_triangle(index[0], index[1], index[2]);
    }
  }
  if (solids == 0) throw StlError(fmt::format("{}: empty ASCII STL (no 'solid')", path));
  return mesh;
}

// A binary body is float data: it practically always holds bytes that are not printable text.
bool looks_like_text(const unsigned char* data, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) {
    const unsigned char c = data[i];
    if (!(std::isprint(c) || c == '\n' || c == '\r' || c == '\t')) return false;
  }
  return true;
}

}  // namespace

TriangleMesh StlReader::read(const std::string& path) {
  FilePtr file(std::fopen(path.c_str(), "rb"));
  if (!file) throw StlError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  struct stat info {};
  if (::fstat(::fileno(file.get()), &info) != 0 || !S_ISREG(info.st_mode))
    throw StlError(fmt::format("{}: not a regular file", path));
  const auto size = static_cast<std::size_t>(info.st_size);
  if (size == 0) throw StlError(fmt::format("{}: empty file", path));

  std::array<unsigned char, 84 + 256> head{};
  const std::size_t head_size = std::fread(head.data(), 1, head.size(), file.get());
  const bool starts_solid =
      head_size >= 5 &&
      Tokens::equal(std::string_view(reinterpret_cast<char*>(head.data()), 5), "solid");
  if (head_size >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, head.data() + 80, 4);
    const bool size_matches = size == 84 + 50 * std::uint64_t{count};
    // "solid" + an exact binary size is binary, unless what follows the header is plain text
    // (an ASCII file whose size happens to match).
    if (size_matches &&
        !(starts_solid && looks_like_text(head.data() + 84, head_size - 84) && head_size > 84))
      return read_binary(file.get(), path, count);
    if (!starts_solid)
      throw StlError(fmt::format(
          "{}: not an STL file: it does not start with 'solid' (ASCII) and its size ({} bytes) is "
          "not 84 + 50 × {} bytes for the {} triangles its binary header declares",
          path, size, count, count));
  } else if (!starts_solid) {
    throw StlError(
        fmt::format("{}: not an STL file ({} bytes, shorter than a binary header)", path, size));
  }
  return read_ascii(file.get(), path, size);
}

}  // namespace zipfab::geometry

#include "geometry/ply_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

#include "geometry/mesh_check.hpp"
#include "geometry/soup_builder.hpp"
#include "geometry/text_file.hpp"

namespace zipfab::geometry {

namespace {

enum class Format { ascii, little, big };

struct Property {
  std::string name;
  int size = 0;            // bytes of the scalar (of each item, for a list)
  bool real = false;       // float or double
  bool is_signed = false;  // integers
  bool list = false;
  int count_size = 0;  // bytes of a list's length
  bool count_signed = false;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

// Size and kind of a PLY scalar type name, or size 0.
Property scalar(const std::string& type) {
  if (type == "char" || type == "int8") return {"", 1, false, true};
  if (type == "uchar" || type == "uint8") return {"", 1, false, false};
  if (type == "short" || type == "int16") return {"", 2, false, true};
  if (type == "ushort" || type == "uint16") return {"", 2, false, false};
  if (type == "int" || type == "int32") return {"", 4, false, true};
  if (type == "uint" || type == "uint32") return {"", 4, false, false};
  if (type == "float" || type == "float32") return {"", 4, true, true};
  if (type == "double" || type == "float64") return {"", 8, true, true};
  return {};
}

class Body {
 public:
  Body(std::string path, const std::string& text, std::size_t at, Format format)
      : path_(std::move(path)), text_(text), at_(at), format_(format) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw MeshError(fmt::format("{}: byte {}: {}", path_, at_, what));
  }
  std::size_t left() const { return text_.size() - at_; }
  // The least bytes one value can take: an ASCII digit and a space, or the binary size.
  std::size_t least(int size) const { return format_ == Format::ascii ? 2 : size; }

  double value(int size, bool real, bool is_signed) {
    if (format_ == Format::ascii) return ascii_value();
    if (left() < static_cast<std::size_t>(size)) fail("the file ends inside an element");
    unsigned char bytes[8];
    std::memcpy(bytes, text_.data() + at_, size);
    at_ += size;
    const bool swap = (format_ == Format::big) == (std::endian::native == std::endian::little);
    if (swap)
      for (int i = 0; i < size / 2; ++i) std::swap(bytes[i], bytes[size - 1 - i]);
    if (real && size == 4) {
      float f = 0;
      std::memcpy(&f, bytes, 4);
      return f;
    }
    if (real) {
      double d = 0;
      std::memcpy(&d, bytes, 8);
      return d;
    }
    std::uint64_t u = 0;
    std::memcpy(&u, bytes, size);  // little endian now (on this host)
    if (is_signed && size < 8 && (u >> (8 * size - 1)) != 0) u |= ~std::uint64_t{0} << (8 * size);
    return is_signed ? static_cast<double>(static_cast<std::int64_t>(u)) : static_cast<double>(u);
  }

  std::size_t count(int size, bool is_signed, std::size_t at_most) {
    const double v = value(size, false, is_signed);
    if (v < 0 || v != std::floor(v) || v > static_cast<double>(at_most))
      fail(fmt::format("{} is not a count or index the file can hold", v));
    return static_cast<std::size_t>(v);
  }

 private:
  double ascii_value() {
    while (at_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[at_]))) ++at_;
    if (at_ >= text_.size()) fail("the file ends inside an element");
    char* end = nullptr;
    const double v = std::strtod(text_.c_str() + at_, &end);
    if (end == text_.c_str() + at_) fail("a number is expected");
    at_ = static_cast<std::size_t>(end - text_.c_str());
    return v;
  }

  std::string path_;
  const std::string& text_;
  std::size_t at_;
  Format format_;
};

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  std::size_t body = 0;  // byte where the elements start
};

Header parse_header(const std::string& path, const std::string& text) {
  auto fail = [&](int line, const std::string& what) {
    throw MeshError(fmt::format("{}:{}: {}", path, line, what));
  };
  if (text.compare(0, 3, "ply") != 0)
    throw MeshError(fmt::format("{}: not a PLY file (it must start with ply)", path));
  Header header;
  std::size_t at = 0;
  bool format_seen = false;
  for (int line = 1; line <= 10000; ++line) {
    const auto end = text.find('\n', at);
    if (end == std::string::npos) fail(line, "the header has no end_header");
    std::istringstream words(text.substr(at, end - at));
    at = end + 1;
    std::string word;
    words >> word;
    if (word == "end_header") {
      if (!format_seen) fail(line, "the header has no format line");
      header.body = at;
      return header;
    }
    if (word == "format") {
      std::string name;
      words >> name;
      if (name == "ascii")
        header.format = Format::ascii;
      else if (name == "binary_little_endian")
        header.format = Format::little;
      else if (name == "binary_big_endian")
        header.format = Format::big;
      else
        fail(line, fmt::format("unknown format '{}'", name));
      format_seen = true;
    } else if (word == "element") {
      Element element;
      double count = -1;
      words >> element.name >> count;
      // Checked against the file's size before the body is read; here only against a count.
      if (!words || count < 0 || count != std::floor(count) || count > 1e15)
        fail(line, "element NAME COUNT expected");
      element.count = static_cast<std::size_t>(count);
      header.elements.push_back(element);
    } else if (word == "property") {
      if (header.elements.empty()) fail(line, "a property before any element");
      std::string type;
      words >> type;
      Property property;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        property = scalar(item_type);
        property.list = true;
        const Property counter = scalar(count_type);
        if (counter.real || counter.size == 0)
          fail(line, "a list's length must be an integer type");
        property.count_size = counter.size;
        property.count_signed = counter.is_signed;
      } else {
        property = scalar(type);
      }
      words >> property.name;
      if (property.size == 0 || property.name.empty())
        fail(line, fmt::format("unknown property type '{}'", type));
      header.elements.back().properties.push_back(property);
    } else if (word != "comment" && word != "obj_info" && !word.empty() && word != "ply") {
      fail(line, fmt::format("unknown header line '{}'", word));
    }
  }
  throw MeshError(fmt::format("{}: the header has no end_header in 10000 lines", path));
}

// A vertex element without x, y and z would make points of nothing; refuse it by name.
void require_xyz(const std::string& path, const Element& element) {
  for (const char* axis : {"x", "y", "z"}) {
    const bool found = std::any_of(element.properties.begin(), element.properties.end(),
                                   [&](const Property& p) { return !p.list && p.name == axis; });
    if (!found && element.count > 0)
      throw MeshError(
          fmt::format("{}: the vertex element has no scalar property '{}'", path, axis));
  }
}

std::string file_text(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) throw MeshError(fmt::format("{}: cannot open", path));
  return std::move(*text);
}

}  // namespace

TriangleMesh PlyReader::read(const std::string& path) {
  const std::string text = file_text(path);
  const Header header = parse_header(path, text);
  Body body(path, text, header.body, header.format);
  SoupBuilder soup(path);
  std::vector<std::size_t> corners;
  std::size_t facets = 0;
  for (const auto& element : header.elements) {
    const bool vertex = element.name == "vertex", face = element.name == "face";
    if (vertex) require_xyz(path, element);
    // An element without properties takes no bytes: skip it rather than count to its count.
    if (element.properties.empty()) continue;
    std::size_t least = 0;
    for (const auto& p : element.properties) least += body.least(p.list ? p.count_size : p.size);
    if (element.count > body.left() / least)
      body.fail(fmt::format("the header says {} {} elements; {} bytes cannot hold them",
                            element.count, element.name, body.left()));
    for (std::size_t i = 0; i < element.count; ++i) {
      double xyz[3] = {0, 0, 0};
      bool face_list_read = false;
      for (const auto& p : element.properties) {
        if (!p.list) {
          const double v = body.value(p.size, p.real, p.is_signed);
          if (vertex && p.name.size() == 1 && p.name[0] >= 'x' && p.name[0] <= 'z')
            xyz[p.name[0] - 'x'] = v;
          continue;
        }
        const std::size_t n =
            body.count(p.count_size, p.count_signed, body.left() / body.least(p.size));
        const bool keep = face && !face_list_read && !p.real;
        if (keep) corners.clear();
        for (std::size_t k = 0; k < n; ++k) {
          const double v = body.value(p.size, p.real, p.is_signed);
          if (keep) {
            if (v < 0 || v != std::floor(v) || v >= 4294967296.0)
              body.fail(fmt::format("{} is not a point's index", v));
            corners.push_back(static_cast<std::size_t>(v));
          }
        }
        if (keep) {
          soup.add_polygon(corners, ++facets);
          face_list_read = true;
        }
      }
      if (vertex) soup.add_point(xyz[0], xyz[1], xyz[2]);
    }
  }
  if (facets == 0) throw MeshError(fmt::format("{}: empty mesh: it has no faces", path));
  return soup.take();
}

}  // namespace zipfab::geometry

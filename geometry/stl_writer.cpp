#include "geometry/stl_writer.hpp"

#include <fmt/format.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

namespace zipfab::geometry {

namespace {

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

std::array<float, 3> unit_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
  const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
  const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
  const double length = std::sqrt(nx * nx + ny * ny + nz * nz);
  if (length == 0) return {0, 0, 0};
  return {static_cast<float>(nx / length), static_cast<float>(ny / length),
          static_cast<float>(nz / length)};
}

FilePtr open_for_writing(const std::string& path) {
  FilePtr file(std::fopen(path.c_str(), "wb"));
  if (!file)
    throw std::runtime_error(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
  return file;
}

void finish(FilePtr file, const std::string& path) {
  const bool failed = std::ferror(file.get()) != 0;
  if (std::fclose(file.release()) != 0 || failed)
    throw std::runtime_error(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
}

}  // namespace

void StlWriter::write_binary(const TriangleMesh& mesh, const std::string& path) {
  FilePtr file = open_for_writing(path);
  std::array<char, 80> header{};
  const char text[] = "binary STL written by zipfab";  // must not start with "solid"
  std::memcpy(header.data(), text, sizeof text - 1);
  std::fwrite(header.data(), 1, header.size(), file.get());
  const auto count = static_cast<std::uint32_t>(mesh.triangle_count());
  std::fwrite(&count, 4, 1, file.get());
  std::vector<unsigned char> buffer;
  buffer.reserve(50 * 4096);
  const auto& v = mesh.vertices();
  for (const auto& tri : mesh.triangles()) {
    std::array<float, 12> record;
    const auto n = unit_normal(v[tri[0]], v[tri[1]], v[tri[2]]);
    std::copy(n.begin(), n.end(), record.begin());
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = v[tri[k]];
      record[3 + 3 * k] = static_cast<float>(p.x);
      record[4 + 3 * k] = static_cast<float>(p.y);
      record[5 + 3 * k] = static_cast<float>(p.z);
    }
    const auto* bytes = reinterpret_cast<const unsigned char*>(record.data());
    buffer.insert(buffer.end(), bytes, bytes + sizeof record);
    buffer.push_back(0);  // attribute byte count
    buffer.push_back(0);
    if (buffer.size() >= 50 * 4096) {
      std::fwrite(buffer.data(), 1, buffer.size(), file.get());
      buffer.clear();
    }
  }
  std::fwrite(buffer.data(), 1, buffer.size(), file.get());
  finish(std::move(file), path);
}

void StlWriter::write_ascii(const TriangleMesh& mesh, const std::string& path,
                            const std::string& solid_name) {
  FilePtr file = open_for_writing(path);
  std::string out = fmt::format("solid {}\n", solid_name);
  const auto& v = mesh.vertices();
  for (const auto& tri : mesh.triangles()) {
    const auto n = unit_normal(v[tri[0]], v[tri[1]], v[tri[2]]);
    // {} prints the shortest text that reads back to the same float: round trips are exact.
    out += fmt::format("  facet normal {} {} {}\n    outer loop\n", n[0], n[1], n[2]);
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = v[tri[k]];
      out += fmt::format("      vertex {} {} {}\n", static_cast<float>(p.x),
                         static_cast<float>(p.y), static_cast<float>(p.z));
    }
    out += "    endloop\n  endfacet\n";
    if (out.size() > (1u << 20)) {
      std::fwrite(out.data(), 1, out.size(), file.get());
      out.clear();
    }
  }
  out += fmt::format("endsolid {}\n", solid_name);
  std::fwrite(out.data(), 1, out.size(), file.get());
  finish(std::move(file), path);
}

}  // namespace zipfab::geometry

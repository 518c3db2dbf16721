#include "geometry/mesh_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "geometry/cgal/polygon_soup_reader.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/off_reader.hpp"
#include "geometry/ply_reader.hpp"
#include "geometry/stl_reader.hpp"
#include "geometry/three_mf_reader.hpp"

namespace zipfab::geometry {

const std::vector<std::string>& MeshReader::extensions() {
  static const std::vector<std::string> list = {"stl", "obj", "off", "ply", "3mf"};
  return list;
}

std::string MeshReader::format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const auto& known = extensions();
  return std::find(known.begin(), known.end(), ext) != known.end() ? ext : std::string();
}

TriangleMesh MeshReader::read(const std::string& path, std::vector<std::string>* fixes) {
  const std::string format = format_of(path);
  if (format.empty())
    throw MeshError(fmt::format("{}: not a mesh file zipfab reads (the name must end in .{})", path,
                                fmt::join(extensions(), ", .")));
  if (format == "stl") return StlReader::read(path);
  // A missing file gets the same words as a missing STL.
  if (!std::ifstream(path))
    throw MeshError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  if (format == "3mf") return ThreeMfReader::read(path, fixes);
  if (format == "off") return OffReader::read(path);
  if (format == "ply") return PlyReader::read(path);
  return PolygonSoupReader::read_obj(path);
}

}  // namespace zipfab::geometry

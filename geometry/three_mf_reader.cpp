#include "geometry/three_mf_reader.hpp"

// lib3mf 1.8's C interface (lib3mf/Model/COM/NMR_DLLInterfaces.h): handles released by hand,
// wrapped here in Handle.
#include <Model/COM/NMR_DLLInterfaces.h>
#include <fmt/format.h>

#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <optional>
#include <vector>

#include "geometry/mesh_check.hpp"
#include "geometry/three_mf_package.hpp"

namespace zipfab::geometry {

namespace {

using Handle3mf = NMR::PLib3MFBase*;

// Copies of packages being mended are numbered: two jobs may read 3MF files at once.
unsigned next_copy() {
  static std::atomic<unsigned> count{0};
  return count++;
}

// Releases one lib3mf handle when it goes out of scope.
class Handle {
 public:
  Handle() = default;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (handle_) NMR::lib3mf_release(handle_);
  }
  Handle3mf* out() { return &handle_; }
  Handle3mf get() const { return handle_; }

 private:
  Handle3mf handle_ = nullptr;
};

// Row-major 3 × 4: x' = m[0][0] x + m[0][1] y + m[0][2] z + m[0][3], as lib3mf stores it.
using Affine = std::array<std::array<double, 4>, 3>;

Affine identity() {
  return {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};
}

Affine affine_of(const NMR::MODELTRANSFORM& t) {
  Affine m{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m[r][c] = t.m_fFields[r][c];
  return m;
}

// a ∘ b: b first.
Affine compose(const Affine& a, const Affine& b) {
  Affine m{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      double v = c == 3 ? a[r][3] : 0;
      for (int k = 0; k < 3; ++k) v += a[r][k] * b[k][c];
      m[r][c] = v;
    }
  }
  return m;
}

class Reader {
 public:
  // Reads `file`; messages and the mesh name `path` (the user's file, when `file` is a copy).
  Reader(const std::string& path, const std::string& file)
      : path_(path), file_(file), mesh_(path) {}

  void fail(const std::string& what) const {
    throw MeshError(fmt::format("{}: not a readable 3MF file: {}", path_, what));
  }

  void add_mesh(Handle3mf object, const Affine& m) {
    DWORD vertices = 0, triangles = 0;
    if (NMR::lib3mf_meshobject_getvertexcount(object, &vertices) != LIB3MF_OK ||
        NMR::lib3mf_meshobject_gettrianglecount(object, &triangles) != LIB3MF_OK)
      fail("a mesh object's size cannot be read");
    std::vector<NMR::MODELMESHVERTEX> v(vertices);
    std::vector<NMR::MODELMESHTRIANGLE> t(triangles);
    if ((vertices > 0 &&
         NMR::lib3mf_meshobject_getvertices(object, v.data(), vertices, nullptr) != LIB3MF_OK) ||
        (triangles > 0 && NMR::lib3mf_meshobject_gettriangleindices(object, t.data(), triangles,
                                                                    nullptr) != LIB3MF_OK))
      fail("a mesh object's vertices or triangles cannot be read");
    const auto base = static_cast<std::uint32_t>(mesh_.vertex_count());
    for (const auto& p : v) {
      const double x = p.m_fPosition[0], y = p.m_fPosition[1], z = p.m_fPosition[2];
      const Vec3 placed{m[0][0] * x + m[0][1] * y + m[0][2] * z + m[0][3],
                        m[1][0] * x + m[1][1] * y + m[1][2] * z + m[1][3],
                        m[2][0] * x + m[2][1] * y + m[2][2] * z + m[2][3]};
      if (!std::isfinite(placed.x) || !std::isfinite(placed.y) || !std::isfinite(placed.z))
        fail("a vertex is not a finite number");
      mesh_.add_vertex(placed);
    }
    for (const auto& tri : t) {
      for (const auto index : tri.m_nIndices)
        if (index >= vertices) fail("a triangle names a vertex its mesh does not have");
      mesh_.add_triangle(base + tri.m_nIndices[0], base + tri.m_nIndices[1],
                         base + tri.m_nIndices[2]);
    }
  }

  void add_object(Handle3mf object, const Affine& m, int depth) {
    if (depth > 16) fail("components nested more than 16 deep (a cycle?)");
    BOOL is_mesh = false, is_components = false;
    if (NMR::lib3mf_object_ismeshobject(object, &is_mesh) != LIB3MF_OK) fail("a bad object");
    if (is_mesh) return add_mesh(object, m);
    if (NMR::lib3mf_object_iscomponentsobject(object, &is_components) != LIB3MF_OK ||
        !is_components)
      return;  // neither: nothing to print (lib3mf knows no other kind of object)
    DWORD count = 0;
    if (NMR::lib3mf_componentsobject_getcomponentcount(object, &count) != LIB3MF_OK)
      fail("a components object cannot be read");
    for (DWORD k = 0; k < count; ++k) {
      Handle component, resource;
      if (NMR::lib3mf_componentsobject_getcomponent(object, k, component.out()) != LIB3MF_OK ||
          NMR::lib3mf_component_getobjectresource(component.get(), resource.out()) != LIB3MF_OK)
        fail("a component names no object");
      BOOL has_transform = false;
      NMR::MODELTRANSFORM transform{};
      Affine placed = m;
      if (NMR::lib3mf_component_hastransform(component.get(), &has_transform) == LIB3MF_OK &&
          has_transform &&
          NMR::lib3mf_component_gettransform(component.get(), &transform) == LIB3MF_OK)
        placed = compose(m, affine_of(transform));
      add_object(resource.get(), placed, depth + 1);
    }
  }

  TriangleMesh read() {
    Handle model, reader, items;
    if (NMR::lib3mf_createmodel(model.out()) != LIB3MF_OK) fail("lib3mf cannot start");
    if (NMR::lib3mf_model_queryreader(model.get(), "3mf", reader.out()) != LIB3MF_OK)
      fail("lib3mf has no 3MF reader");
    if (NMR::lib3mf_reader_readfromfileutf8(reader.get(), file_.c_str()) != LIB3MF_OK) {
      DWORD code = 0;
      LPCSTR message = nullptr;
      NMR::lib3mf_getlasterror(reader.get(), &code, &message);
      fail(message != nullptr && *message ? message : fmt::format("lib3mf error {:#x}", code));
    }
    if (NMR::lib3mf_model_getbuilditems(model.get(), items.out()) != LIB3MF_OK)
      fail("its build cannot be read");
    BOOL more = false;
    while (NMR::lib3mf_builditemiterator_movenext(items.get(), &more) == LIB3MF_OK && more) {
      Handle item, object;
      if (NMR::lib3mf_builditemiterator_getcurrent(items.get(), item.out()) != LIB3MF_OK ||
          NMR::lib3mf_builditem_getobjectresource(item.get(), object.out()) != LIB3MF_OK)
        fail("a build item names no object");
      BOOL has_transform = false;
      NMR::MODELTRANSFORM transform{};
      Affine m = identity();
      if (NMR::lib3mf_builditem_hasobjecttransform(item.get(), &has_transform) == LIB3MF_OK &&
          has_transform &&
          NMR::lib3mf_builditem_getobjecttransform(item.get(), &transform) == LIB3MF_OK)
        m = affine_of(transform);
      add_object(object.get(), m, 0);
    }
    if (mesh_.empty()) fail("its build holds no mesh");
    DWORD unit = NMR::MODELUNIT_MILLIMETER;
    if (NMR::lib3mf_model_getunit(model.get(), &unit) != LIB3MF_OK) fail("its unit cannot be read");
    return in_millimetres(unit);
  }

 private:
  // The model's coordinates in mm: a 3MF may be written in µm, cm, inches, feet or metres.
  TriangleMesh in_millimetres(DWORD unit) {
    double mm = 1;
    switch (unit) {
      case NMR::MODELUNIT_MICROMETER:
        mm = 0.001;
        break;
      case NMR::MODELUNIT_CENTIMETER:
        mm = 10;
        break;
      case NMR::MODELUNIT_INCH:
        mm = 25.4;
        break;
      case NMR::MODELUNIT_FOOT:
        mm = 304.8;
        break;
      case NMR::MODELUNIT_METER:
        mm = 1000;
        break;
      default:
        break;
    }
    if (mm == 1) return std::move(mesh_);
    TriangleMesh scaled(path_);
    scaled.reserve(mesh_.vertex_count(), mesh_.triangle_count());
    for (const auto& v : mesh_.vertices()) scaled.add_vertex({v.x * mm, v.y * mm, v.z * mm});
    for (const auto& t : mesh_.triangles()) scaled.add_triangle(t[0], t[1], t[2]);
    return scaled;
  }

  std::string path_;
  std::string file_;
  TriangleMesh mesh_;
};

}  // namespace

TriangleMesh ThreeMfReader::read(const std::string& path, std::vector<std::string>* fixes) {
  try {
    return Reader(path, path).read();
  } catch (const MeshError&) {
    // Mended in a private copy, read from there; the first error stands if that does not help.
    const auto mended = std::filesystem::temp_directory_path() /
                        fmt::format("zipfab-3mf-{}-{}.3mf", ::getpid(), next_copy());
    const auto dropped = ThreeMfPackage::drop_missing_relationships(path, mended);
    std::optional<TriangleMesh> mesh;
    if (!dropped.empty()) {
      try {
        mesh = Reader(path, mended.string()).read();
      } catch (const MeshError&) {
      }
    }
    std::error_code ignored;
    std::filesystem::remove(mended, ignored);
    if (!mesh) throw;
    if (fixes != nullptr)
      for (const auto& target : dropped)
        fixes->push_back(fmt::format("dropped the package's link to a missing {}", target));
    return std::move(*mesh);
  }
}

}  // namespace zipfab::geometry

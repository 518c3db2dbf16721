// Fuzz target: a part's mesh in OBJ, OFF, PLY or 3MF (the first byte picks the reader), read and
// repaired as `zipfab slice` and zipfabd's mesh jobs do, then checked as the slicer checks it.
#include <cstddef>
#include <cstdint>

#include "core/input_error.hpp"
#include "geometry/cgal/polygon_soup_reader.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_repair.hpp"
#include "geometry/off_reader.hpp"
#include "geometry/ply_reader.hpp"
#include "geometry/three_mf_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace zipfab::geometry;
  if (size == 0) return 0;
  const zipfab::fuzz::MemoryFile file(zipfab::fuzz::as_text(data + 1, size - 1), "part");
  try {
    TriangleMesh mesh;
    switch (data[0] % 4) {
      case 0:
        mesh = PolygonSoupReader::read_obj(file.path());
        break;
      case 1:
        mesh = OffReader::read(file.path());
        break;
      case 2:
        mesh = PlyReader::read(file.path());
        break;
      default:
        mesh = ThreeMfReader::read(file.path());
        break;
    }
    const auto repaired = MeshRepair::repair(std::move(mesh), RepairOptions{});
    MeshCheck::check(repaired.mesh, BuildVolume{});
  } catch (const zipfab::InputError&) {
    // Refused, naming the file and the fault.
  }
  return 0;
}

// Fuzz target: an STL file (binary or ASCII) read and checked as `zipfab slice` and STL jobs do.
#include <cstddef>
#include <cstdint>

#include "core/input_error.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_topology.hpp"
#include "geometry/stl_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace zipfab::geometry;
  const zipfab::fuzz::MemoryFile file(zipfab::fuzz::as_text(data, size), "part.stl");
  try {
    const auto mesh = StlReader::read(file.path());
    const MeshTopology topology(mesh);
    (void)MeshCheck::inspect(mesh, topology);
    MeshCheck::check(mesh, topology, BuildVolume{});
  } catch (const zipfab::InputError&) {
    // Refused, naming the file and the fault.
  }
  return 0;
}

// SlicerPause: the mesh pause another slicer left in its G-code, so that a file sent from
// PrusaSlicer or Cura pauses for the mesh where its author asked: PrusaSlicer's "Add pause print"
// (M601) or a custom G-code line ";ZIPFAB_MESH" at a layer. MeshEmbedder then puts zipfab's own
// pause and the bonding layer there.
#pragma once

#include <cstddef>
#include <istream>
#include <optional>
#include <ostream>
#include <string>

namespace zipfab::printer {

struct SlicerPauseMark {
  std::size_t line = 0;   // 1-based line of the M601 or ";ZIPFAB_MESH"
  std::string what;       // "M601" or ";ZIPFAB_MESH"
  double layer_z_mm = 0;  // Z of the last extrusion before it: the layer the mesh is laid on
};

class SlicerPause {
 public:
  // The first M601 or ";ZIPFAB_MESH" line after the first extrusion (one before anything is
  // printed cannot be a mesh pause), or nothing. Throws GcodeError for a malformed move.
  static std::optional<SlicerPauseMark> find(std::istream& in);

  // Copies `in` to `out` with the mark's line made a comment ("; M601 ...: zipfab's mesh pause
  // replaces it"), so that the printer does not pause a second time on its own.
  static void strip(std::istream& in, std::ostream& out, const SlicerPauseMark& mark);
};

}  // namespace zipfab::printer

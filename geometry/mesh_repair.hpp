// MeshRepair: repairs a part's mesh as read, as the slicers users already have do (admesh in
// PrusaSlicer, Cura's meshfix): weld, remove degenerate and duplicate facets, orient, stitch,
// fill small holes; and says what it fixed. What cannot be repaired safely is refused.
#pragma once

#include "geometry/repair_report.hpp"
#include "geometry/triangle_mesh.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::geometry {

struct RepairOptions {
  bool repair = true;                 // false: no change; the slicer's check refuses defects
  double weld_tolerance_mm = 0.01;    // at most; 1e-4 of the box diagonal below that
  double max_hole_perimeter_mm = 20;  // larger holes are refused

  // repair_part, repair_weld_tolerance, repair_max_hole_perimeter.
  static RepairOptions from(const profiles::Settings& settings);
};

struct RepairedMesh {
  TriangleMesh mesh;
  RepairReport report;
};

class MeshRepair {
 public:
  // A sound mesh (closed, consistently oriented, facing out, no degenerate facet) comes back
  // unchanged at the cost of one topology pass; the rest goes through every step. Throws
  // MeshError naming mesh.source() for what cannot be repaired (see SurfaceRepair).
  static RepairedMesh repair(TriangleMesh mesh, const RepairOptions& options);

  // Where a part's mesh enters (zipfab slice, zipfabd's mesh jobs, a kind's input mesh): reads
  // it in any format MeshReader reads, then repairs it; the report includes what the reader
  // mended in the file.
  static RepairedMesh load(const std::string& path, const RepairOptions& options);

  // Closed, consistently oriented, facing out, without degenerate facets.
  static bool sound(const TriangleMesh& mesh);
};

}  // namespace zipfab::geometry

// RepairReport: what the mesh repair fixed in a part as read, counted per kind of fix, for the
// CLI's one line, the manifest and the job's journal.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace zipfab::geometry {

struct RepairReport {
  double weld_tolerance_mm = 0;         // the distance used (0: the mesh needed no repair)
  std::size_t welded_vertices = 0;      // points merged into another within the tolerance
  std::size_t degenerate_facets = 0;    // removed: a repeated corner or zero area
  std::size_t duplicate_facets = 0;     // removed: the same three corners as an earlier facet
  std::size_t reoriented_facets = 0;    // reversed to agree with their neighbours or face out
  std::size_t stitched_edges = 0;       // pairs of border edges joined into one
  std::size_t holes_filled = 0;         // holes closed with new facets
  std::size_t hole_facets = 0;          // facets those holes got
  bool self_intersecting = false;       // found after the repair; sliced as the union
  double seconds = 0;                   // wall time of the repair, checks included
  std::vector<std::string> file_fixes;  // what the reader mended in the file (a 3MF package)

  // Anything changed in the mesh (a self-intersection is reported, not changed).
  bool changed() const;
  // "repaired: welded 8 vertices, re-oriented 4 facets, removed 10 duplicate facets", or ""
  // when nothing was changed or found.
  std::string summary() const;
  nlohmann::json to_json() const;
};

}  // namespace zipfab::geometry

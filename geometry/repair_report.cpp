#include "geometry/repair_report.hpp"

#include <fmt/format.h>

#include <vector>

namespace zipfab::geometry {

namespace {

std::string counted(std::size_t n, const char* one, const char* many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

}  // namespace

bool RepairReport::changed() const {
  return !file_fixes.empty() || welded_vertices + degenerate_facets + duplicate_facets +
                                        reoriented_facets + stitched_edges + holes_filled >
                                    0;
}

std::string RepairReport::summary() const {
  std::vector<std::string> fixes;
  if (welded_vertices > 0)
    fixes.push_back("welded " + counted(welded_vertices, "vertex", "vertices"));
  if (degenerate_facets > 0)
    fixes.push_back("removed " +
                    counted(degenerate_facets, "degenerate facet", "degenerate facets"));
  if (duplicate_facets > 0)
    fixes.push_back("removed " + counted(duplicate_facets, "duplicate facet", "duplicate facets"));
  if (reoriented_facets > 0)
    fixes.push_back("re-oriented " + counted(reoriented_facets, "facet", "facets"));
  if (stitched_edges > 0) fixes.push_back("stitched " + counted(stitched_edges, "edge", "edges"));
  if (holes_filled > 0)
    fixes.push_back(fmt::format("filled {} with {}", counted(holes_filled, "hole", "holes"),
                                counted(hole_facets, "facet", "facets")));
  fixes.insert(fixes.end(), file_fixes.begin(), file_fixes.end());
  std::string out;
  if (!fixes.empty()) out = "repaired: " + fmt::format("{}", fmt::join(fixes, ", "));
  if (self_intersecting)
    out += std::string(out.empty() ? "" : "; ") +
           "the surface intersects itself (sliced as the union of what it encloses)";
  return out;
}

nlohmann::json RepairReport::to_json() const {
  return {{"weld_tolerance_mm", weld_tolerance_mm},
          {"welded_vertices", welded_vertices},
          {"degenerate_facets_removed", degenerate_facets},
          {"duplicate_facets_removed", duplicate_facets},
          {"reoriented_facets", reoriented_facets},
          {"stitched_edges", stitched_edges},
          {"holes_filled", holes_filled},
          {"hole_facets_added", hole_facets},
          {"self_intersecting", self_intersecting},
          {"seconds", seconds},
          {"file_fixes", file_fixes},
          {"summary", summary()}};
}

}  // namespace zipfab::geometry

// The kinds of STL that real CAD exporters and model sites produce (issue 11), generated: a ring
// written facet by facet, clean and with each defect the slicers repair.
#pragma once

#include <filesystem>

#include "geometry/triangle_mesh.hpp"

namespace zipfab::test {

// A ring (outer radius 20, inner 12, height 6 mm, 96 segments) as a soup: three corners of its
// own per facet, each computed with cos/sin of its angle, so the last segment's far edge (angle
// 2π) lands 1e-15 mm off the first one's (the seam). `seam_exact` computes angle 2π as 0.
geometry::TriangleMesh ring_soup(bool seam_exact);
// The ring's enclosed volume (of its 96-gon), mm³.
double ring_volume_mm3();

// Each corner of each facet moved by up to `amplitude_mm` (a fixed pseudo-random sequence).
geometry::TriangleMesh jittered(const geometry::TriangleMesh& soup, double amplitude_mm);
// Facets `first`, `first + step`, ... (`count` of them) wound the other way.
geometry::TriangleMesh reversed(const geometry::TriangleMesh& soup, int first, int step, int count);
// The first `count` facets written a second time, at the end.
geometry::TriangleMesh duplicated(const geometry::TriangleMesh& soup, int count);
// Two zero-area facets added at the ring's edge at angle 0 (`ring_soup(true)` only): one with a
// repeated corner, one with three corners on a line.
geometry::TriangleMesh with_degenerate(const geometry::TriangleMesh& soup);
// Facets [first, first + count) left out.
geometry::TriangleMesh without(const geometry::TriangleMesh& soup, int first, int count);

// An axis-aligned box soup, outward; `inward` winds every facet the other way.
geometry::TriangleMesh box_soup(double x0, double y0, double z0, double sx, double sy, double sz,
                                bool inward = false);

// Writes a binary STL (float coordinates, as every exporter does).
void write_stl(const geometry::TriangleMesh& soup, const std::filesystem::path& path);

}  // namespace zipfab::test

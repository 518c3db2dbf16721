// Fixed-point units for Clipper: integer polygon coordinates and their conversion to mm.
#pragma once

#include <polyclipping/clipper.hpp>

#include <cmath>
#include <vector>

#include "geometry/toolpath.hpp"

namespace zipfab::geometry {

// 1 unit = 10 nm: fine enough for any printer, and a 2 m bed stays far inside Clipper's range.
inline constexpr double units_per_mm = 1e5;

inline ClipperLib::cInt to_units(double mm) {
  return static_cast<ClipperLib::cInt>(std::llround(mm * units_per_mm));
}
inline double to_mm(ClipperLib::cInt units) {
  return static_cast<double>(units) / units_per_mm;
}
inline Point2 to_point(const ClipperLib::IntPoint& p) {
  return {to_mm(p.X), to_mm(p.Y)};
}

// One island of a layer: its outer contour first (counter-clockwise), then its holes (clockwise).
using Island = ClipperLib::Paths;

}  // namespace zipfab::geometry

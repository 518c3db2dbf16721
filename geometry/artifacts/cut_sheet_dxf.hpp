// CutSheetDxf: a cut sheet as DXF R12 ASCII (AC1009), which LibreCAD and laser software open:
// millimetres, layer CUT (the kerf-compensated cut paths, closed polylines), ENGRAVE (the
// piece numbers as text, and marks) and FOLD (dashed fold lines).
#pragma once

#include <string>

#include "geometry/artifacts/cut_sheet.hpp"

namespace zipfab::geometry {

class CutSheetDxf {
 public:
  static std::string render(const CutSheet& sheet);

  static constexpr double number_height = 4;  // mm, the engraved piece numbers
};

}  // namespace zipfab::geometry

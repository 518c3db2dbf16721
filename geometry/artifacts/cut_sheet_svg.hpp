// CutSheetSvg: a cut sheet as SVG in millimetres (y down, so the sheet is mirrored back on
// screen): groups CUT (red kerf-compensated cut paths), ENGRAVE (blue numbers and marks) and
// FOLD (green dashed lines), over the sheet's outline.
#pragma once

#include <string>

#include "geometry/artifacts/cut_sheet.hpp"

namespace zipfab::geometry {

class CutSheetSvg {
 public:
  static std::string render(const CutSheet& sheet, const std::string& title);
};

}  // namespace zipfab::geometry

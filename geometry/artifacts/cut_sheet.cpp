#include "geometry/artifacts/cut_sheet.hpp"

#include <fmt/format.h>

#include "geometry/plate_packer.hpp"

namespace zipfab::geometry {

namespace {

Polyline2 moved(const Polyline2& line, const Rigid2& transform) {
  Polyline2 out;
  out.reserve(line.size());
  for (const auto& p : line) out.push_back(transform.apply(p));
  return out;
}

}  // namespace

SheetStock SheetStock::from(const profiles::Settings& settings) {
  return {settings.get(profiles::key::sheet_width), settings.get(profiles::key::sheet_depth),
          settings.get(profiles::key::sheet_margin), settings.get(profiles::key::sheet_gap),
          settings.get(profiles::key::cut_kerf)};
}

std::vector<CutSheet> CutSheet::lay_out(const std::vector<CutPiece>& pieces, SheetStock stock) {
  // Pieces are packed by their cut paths, so the gap and the margins hold for what is cut.
  std::vector<PlateItem> items;
  for (const auto& piece : pieces) {
    PlateItem item;
    item.pieces.push_back(
        {kerf_path(piece.outline, stock.kerf), piece.label_at, std::to_string(piece.number)});
    item.label = fmt::format("piece {}", piece.number);
    items.push_back(std::move(item));
  }
  const BedArea area{stock.width - 2 * stock.margin, stock.depth - 2 * stock.margin};
  std::vector<Plate> plates;
  try {
    plates = PlatePacker::pack(items, area, stock.margin, stock.gap);
  } catch (const DesignError& error) {
    throw DesignError(fmt::format("{} (sheet {:g} × {:g} mm, margin {:g} mm)", error.what(),
                                  stock.width, stock.depth, stock.margin));
  }
  std::vector<CutSheet> sheets;
  for (const auto& plate : plates) {
    CutSheet sheet;
    sheet.number = plate.number;
    sheet.stock = stock;
    for (const auto& placement : plate.placements) {
      const CutPiece& piece = pieces[static_cast<std::size_t>(placement.item)];
      CutPiece placed;
      placed.number = piece.number;
      placed.outline = poly::transformed(piece.outline, placement.transform);
      for (const auto& line : piece.engrave)
        placed.engrave.push_back(moved(line, placement.transform));
      for (const auto& line : piece.fold) placed.fold.push_back(moved(line, placement.transform));
      placed.label_at = placement.transform.apply(piece.label_at);
      sheet.pieces.push_back(std::move(placed));
    }
    sheets.push_back(std::move(sheet));
  }
  return sheets;
}

Polygons2 CutSheet::kerf_path(const Polygons2& outline, double kerf) {
  // A union first: consistent orientation (outers CCW, holes CW), so one offset grows the
  // outers and shrinks the holes.
  const ClipperLib::Paths united = poly::unite(poly::to_paths(outline));
  if (kerf <= 0) return poly::to_polygons(united);
  ClipperLib::ClipperOffset offsetter(miter_limit);
  offsetter.AddPaths(united, ClipperLib::jtMiter, ClipperLib::etClosedPolygon);
  ClipperLib::Paths grown;
  offsetter.Execute(grown, kerf / 2 * units_per_mm);
  return poly::to_polygons(grown);
}

Polygons2 CutSheet::cut_path(const CutPiece& piece) const {
  return kerf_path(piece.outline, stock.kerf);
}

}  // namespace zipfab::geometry

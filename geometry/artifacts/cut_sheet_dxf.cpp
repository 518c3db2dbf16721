#include "geometry/artifacts/cut_sheet_dxf.hpp"

#include <fmt/format.h>

namespace zipfab::geometry {

namespace {

// DXF is pairs of lines: a group code, then its value.
class DxfText {
 public:
  void pair(int code, std::string_view value) { out_ += fmt::format("{:>3}\n{}\n", code, value); }
  void pair(int code, int value) { pair(code, std::to_string(value)); }
  void real(int code, double value) { pair(code, fmt::format("{:.4f}", value)); }
  void point(Point2 p, int base = 10) {
    real(base, p.x);
    real(base + 10, p.y);
    real(base + 20, 0);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

void header(DxfText& dxf, const CutSheet& sheet) {
  dxf.pair(0, "SECTION");
  dxf.pair(2, "HEADER");
  dxf.pair(9, "$ACADVER");
  dxf.pair(1, "AC1009");
  dxf.pair(9, "$INSUNITS");  // 4: millimetres (read by LibreCAD; R12 itself has no unit)
  dxf.pair(70, 4);
  dxf.pair(9, "$EXTMIN");
  dxf.point({0, 0});
  dxf.pair(9, "$EXTMAX");
  dxf.point({sheet.stock.width, sheet.stock.depth});
  dxf.pair(0, "ENDSEC");
}

void tables(DxfText& dxf) {
  dxf.pair(0, "SECTION");
  dxf.pair(2, "TABLES");
  dxf.pair(0, "TABLE");
  dxf.pair(2, "LTYPE");
  dxf.pair(70, 2);
  for (const bool dashed : {false, true}) {
    dxf.pair(0, "LTYPE");
    dxf.pair(2, dashed ? "DASHED" : "CONTINUOUS");
    dxf.pair(70, 0);
    dxf.pair(3, dashed ? "Dashed __ __ __" : "Solid line");
    dxf.pair(72, 65);
    dxf.pair(73, dashed ? 2 : 0);
    dxf.real(40, dashed ? 6 : 0);
    if (dashed) {
      dxf.real(49, 4);
      dxf.real(49, -2);
    }
  }
  dxf.pair(0, "ENDTAB");
  dxf.pair(0, "TABLE");
  dxf.pair(2, "LAYER");
  dxf.pair(70, 3);
  // Colours: red cuts, blue engraves, green folds (the common laser convention).
  for (auto [name, colour, linetype] :
       {std::tuple{"CUT", 1, "CONTINUOUS"}, std::tuple{"ENGRAVE", 5, "CONTINUOUS"},
        std::tuple{"FOLD", 3, "DASHED"}}) {
    dxf.pair(0, "LAYER");
    dxf.pair(2, name);
    dxf.pair(70, 0);
    dxf.pair(62, colour);
    dxf.pair(6, linetype);
  }
  dxf.pair(0, "ENDTAB");
  dxf.pair(0, "TABLE");
  dxf.pair(2, "STYLE");
  dxf.pair(70, 1);
  dxf.pair(0, "STYLE");
  dxf.pair(2, "STANDARD");
  dxf.pair(70, 0);
  dxf.real(40, 0);
  dxf.real(41, 1);
  dxf.real(50, 0);
  dxf.pair(71, 0);
  dxf.real(42, CutSheetDxf::number_height);
  dxf.pair(3, "txt");
  dxf.pair(4, "");
  dxf.pair(0, "ENDTAB");
  dxf.pair(0, "ENDSEC");
}

void polyline(DxfText& dxf, const char* layer, const Polyline2& points, bool closed) {
  dxf.pair(0, "POLYLINE");
  dxf.pair(8, layer);
  dxf.pair(66, 1);  // vertices follow
  dxf.point({0, 0});
  dxf.pair(70, closed ? 1 : 0);
  for (const auto& p : points) {
    dxf.pair(0, "VERTEX");
    dxf.pair(8, layer);
    dxf.point(p);
  }
  dxf.pair(0, "SEQEND");
  dxf.pair(8, layer);
}

void number(DxfText& dxf, const CutPiece& piece) {
  dxf.pair(0, "TEXT");
  dxf.pair(8, "ENGRAVE");
  dxf.point(piece.label_at);
  dxf.real(40, CutSheetDxf::number_height);
  dxf.pair(1, std::to_string(piece.number));
  dxf.pair(72, 1);  // centred ...
  dxf.point(piece.label_at, 11);
  dxf.pair(73, 2);  // ... on its middle
}

}  // namespace

std::string CutSheetDxf::render(const CutSheet& sheet) {
  DxfText dxf;
  header(dxf, sheet);
  tables(dxf);
  dxf.pair(0, "SECTION");
  dxf.pair(2, "ENTITIES");
  for (const auto& piece : sheet.pieces) {
    for (const auto& path : sheet.cut_path(piece)) polyline(dxf, "CUT", path, true);
    for (const auto& line : piece.engrave) polyline(dxf, "ENGRAVE", line, false);
    number(dxf, piece);
    for (const auto& line : piece.fold) polyline(dxf, "FOLD", line, false);
  }
  dxf.pair(0, "ENDSEC");
  dxf.pair(0, "EOF");
  return dxf.take();
}

}  // namespace zipfab::geometry

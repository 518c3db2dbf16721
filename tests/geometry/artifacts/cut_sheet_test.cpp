// Cut sheets written as DXF R12 and SVG, read back by independent readers (ezdxf, xml.etree):
// layers, kerf, numbering, placement, and the two files agreeing.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "geometry/artifacts/cut_sheet.hpp"
#include "geometry/artifacts/cut_sheet_dxf.hpp"
#include "geometry/artifacts/cut_sheet_svg.hpp"
#include "tests/geometry/test_meshes.hpp"
#include "tests/integration/cli_runner.hpp"

namespace zipfab::geometry {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// What read_artifact.py makes of a file (Debian's ezdxf is for the system python).
json read_back(const std::string& kind, const fs::path& file) {
  const auto result = zipfab::test::run_shell("/usr/bin/python3 " + std::string(ZIPFAB_SOURCE_DIR) +
                                              "/tests/geometry/artifacts/read_artifact.py " + kind +
                                              " " + file.string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return json::parse(result.out);
}

Polygon2 points_of(const json& list) {
  Polygon2 out;
  for (const auto& p : list) out.push_back({p[0].get<double>(), p[1].get<double>()});
  return out;
}

double area_of(const Polygon2& polygon) {
  double twice = 0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Point2 a = polygon[k], b = polygon[(k + 1) % polygon.size()];
    twice += a.x * b.y - b.x * a.y;
  }
  return twice / 2;
}

std::vector<CutPiece> three_pieces() {
  CutPiece strip;  // 20 × 10 with a fold across its middle
  strip.number = 1;
  strip.outline = {poly::rectangle(0, 0, 20, 10)};
  strip.fold = {{{10, 0}, {10, 10}}};
  strip.label_at = {5, 5};
  CutPiece frame;  // 30 × 30 with a 10 × 10 hole
  frame.number = 2;
  Polygon2 hole = poly::rectangle(10, 10, 20, 20);
  std::reverse(hole.begin(), hole.end());
  frame.outline = {poly::rectangle(0, 0, 30, 30), hole};
  frame.label_at = {5, 5};
  CutPiece wedge;  // a right triangle (corners of 90°, 56° and 34°) with an engraved mark
  wedge.number = 3;
  wedge.outline = {{{0, 0}, {30, 0}, {0, 20}}};
  wedge.engrave = {{{2, 2}, {12, 2}}};
  wedge.label_at = {8, 6};
  return {strip, frame, wedge};
}

TEST(CutSheet, DxfReadBackHasTheLayersKerfNumbersAndFolds) {
  const SheetStock stock{200, 150, 5, 3, 0.2};
  const auto sheets = CutSheet::lay_out(three_pieces(), stock);
  ASSERT_EQ(sheets.size(), 1u);
  const fs::path file = test::temp_dir("cut-sheet") / "sheet-1.dxf";
  std::ofstream(file) << CutSheetDxf::render(sheets[0]);
  const json dxf = read_back("dxf", file);

  EXPECT_EQ(dxf["version"], "AC1009");
  EXPECT_EQ(dxf["insunits"], 4);  // millimetres
  EXPECT_EQ(dxf["audit_errors"], 0);
  EXPECT_EQ(dxf["layers"]["CUT"]["color"], 1);
  EXPECT_EQ(dxf["layers"]["ENGRAVE"]["color"], 5);
  EXPECT_EQ(dxf["layers"]["FOLD"]["linetype"], "DASHED");

  std::vector<Polygon2> cut;
  std::vector<Polygon2> folds, marks;
  for (const auto& line : dxf["polylines"]) {
    if (line["layer"] == "CUT") {
      EXPECT_TRUE(line["closed"].get<bool>());
      cut.push_back(points_of(line["points"]));
    } else if (line["layer"] == "FOLD") {
      EXPECT_FALSE(line["closed"].get<bool>());
      folds.push_back(points_of(line["points"]));
    } else {
      EXPECT_EQ(line["layer"], "ENGRAVE");
      marks.push_back(points_of(line["points"]));
    }
  }
  // The strip, the frame's outside and hole, the wedge: each cut path offset by half the kerf.
  ASSERT_EQ(cut.size(), 4u);
  std::vector<double> areas;
  for (const auto& path : cut) areas.push_back(area_of(path));
  EXPECT_NEAR(areas[0], 20.2 * 10.2, 1e-3);
  EXPECT_NEAR(areas[1], 30.2 * 30.2, 1e-3);
  EXPECT_NEAR(areas[2], -9.8 * 9.8, 1e-3);  // the hole shrinks, clockwise
  // The wedge grows by 0.1 mm along each side; its mitred corners stay sharp.
  const double a = 30, b = 20, c = std::hypot(a, b), r = a * b / (a + b + c);
  EXPECT_NEAR(areas[3], 300 * std::pow((r + 0.1) / r, 2), 1e-3);
  for (const auto& path : cut)
    for (const auto& p : path) {
      EXPECT_GE(p.x, stock.margin - 1e-6);
      EXPECT_GE(p.y, stock.margin - 1e-6);
      EXPECT_LE(p.x, stock.width - stock.margin + 1e-6);
      EXPECT_LE(p.y, stock.depth - stock.margin + 1e-6);
    }
  // Pieces keep the gap between their cut paths.
  EXPECT_GE(poly::distance({cut[0]}, {cut[1]}), stock.gap - 1e-3);
  EXPECT_GE(poly::distance({cut[0]}, {cut[3]}), stock.gap - 1e-3);
  EXPECT_GE(poly::distance({cut[1]}, {cut[3]}), stock.gap - 1e-3);
  // One number per piece, inside its own outline; the fold and the mark where they were.
  ASSERT_EQ(dxf["texts"].size(), 3u);
  const std::vector<const Polygon2*> outer = {&cut[0], &cut[1], &cut[3]};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& text = dxf["texts"][k];
    EXPECT_EQ(text["layer"], "ENGRAVE");
    EXPECT_EQ(text["text"], std::to_string(k + 1));
    EXPECT_DOUBLE_EQ(text["height"].get<double>(), CutSheetDxf::number_height);
    const Point2 at{text["at"][0].get<double>(), text["at"][1].get<double>()};
    EXPECT_TRUE(poly::point_inside({*outer[k]}, at)) << "number " << k + 1;
  }
  ASSERT_EQ(folds.size(), 1u);
  EXPECT_NEAR(std::hypot(folds[0][1].x - folds[0][0].x, folds[0][1].y - folds[0][0].y), 10, 1e-4);
  EXPECT_TRUE(poly::point_inside(
      {cut[0]}, {(folds[0][0].x + folds[0][1].x) / 2, (folds[0][0].y + folds[0][1].y) / 2}));
  ASSERT_EQ(marks.size(), 1u);
  EXPECT_TRUE(poly::point_inside({cut[3]}, marks[0][0]));
}

TEST(CutSheet, SvgAndDxfAgreeWithinAHundredthOfAMillimetre) {
  const SheetStock stock{200, 150, 5, 3, 0.2};
  const auto sheet = CutSheet::lay_out(three_pieces(), stock).front();
  const fs::path dir = test::temp_dir("cut-sheet-svg");
  std::ofstream(dir / "sheet.dxf") << CutSheetDxf::render(sheet);
  std::ofstream(dir / "sheet.svg") << CutSheetSvg::render(sheet, "three pieces");
  const json dxf = read_back("dxf", dir / "sheet.dxf");
  const json svg = read_back("svg", dir / "sheet.svg");
  EXPECT_EQ(svg["width"], "200mm");
  EXPECT_EQ(svg["height"], "150mm");
  std::vector<Polygon2> dxf_cut;
  for (const auto& line : dxf["polylines"])
    if (line["layer"] == "CUT") dxf_cut.push_back(points_of(line["points"]));
  const auto& svg_cut = svg["groups"]["CUT"]["paths"];
  ASSERT_EQ(svg_cut.size(), dxf_cut.size());
  for (std::size_t k = 0; k < dxf_cut.size(); ++k) {
    const Polygon2 flipped = points_of(svg_cut[k]["points"]);
    ASSERT_EQ(flipped.size(), dxf_cut[k].size());
    for (std::size_t i = 0; i < flipped.size(); ++i) {
      EXPECT_NEAR(flipped[i].x, dxf_cut[k][i].x, 0.01);
      EXPECT_NEAR(stock.depth - flipped[i].y, dxf_cut[k][i].y, 0.01);  // SVG's y runs down
    }
  }
  ASSERT_EQ(svg["groups"]["ENGRAVE"]["texts"].size(), 3u);
  EXPECT_EQ(svg["groups"]["ENGRAVE"]["texts"][1]["text"], "2");
  EXPECT_EQ(svg["groups"]["FOLD"]["paths"].size(), 1u);
}

TEST(CutSheet, WithoutKerfTheCutPathIsTheOutline) {
  SheetStock stock{200, 150, 5, 3, 0};
  const auto sheet = CutSheet::lay_out({three_pieces()[0]}, stock).front();
  const auto path = sheet.cut_path(sheet.pieces[0]);
  ASSERT_EQ(path.size(), 1u);
  EXPECT_NEAR(area_of(path[0]), 200, 1e-9);
}

TEST(CutSheet, PiecesOverflowOntoMoreSheetsAndATooLargeOneIsNamed) {
  std::vector<CutPiece> pieces;
  for (int k = 1; k <= 9; ++k) {
    CutPiece piece;
    piece.number = k;
    piece.outline = {poly::rectangle(0, 0, 60, 40)};
    piece.label_at = {30, 20};
    pieces.push_back(piece);
  }
  const auto sheets = CutSheet::lay_out(pieces, {140, 100, 5, 3, 0.15});
  std::size_t placed = 0;
  for (const auto& sheet : sheets) placed += sheet.pieces.size();
  EXPECT_EQ(placed, 9u);
  EXPECT_GE(sheets.size(), 3u);  // at most four 60 × 40 pieces fit a 130 × 90 area
  CutPiece huge = pieces[0];
  huge.number = 12;
  huge.outline = {poly::rectangle(0, 0, 300, 300)};
  try {
    CutSheet::lay_out({huge}, {140, 100, 5, 3, 0.15});
    FAIL() << "laid out a piece larger than the sheet";
  } catch (const DesignError& error) {
    EXPECT_NE(std::string(error.what()).find("piece 12 does not fit"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace zipfab::geometry

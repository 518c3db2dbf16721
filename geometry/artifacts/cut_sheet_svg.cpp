#include "geometry/artifacts/cut_sheet_svg.hpp"

#include <fmt/format.h>

#include "geometry/artifacts/cut_sheet_dxf.hpp"
#include "geometry/xml_text.hpp"

namespace zipfab::geometry {

namespace {

// Sheet coordinates have y up; SVG's go down.
std::string path_data(const Polyline2& points, double depth, bool closed) {
  std::string d;
  for (std::size_t k = 0; k < points.size(); ++k)
    d += fmt::format("{}{:.4f},{:.4f} ", k ? "L" : "M", points[k].x, depth - points[k].y);
  if (closed) d += "Z";
  return d;
}

}  // namespace

std::string CutSheetSvg::render(const CutSheet& sheet, const std::string& title) {
  const double w = sheet.stock.width, d = sheet.stock.depth;
  std::string cut, engrave, fold;
  for (const auto& piece : sheet.pieces) {
    for (const auto& path : sheet.cut_path(piece))
      cut += fmt::format("<path d=\"{}\"/>\n", path_data(path, d, true));
    for (const auto& line : piece.engrave)
      engrave += fmt::format("<path d=\"{}\" fill=\"none\"/>\n", path_data(line, d, false));
    engrave += fmt::format(
        "<text x=\"{:.4f}\" y=\"{:.4f}\" font-size=\"{}\" text-anchor=\"middle\" "
        "dominant-baseline=\"middle\" stroke=\"none\" fill=\"#2040c0\">{}</text>\n",
        piece.label_at.x, d - piece.label_at.y, CutSheetDxf::number_height, piece.number);
    for (const auto& line : piece.fold)
      fold += fmt::format("<path d=\"{}\"/>\n", path_data(line, d, false));
  }
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:g}mm\" height=\"{1:g}mm\" "
      "viewBox=\"0 0 {0:g} {1:g}\" font-family=\"sans-serif\">\n"
      "<title>{2}</title>\n"
      "<rect id=\"sheet\" x=\"0\" y=\"0\" width=\"{0:g}\" height=\"{1:g}\" fill=\"none\" "
      "stroke=\"#999\" stroke-width=\"0.3\"/>\n"
      "<g id=\"CUT\" fill=\"none\" stroke=\"#e00000\" stroke-width=\"0.1\">\n{3}</g>\n"
      "<g id=\"ENGRAVE\" stroke=\"#2040c0\" stroke-width=\"0.1\">\n{4}</g>\n"
      "<g id=\"FOLD\" fill=\"none\" stroke=\"#00a000\" stroke-width=\"0.1\" "
      "stroke-dasharray=\"4 2\">\n{5}</g>\n"
      "</svg>\n",
      w, d,
      xml_text(fmt::format("{}: sheet {} (kerf {:g} mm)", title, sheet.number, sheet.stock.kerf)),
      cut, engrave, fold);
}

}  // namespace zipfab::geometry

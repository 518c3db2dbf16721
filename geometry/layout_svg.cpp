#include "geometry/layout_svg.hpp"

#include <fmt/format.h>

#include <cmath>

#include "geometry/xml_text.hpp"

namespace zipfab::geometry {

namespace {

std::string path_data(const Polygons2& polygons, const Rigid2& move, double depth,
                      double x_offset) {
  std::string d;
  for (const auto& polygon : polygons) {
    for (std::size_t k = 0; k < polygon.size(); ++k) {
      const Point2 p = move.apply(polygon[k]);
      d += fmt::format("{}{:.2f},{:.2f} ", k ? "L" : "M", p.x + x_offset, depth - p.y);
    }
    d += "Z ";
  }
  return d;
}

}  // namespace

std::string LayoutSvg::render(const LayoutText& text, const std::vector<Plate>& plates,
                              const std::vector<PlateItem>& items, SvgBed bed) {
  const double spacing = 30, header = 24;
  const double total_w = plates.size() * (bed.width + spacing) + spacing;
  const double total_h = bed.depth + header + 2 * spacing;
  std::string out = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}mm\" height=\"{1:.0f}mm\" "
      "viewBox=\"0 0 {0:.1f} "
      "{1:.1f}\" font-family=\"sans-serif\">\n"
      "<title>{2}</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      total_w, total_h, xml_text(text.title));
  out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"7\">{}: {} plate{}, {}</text>\n",
                     spacing, 14.0, xml_text(text.title), plates.size(),
                     plates.size() == 1 ? "" : "s", xml_text(text.caption));
  // Colour groups: the first two are a StructCurve's chains A and B.
  const char* fill[3] = {"#e8a0a0", "#a0b8e8", "#a8d8a8"};
  const char* stroke[3] = {"#902020", "#203c90", "#206020"};
  for (std::size_t k = 0; k < plates.size(); ++k) {
    const Plate& plate = plates[k];
    const double x0 = spacing + k * (bed.width + spacing);
    const double y0 = header + spacing;
    out += fmt::format("<g transform=\"translate({:.1f},{:.1f})\">\n", x0, y0);
    out += fmt::format(
        "<rect x=\"0\" y=\"0\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"#f7f7f2\" "
        "stroke=\"black\" "
        "stroke-width=\"0.6\"/>\n",
        bed.width, bed.depth);
    out += fmt::format(
        "<rect x=\"{0:.1f}\" y=\"{0:.1f}\" width=\"{1:.1f}\" height=\"{2:.1f}\" fill=\"none\" "
        "stroke=\"#888\" "
        "stroke-width=\"0.3\" stroke-dasharray=\"3 2\"/>\n",
        bed.margin, bed.width - 2 * bed.margin, bed.depth - 2 * bed.margin);
    out +=
        fmt::format("<text x=\"0\" y=\"-4\" font-size=\"7\" font-weight=\"bold\">plate {}</text>\n",
                    plate.number);
    for (const auto& placement : plate.placements) {
      const PlateItem& item = items[static_cast<std::size_t>(placement.item)];
      const int style = item.style % 3;
      for (const auto& piece : item.pieces)
        out += fmt::format(
            "<path d=\"{}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"0.2\" "
            "fill-rule=\"nonzero\"/>\n",
            path_data(piece.outline, placement.transform, bed.depth, 0), fill[style],
            stroke[style]);
      for (const auto& piece : item.pieces) {
        const Point2 p = placement.transform.apply(piece.label_at);
        out += fmt::format(
            "<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"3\" text-anchor=\"middle\" "
            "dominant-baseline=\"middle\">{}</text>\n",
            p.x, bed.depth - p.y, xml_text(piece.label));
      }
      // The mesh area over the outlines, drawn over them: that is where the operator lays it.
      if (!item.mesh_area.empty())
        out += fmt::format(
            "<path d=\"{}\" fill=\"#ffd400\" fill-opacity=\"0.35\" stroke=\"#b08c00\" "
            "stroke-width=\"0.3\" "
            "stroke-dasharray=\"1.5 1\"/>\n",
            path_data(item.mesh_area, placement.transform, bed.depth, 0));
      const Box2& b = placement.box;
      out += fmt::format(
          "<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"4.5\" fill=\"{}\" "
          "font-weight=\"bold\">{}</text>\n",
          b.min_x, bed.depth - b.max_y - 1.5, stroke[style], xml_text(item.label));
    }
    out += "</g>\n";
  }
  out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"4\" fill=\"#555\">{}</text>\n",
                     spacing, total_h - 8, xml_text(text.legend));
  out += "</svg>\n";
  return out;
}

}  // namespace zipfab::geometry

#include "geometry/layout_svg.hpp"

#include <fmt/format.h>

#include <cmath>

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

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

}  // namespace

std::string LayoutSvg::render(const std::string& title, const std::vector<Plate>& plates,
                              const std::vector<Segment>& segments,
                              const std::vector<Polygons2>& teeth,
                              const std::vector<Point2>& labels, SvgBed bed) {
  const double spacing = 30, header = 24;
  const double total_w = plates.size() * (bed.width + spacing) + spacing;
  const double total_h = bed.depth + header + 2 * spacing;
  std::string out = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}mm\" height=\"{1:.0f}mm\" "
      "viewBox=\"0 0 {0:.1f} "
      "{1:.1f}\" font-family=\"sans-serif\">\n"
      "<title>{2}</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      total_w, total_h, escape(title));
  out += fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"7\">{}: {} plate{}, {} segments</text>\n",
      spacing, 14.0, escape(title), plates.size(), plates.size() == 1 ? "" : "s", segments.size());
  const char* fill[2] = {"#e8a0a0", "#a0b8e8"};
  const char* stroke[2] = {"#902020", "#203c90"};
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
      const Segment& s = segments[placement.segment];
      for (int i : s.teeth)
        out += fmt::format(
            "<path d=\"{}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"0.2\" "
            "fill-rule=\"nonzero\"/>\n",
            path_data(teeth[i], placement.transform, bed.depth, 0), fill[s.chain], stroke[s.chain]);
      for (int i : s.teeth) {
        const Point2 p = placement.transform.apply(labels[i]);
        out += fmt::format(
            "<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"3\" text-anchor=\"middle\" "
            "dominant-baseline=\"middle\">{}</text>\n",
            p.x, bed.depth - p.y, i + 1);
      }
      // The mesh strip over the feet, drawn over them: that is where the operator lays it.
      out += fmt::format(
          "<path d=\"{}\" fill=\"#ffd400\" fill-opacity=\"0.35\" stroke=\"#b08c00\" "
          "stroke-width=\"0.3\" "
          "stroke-dasharray=\"1.5 1\"/>\n",
          path_data(s.mesh_area, placement.transform, bed.depth, 0));
      const Box2& b = placement.box;
      out += fmt::format(
          "<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"4.5\" fill=\"{}\" font-weight=\"bold\">S{} "
          "· chain {} · teeth "
          "{}–{}</text>\n",
          b.min_x, bed.depth - b.max_y - 1.5, stroke[s.chain], s.number, s.chain == 0 ? "A" : "B",
          s.first() + 1, s.last() + 1);
    }
    out += "</g>\n";
  }
  out += fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"4\" fill=\"#555\">yellow: lay the mesh here "
      "after the lower "
      "layers; numbers: assembly order (zip tooth 1, 2, 3, … each swings in about its "
      "pivot)</text>\n",
      spacing, total_h - 8);
  out += "</svg>\n";
  return out;
}

}  // namespace zipfab::geometry

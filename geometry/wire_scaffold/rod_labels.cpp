#include "geometry/wire_scaffold/rod_labels.hpp"

#include <fmt/format.h>

#include <cmath>

#include "geometry/xml_text.hpp"

namespace zipfab::geometry::wire_scaffold {

std::string RodLabels::render(const std::string& title, const FrameModel& model,
                              const std::vector<double>& cut_length_mm) {
  constexpr double margin = 15, gap = 5, sheet_width = 210;
  const std::size_t count = model.rods.size();
  const std::size_t rows = (count + columns - 1) / columns;
  const double height = std::max(297.0, 2 * margin + 12 + rows * (tag_height_mm + gap));
  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}mm\" height=\"{1:.0f}mm\" "
      "viewBox=\"0 0 {0:.0f} {1:.0f}\" font-family=\"sans-serif\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{2:.0f}\" y=\"{3:.0f}\" font-size=\"5\" font-weight=\"bold\">{4}: rod "
      "labels</text>\n"
      "<text x=\"{2:.0f}\" y=\"{3:.0f}\" dy=\"5.5\" font-size=\"3.5\">print at 100 %, cut along "
      "the dashed lines, wrap each round its rod as a flag</text>\n",
      sheet_width, height, margin, margin, xml_text(title));
  for (std::size_t r = 0; r < count; ++r) {
    const double x = margin + static_cast<double>(r % columns) * (tag_width_mm + gap);
    const double y = margin + 10 + static_cast<double>(r / columns) * (tag_height_mm + gap);
    const auto [a, b] = model.rods[r];
    const double cut = r < cut_length_mm.size() ? cut_length_mm[r] : std::nan("");
    out += fmt::format(
        "<g transform=\"translate({:.1f} {:.1f})\">"
        "<rect width=\"{:.0f}\" height=\"{:.0f}\" fill=\"none\" stroke=\"#444\" "
        "stroke-width=\"0.3\" stroke-dasharray=\"2 1.5\"/>"
        "<text x=\"3\" y=\"10\" font-size=\"8\" font-weight=\"bold\">R{}</text>"
        "<text x=\"26\" y=\"9\" font-size=\"4.2\">connectors {} – {}</text>"
        "<text x=\"26\" y=\"15\" font-size=\"4.2\">cut {:.1f} mm</text>"
        "<text x=\"3\" y=\"21\" font-size=\"3.4\" fill=\"#555\">Ø {:g} mm, straight</text>"
        "</g>\n",
        x, y, tag_width_mm, tag_height_mm, r, a, b, cut, model.section.diameter_mm);
  }
  out += "</svg>\n";
  return out;
}

}  // namespace zipfab::geometry::wire_scaffold

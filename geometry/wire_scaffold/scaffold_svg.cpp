// ScaffoldSvg: three orthographic views side by side, scaled alike, with a legend below.
#include "geometry/wire_scaffold/scaffold_svg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "geometry/vec3_ops.hpp"
#include "geometry/xml_text.hpp"

namespace zipfab::geometry::wire_scaffold {

namespace {

// An orthographic view: where a point lands is its component along `right` and along `up`.
struct View {
  const char* name;
  Vec3 right;
  Vec3 up;
};
const std::array<View, 3> kViews = {{
    {"top (X right, Y up)", {1, 0, 0}, {0, 1, 0}},
    {"front (X right, Z up)", {1, 0, 0}, {0, 0, 1}},
    // Seen from the front right, above: the view a person reads the frame from.
    {"isometric (from +X -Y +Z)",
     {1 / std::numbers::sqrt2, 1 / std::numbers::sqrt2, 0},
     {-1 / std::numbers::sqrt3 / std::numbers::sqrt2, 1 / std::numbers::sqrt3 / std::numbers::sqrt2,
      2 / std::numbers::sqrt3 / std::numbers::sqrt2}},
}};

double along(const Vec3& p, const Vec3& axis) {
  return p.x * axis.x + p.y * axis.y + p.z * axis.z;
}

struct Extent {
  double min_right = std::numeric_limits<double>::max(), max_right = -min_right;
  double min_up = std::numeric_limits<double>::max(), max_up = -min_up;
};

Extent extent_of(const FrameModel& model, const View& view) {
  Extent e;
  for (const auto& p : model.nodes_mm) {
    e.min_right = std::min(e.min_right, along(p, view.right));
    e.max_right = std::max(e.max_right, along(p, view.right));
    e.min_up = std::min(e.min_up, along(p, view.up));
    e.max_up = std::max(e.max_up, along(p, view.up));
  }
  return e;
}

// The connectors' numbers, one label per place: nodes that one view puts on the same spot
// (a cube's corners from the top) share it, "0, 4".
std::string labels_svg(const std::vector<std::pair<double, double>>& at_px) {
  std::vector<bool> done(at_px.size(), false);
  std::string out;
  for (std::size_t n = 0; n < at_px.size(); ++n) {
    if (done[n]) continue;
    std::string text = std::to_string(n);
    for (std::size_t m = n + 1; m < at_px.size(); ++m)
      if (!done[m] &&
          std::hypot(at_px[m].first - at_px[n].first, at_px[m].second - at_px[n].second) < 4) {
        text += ", " + std::to_string(m);
        done[m] = true;
      }
    out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"10\">{}</text>\n",
                       at_px[n].first + 7, at_px[n].second - 6, text);
  }
  return out;
}

// One view: the rods by stress (most stressed drawn last, on top), then the connectors.
std::string view_svg(const View& view, const FrameModel& model, const FrameSolution& solution,
                     double yield_MPa, double scale, double box_px) {
  const Extent e = extent_of(model, view);
  auto x_of = [&](const Vec3& p) {
    return (along(p, view.right) - e.min_right) * scale +
           (box_px - (e.max_right - e.min_right) * scale) / 2;
  };
  auto y_of = [&](const Vec3& p) {
    return box_px -
           ((along(p, view.up) - e.min_up) * scale + (box_px - (e.max_up - e.min_up) * scale) / 2);
  };
  std::string out = fmt::format(
      "<rect width=\"{0:.0f}\" height=\"{0:.0f}\" fill=\"#fafaf7\" stroke=\"#999\"/>\n"
      "<text x=\"0\" y=\"-6\" font-size=\"12\">{1}</text>\n",
      box_px, view.name);
  std::vector<std::size_t> order(model.rods.size());
  for (std::size_t r = 0; r < order.size(); ++r) order[r] = r;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return solution.rod_stress_MPa[a] < solution.rod_stress_MPa[b];
  });
  for (std::size_t r : order) {
    const Vec3& a = model.nodes_mm[static_cast<std::size_t>(model.rods[r].first)];
    const Vec3& b = model.nodes_mm[static_cast<std::size_t>(model.rods[r].second)];
    out += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
        "stroke-width=\"3\" stroke-linecap=\"round\"><title>rod {}: {:.1f} MPa</title></line>\n",
        x_of(a), y_of(a), x_of(b), y_of(b),
        ScaffoldSvg::stress_colour(solution.rod_stress_MPa[r] / yield_MPa), r,
        solution.rod_stress_MPa[r]);
  }
  std::vector<bool> supported(model.nodes_mm.size(), false);
  for (const auto& [node, support] : model.supports)
    supported[static_cast<std::size_t>(node)] = true;
  std::vector<std::pair<double, double>> at_px;
  for (std::size_t n = 0; n < model.nodes_mm.size(); ++n) {
    const double x = x_of(model.nodes_mm[n]), y = y_of(model.nodes_mm[n]);
    at_px.emplace_back(x, y);
    if (supported[n])
      out += fmt::format("<path d=\"M{0:.1f},{1:.1f} l-7,12 h14 z\" fill=\"#555\"/>\n", x, y + 2);
    out += fmt::format(
        "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"5\" fill=\"white\" stroke=\"black\"/>\n", x, y);
  }
  out += labels_svg(at_px);
  for (const auto& load : model.loads) {
    const Vec3& p = model.nodes_mm[static_cast<std::size_t>(load.node)];
    const double fx = along(load.force_N, view.right), fy = along(load.force_N, view.up);
    const double length = std::hypot(fx, fy);
    if (length < 1e-9 * std::max(1.0, norm(load.force_N))) continue;  // end-on: not drawn
    const double ux = fx / length * 28, uy = -fy / length * 28;
    out += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#c60\" "
        "stroke-width=\"2\" marker-end=\"url(#arrow)\"/>\n",
        x_of(p) - ux, y_of(p) - uy, x_of(p) - ux * 0.25, y_of(p) - uy * 0.25);
  }
  return out;
}

std::string legend_svg(double yield_MPa, double max_MPa, double width_px) {
  std::string out = "<defs><linearGradient id=\"scale\">";
  for (int k = 0; k <= 10; ++k)
    out += fmt::format("<stop offset=\"{:.1f}\" stop-color=\"{}\"/>", k / 10.0,
                       ScaffoldSvg::stress_colour(k / 10.0));
  out += "</linearGradient></defs>\n";
  out += fmt::format(
      "<rect x=\"0\" y=\"0\" width=\"{0:.0f}\" height=\"12\" fill=\"url(#scale)\" "
      "stroke=\"#666\"/>\n"
      "<text x=\"0\" y=\"28\" font-size=\"11\">0 MPa</text>"
      "<text x=\"{0:.0f}\" y=\"28\" font-size=\"11\" text-anchor=\"end\">yield {1:.0f} MPa</text>"
      "<rect x=\"{5:.0f}\" y=\"0\" width=\"24\" height=\"12\" fill=\"{6}\" stroke=\"#666\"/>"
      "<text x=\"{5:.0f}\" y=\"28\" font-size=\"11\">past yield</text>\n"
      "<text x=\"{2:.0f}\" y=\"10\" font-size=\"11\">rod stress (von Mises); the most stressed rod "
      "{3:.1f} MPa = {4:.0f} % of yield; triangles: supports; arrows: loads</text>\n",
      width_px, yield_MPa, width_px + 90, max_MPa, 100 * max_MPa / yield_MPa, width_px + 14,
      ScaffoldSvg::stress_colour(2));
  return out;
}

}  // namespace

std::string ScaffoldSvg::stress_colour(double fraction) {
  if (!(fraction <= 1.0)) return "#5a0010";  // past yield (or not a number)
  fraction = std::max(0.0, fraction);
  // Blue (0) → cyan-green → yellow → red (1), as stress plots go.
  constexpr std::array<std::array<double, 3>, 5> stops = {
      {{40, 80, 200}, {40, 170, 200}, {90, 190, 90}, {240, 200, 40}, {210, 30, 30}}};
  const double at = fraction * (stops.size() - 1);
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(at), stops.size() - 2);
  const double t = at - static_cast<double>(k);
  auto channel = [&](int c) {
    return static_cast<int>(std::lround(stops[k][c] + t * (stops[k + 1][c] - stops[k][c])));
  };
  return fmt::format("#{:02x}{:02x}{:02x}", channel(0), channel(1), channel(2));
}

std::string ScaffoldSvg::render(const std::string& title, const FrameModel& model,
                                const FrameSolution& solution, double yield_MPa) {
  constexpr double box_px = 300, gap_px = 20, margin_px = 20, header_px = 48;
  // One scale for every view (px per mm), from the widest of them.
  double largest_mm = 1e-9;
  for (const View& view : kViews) {
    const Extent e = extent_of(model, view);
    largest_mm = std::max({largest_mm, e.max_right - e.min_right, e.max_up - e.min_up});
  }
  const double scale = (box_px - 40) / largest_mm;
  const double width = 2 * margin_px + 3 * box_px + 2 * gap_px;
  const double height = header_px + box_px + 80;
  const double max_MPa =
      solution.rod_stress_MPa.empty()
          ? 0.0
          : *std::max_element(solution.rod_stress_MPa.begin(), solution.rod_stress_MPa.end());
  std::string out = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" "
      "viewBox=\"0 0 {0:.0f} {1:.0f}\" font-family=\"sans-serif\">\n"
      "<title>{2}</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"6\" "
      "markerHeight=\"6\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#c60\"/>"
      "</marker></defs>\n"
      "<text x=\"{3:.0f}\" y=\"20\" font-size=\"14\">{2}: {4} connectors, {5} rods of "
      "{6:.3f} mm</text>\n",
      width, height, xml_text(title), margin_px, model.nodes_mm.size(), model.rods.size(),
      model.section.diameter_mm);
  for (std::size_t v = 0; v < kViews.size(); ++v) {
    out += fmt::format("<g transform=\"translate({:.0f},{:.0f})\">\n",
                       margin_px + v * (box_px + gap_px), header_px);
    out += view_svg(kViews[v], model, solution, yield_MPa, scale, box_px);
    out += "</g>\n";
  }
  out += fmt::format("<g transform=\"translate({:.0f},{:.0f})\">\n", margin_px,
                     header_px + box_px + 20);
  out += legend_svg(yield_MPa, max_MPa, 260);
  out += "</g>\n</svg>\n";
  return out;
}

}  // namespace zipfab::geometry::wire_scaffold

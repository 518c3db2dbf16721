#include "geometry/wire_scaffold/clearance_coupon.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "geometry/prism_builder.hpp"

namespace zipfab::geometry::wire_scaffold {

ClearanceCoupon ClearanceCoupon::for_rod(double rod_diameter_mm) {
  ClearanceCoupon coupon;
  const double d = rod_diameter_mm;
  coupon.rod_diameter_mm = d;
  coupon.wall_mm = std::max(2.0, 0.4 * d);     // as connector_specs
  coupon.height_mm = std::max(10.0, 2.5 * d);  // as connector_specs: the socket's depth
  // 2 mm between two bores' walls, and 4 mm between two bores' groups of notches (6 at most).
  const double pitch =
      std::max(d + 0.3 + 2 * coupon.wall_mm + 2, 5 * notch_pitch_mm + notch_mm + 4);
  for (int k = 0; k <= 6; ++k) {
    coupon.clearances_mm.push_back(0.05 * k);
    coupon.bore_x_mm.push_back(pitch / 2 + pitch * k);
  }
  coupon.length_mm = pitch * 7;
  coupon.depth_mm = d + 0.3 + 2 * coupon.wall_mm + 2 * notch_mm;
  return coupon;
}

Polygons2 ClearanceCoupon::outline() const {
  using namespace poly;
  const double half = depth_mm / 2;
  ClipperLib::Paths holes;
  for (std::size_t k = 0; k < clearances_mm.size(); ++k) {
    holes.push_back(
        to_paths({circle({bore_x_mm[k], 0}, (rod_diameter_mm + clearances_mm[k]) / 2, 96)})
            .front());
    // k notches, centred under the bore, in the front edge (y = -half).
    for (std::size_t n = 0; n < k; ++n) {
      const double x = bore_x_mm[k] + (static_cast<double>(n) - (k - 1) / 2.0) * notch_pitch_mm;
      holes.push_back(
          to_paths({rectangle(x - notch_mm / 2, -half - 1, x + notch_mm / 2, -half + notch_mm)})
              .front());
    }
  }
  return to_polygons(subtract(to_paths({rectangle(0, -half, length_mm, half)}), holes));
}

TriangleMesh ClearanceCoupon::mesh(const std::string& source) const {
  TriangleMesh mesh(source);
  PrismBuilder::add_flat(mesh, outline(), 0, height_mm);
  return mesh;
}

PlateItem ClearanceCoupon::item() const {
  PlateItem item;
  item.label = fmt::format("clearance coupon, {:g} mm rods: bores +0.00 … +0.30 mm, left to right",
                           rod_diameter_mm);
  ItemPiece piece;
  piece.outline = outline();
  piece.label_at = {length_mm / 2, 0};
  piece.label = "";  // the item's label says it all
  item.pieces.push_back(std::move(piece));
  return item;
}

}  // namespace zipfab::geometry::wire_scaffold

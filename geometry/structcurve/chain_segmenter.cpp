#include "geometry/structcurve/chain_segmenter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace zipfab::geometry::structcurve {

bool ChainSegmenter::self_intersects(const FlatChain& flat, const std::vector<int>& teeth,
                                     double tolerance) {
  const auto& all = flat.teeth();
  std::vector<Polygons2> outline;
  std::vector<Box2> boxes;
  for (int i : teeth) {
    outline.push_back(all[i].footprint());
    boxes.push_back(poly::bounds(outline.back()));
  }
  for (std::size_t a = 0; a < teeth.size(); ++a)
    for (std::size_t b = a + 2; b < teeth.size(); ++b) {  // neighbours (a, a+1) are cleared apart
      if (!boxes[a].overlaps(boxes[b], tolerance)) continue;
      if (poly::distance(outline[a], outline[b]) < tolerance - 1e-3) return true;
    }
  return false;
}

namespace {

struct Outlines {
  const FlatChain& flat;
  std::vector<std::vector<Point2>> hulls;

  explicit Outlines(const FlatChain& f) : flat(f) {
    const auto& teeth = flat.teeth();
    hulls.resize(teeth.size());
    for (std::size_t i = 0; i < teeth.size(); ++i) {
      std::vector<Point2> points;
      for (const auto& polygon : teeth[i].footprint())
        points.insert(points.end(), polygon.begin(), polygon.end());
      hulls[i] = BedFit::convex_hull(points);
    }
  }
  std::vector<Point2> points(const std::vector<int>& members, std::size_t begin, std::size_t end,
                             int chain) const {
    std::vector<Point2> out;
    for (std::size_t k = begin; k < end; ++k)
      out.insert(out.end(), hulls[members[k]].begin(), hulls[members[k]].end());
    for (const auto& polygon : flat.mesh_area(chain, members[begin], members[end - 1]))
      out.insert(out.end(), polygon.begin(), polygon.end());
    return out;
  }
  bool fits(const std::vector<int>& members, std::size_t begin, std::size_t end, int chain,
            BedArea bed) const {
    return BedFit::fit(points(members, begin, end, chain), bed).fits;
  }
};

std::vector<int> members_of(const FlatChain& flat, int chain) {
  std::vector<int> members;
  for (const auto& tooth : flat.teeth())
    if (tooth.chain == chain) members.push_back(tooth.index);
  return members;
}

// Greedy boundaries: the longest fitting run from each start (doubling, then bisection).
std::vector<std::size_t> greedy_cuts(const Outlines& o, const std::vector<int>& members, int chain,
                                     BedArea bed, std::size_t max_teeth) {
  std::vector<std::size_t> cuts = {0};
  std::size_t start = 0;
  while (start < members.size()) {
    if (!o.fits(members, start, start + 1, chain, bed))
      throw DesignError(
          fmt::format("tooth {} does not fit the bed ({:.0f} × {:.0f} mm after margins) even alone",
                      members[start] + 1, bed.width, bed.depth));
    const std::size_t limit = std::min(members.size(), start + max_teeth);
    std::size_t good = start + 1, step = 1;
    while (good < limit) {
      const std::size_t trial = std::min(limit, good + step);
      if (!o.fits(members, start, trial, chain, bed)) break;
      good = trial;
      step *= 2;
    }
    std::size_t hi = std::min(limit, good + step);
    if (hi > good && o.fits(members, start, hi, chain, bed)) good = hi;
    while (hi - good > 1) {
      const std::size_t mid = (good + hi) / 2;
      (o.fits(members, start, mid, chain, bed) ? good : hi) = mid;
    }
    cuts.push_back(good);
    start = good;
  }
  return cuts;
}

}  // namespace

int ChainSegmenter::longest_fit(const FlatChain& flat, BedArea bed) {
  const Outlines o(flat);
  std::size_t longest = 1;
  for (int chain : {0, 1}) {
    const auto members = members_of(flat, chain);
    if (members.empty()) continue;
    const auto cuts = greedy_cuts(o, members, chain, bed, members.size());
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k)
      longest = std::max(longest, cuts[k + 1] - cuts[k]);
  }
  return static_cast<int>(longest);
}

std::vector<Segment> ChainSegmenter::segment(const FlatChain& flat, BedArea bed, double tolerance,
                                             int max_teeth) {
  const Outlines o(flat);
  std::vector<Segment> out;
  for (int chain : {0, 1}) {
    const auto members = members_of(flat, chain);
    if (members.empty()) continue;
    const std::size_t cap = max_teeth > 0 ? static_cast<std::size_t>(max_teeth) : members.size();
    auto cuts = greedy_cuts(o, members, chain, bed, cap);
    // Share the teeth evenly among as many segments, when every even share fits.
    const std::size_t count = cuts.size() - 1;
    std::vector<std::size_t> even = {0};
    for (std::size_t k = 1; k <= count; ++k) even.push_back(members.size() * k / count);
    bool even_fits = true;
    for (std::size_t k = 0; k < count && even_fits; ++k)
      even_fits = even[k + 1] - even[k] <= cap && o.fits(members, even[k], even[k + 1], chain, bed);
    if (even_fits) cuts = even;

    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      // Halve while it overlaps itself.
      std::vector<std::pair<std::vector<int>, int>> pending = {
          {std::vector<int>(members.begin() + static_cast<std::ptrdiff_t>(cuts[k]),
                            members.begin() + static_cast<std::ptrdiff_t>(cuts[k + 1])),
           0}};
      while (!pending.empty()) {
        auto [piece, halvings] = pending.back();
        pending.pop_back();
        if (piece.size() > 1 && self_intersects(flat, piece, tolerance)) {
          const std::size_t half = piece.size() / 2;
          // The later half goes first onto the stack, so the earlier half is finished first.
          pending.push_back(
              {std::vector<int>(piece.begin() + static_cast<std::ptrdiff_t>(half), piece.end()),
               halvings + 1});
          pending.push_back(
              {std::vector<int>(piece.begin(), piece.begin() + static_cast<std::ptrdiff_t>(half)),
               halvings + 1});
          continue;
        }
        Segment s;
        s.chain = chain;
        s.teeth = std::move(piece);
        s.halvings = halvings;
        s.mesh_area = flat.mesh_area(chain, s.first(), s.last());
        out.push_back(std::move(s));
      }
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Segment& a, const Segment& b) { return a.first() < b.first(); });
  for (std::size_t k = 0; k < out.size(); ++k) out[k].number = static_cast<int>(k + 1);
  return out;
}

}  // namespace zipfab::geometry::structcurve

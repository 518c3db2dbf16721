// A curve, its frames, a template, the chain and its flat layout, built in one go for tests.
#pragma once

#include <vector>

#include "geometry/structcurve/chain_flattening.hpp"
#include "geometry/structcurve/tooth_clearance.hpp"
#include "tests/geometry/structcurve/design_test_curves.hpp"

namespace zipfab::geometry::structcurve::test {

struct BuiltChain {
  BezierSpline spline;
  CurveFrames frames;
  ToothTemplate tooth_template;
  ToothChain chain;
  FlatChain flat;
  BuiltChain(std::vector<Vec3> points, double theta, const char* name = "revolute-a",
             double tolerance = 0.8, bool cleared = true)
      : spline(std::move(points)),
        frames(spline, std::vector<double>(spline.control_points().size(), theta)),
        tooth_template(ToothTemplate::make(name, {}, tolerance)),
        chain(ToothChain::lay_out(tooth_template, frames)),
        flat(ChainFlattening::flatten(chain)) {
    if (cleared) ToothClearance::apply(flat, tolerance);
  }
};

}  // namespace zipfab::geometry::structcurve::test

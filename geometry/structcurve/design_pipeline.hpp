// DesignPipeline: a StructCurve design to plates: spline, frames, template (checked), chain,
// curvature check, flattening, clearance, segments, plates; and its outputs (plate STLs,
// assembled STL, layout SVG, design manifest).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/design_output.hpp"
#include "geometry/plate_packer.hpp"
#include "geometry/structcurve/chain_flattening.hpp"
#include "geometry/structcurve/chain_segmenter.hpp"
#include "geometry/structcurve/curvature_limit.hpp"
#include "geometry/structcurve/design.hpp"
#include "geometry/structcurve/template_check.hpp"
#include "geometry/structcurve/tooth_chain.hpp"
#include "profiles/settings.hpp"

namespace zipfab::profiles {
class ProfileLoader;
}

namespace zipfab::geometry::structcurve {

class DesignPipeline {
 public:
  struct Options {
    bool check_template = true;  // prove the template at the design's parameters first
    double segment_gap = 5;      // mm between segments on a plate
  };

  // Loads the profiles the design names (its `set:` and --set overrides last) and runs every
  // stage up to the plates. DesignError (or another InputError) on a design it cannot make.
  DesignPipeline(Design design, const profiles::ProfileLoader& loader);
  DesignPipeline(Design design, const profiles::ProfileLoader& loader, Options options);

  const Design& design() const { return design_; }
  const profiles::Settings& settings() const { return settings_; }
  const BezierSpline& spline() const { return *spline_; }
  const CurveFrames& frames() const { return *frames_; }
  const ToothTemplate& tooth_template() const { return *template_; }
  const std::optional<TemplateCheckReport>& template_check() const { return check_; }
  const CurvatureLimits& limits() const { return limits_; }
  const ToothChain& chain() const { return *chain_; }
  const FlatChain& flat() const { return *flat_; }
  const std::vector<Segment>& segments() const { return segments_; }
  const std::vector<Plate>& plates() const { return plates_; }
  BedArea bed() const { return bed_; }
  double bed_margin() const { return margin_; }
  // Seconds per stage, in order, for the bench.
  const std::vector<std::pair<std::string, double>>& timings() const { return timings_; }

  // The segments as items to pack and draw: every tooth numbered, the mesh strip, the label.
  std::vector<PlateItem> plate_items(const std::vector<Segment>& segments) const;
  // The printed teeth of a plate as closed shells in bed coordinates (bottom face at Z 0).
  TriangleMesh plate_mesh(const Plate& plate) const;
  // The same teeth one mesh each, in print order, named "plate-<n> tooth <i>".
  std::vector<TriangleMesh> plate_parts(const Plate& plate) const;
  TriangleMesh assembled_mesh() const;
  std::string layout_svg() const;
  nlohmann::json manifest() const;
  std::string summary() const;

  static std::string plate_stem(int number) { return "plate-" + std::to_string(number); }
  // plate-<n>.stl, assembled.stl, layout.svg; the manifest is left to the caller (it may add
  // the G-code files) — see manifest().
  void write_geometry(DesignOutput& out) const;

 private:
  void run();

  Design design_;
  Options options_;
  profiles::Settings settings_;
  BedArea bed_;
  double margin_ = 0, bed_width_ = 0, bed_depth_ = 0;
  std::unique_ptr<BezierSpline> spline_;
  std::unique_ptr<CurveFrames> frames_;
  std::unique_ptr<ToothTemplate> template_;
  std::optional<TemplateCheckReport> check_;
  CurvatureLimits limits_;
  std::unique_ptr<ToothChain> chain_;
  std::unique_ptr<FlatChain> flat_;
  std::vector<Segment> segments_;
  std::vector<PlateItem> items_;  // one per segment
  std::vector<Plate> plates_;
  std::vector<std::pair<std::string, double>> timings_;
};

}  // namespace zipfab::geometry::structcurve

// DesignPipeline: a StructCurve design to plates: spline, frames, template (checked), chain,
// curvature check, flattening, clearance, segments, plates; and what its build is made of (the
// plates' teeth, the assembled shape, the layout SVG, its manifest part, its summary).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/design_file.hpp"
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

struct DesignPipelineOptions {
  bool check_template = true;  // prove the template at the design's parameters first
  double segment_gap = 5;      // mm between segments on a plate
};

class DesignPipeline {
 public:
  using Options = DesignPipelineOptions;

  // Runs every stage up to the plates with the header's settings (DesignFile::settings).
  // DesignError (or another InputError) on a design it cannot make.
  DesignPipeline(const DesignHeader& header, Design design, const profiles::Settings& settings,
                 Options options = {});
  // The same for a parsed file, its settings loaded with `loader`.
  DesignPipeline(const DesignFile& file, const profiles::ProfileLoader& loader,
                 Options options = {});

  const DesignHeader& header() const { return header_; }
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
  // The printed teeth of a plate, one closed shell each in bed coordinates (bottom face at Z 0),
  // in print order, named "plate-<n> tooth <i>".
  std::vector<TriangleMesh> plate_parts(const Plate& plate) const;
  TriangleMesh assembled_mesh() const;
  std::string layout_svg() const;
  // The StructCurve's part of design.manifest.json (template, curve, teeth, segments, frames,
  // assembly) and its fields of one plate (segments, box).
  nlohmann::json manifest() const;
  nlohmann::json plate_manifest(const Plate& plate) const;
  std::string summary() const;

  static std::string plate_stem(int number) { return "plate-" + std::to_string(number); }

 private:
  void run();
  nlohmann::json template_json() const;  // the tooth template and its check
  nlohmann::json frames_json() const;    // each tooth's frame on the curve and on the plate

  DesignHeader header_;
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

// ScaffoldPipeline: a wire_scaffold design to plates (spec 001): the rod material, the scaffold
// graph (auto, sections or explicit), supports and loads, the frame analysis and refinement, the
// connectors (built, turned for printing and packed onto bed-sized plates) and what its build is
// made of: the plates' parts, the FEA report, the cut list, the assembly steps, the drawings, the
// labels, its manifest part and its summary.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/design_file.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/plate_packer.hpp"
#include "geometry/repair_report.hpp"
#include "geometry/wire_scaffold/clearance_coupon.hpp"
#include "geometry/wire_scaffold/connector_spec.hpp"
#include "geometry/wire_scaffold/refinement_loop.hpp"
#include "geometry/wire_scaffold/rod_buckling.hpp"
#include "geometry/wire_scaffold/scaffold_design.hpp"
#include "profiles/rod_material.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry::wire_scaffold {

class ScaffoldPipeline {
 public:
  // Runs every stage up to the plates. DesignError (or another InputError) naming the design
  // file and what is at fault for a design it cannot make.
  ScaffoldPipeline(const DesignHeader& header, ScaffoldDesign design,
                   const profiles::Settings& settings, const profiles::ProfileLoader& loader);

  const profiles::RodMaterial& rod() const { return rod_; }
  const FrameModel& model() const { return report_.model; }  // the refined scaffold
  const std::vector<ConnectorSpec>& specs() const { return specs_; }
  // Each node's connector as printed: standing on its flat (ConnectorSpec::down_direction along
  // −Z, bottom at z = 0), the node over x = y = 0; empty when the design prints the coupon.
  const std::vector<TriangleMesh>& connectors() const { return connectors_; }
  const std::vector<Plate>& plates() const { return plates_; }
  // The plates' settings: the design's, with no mesh pause, at least 3 walls and 100 % infill
  // (unless the design's overrides give one).
  const profiles::Settings& print_settings() const { return print_settings_; }
  const std::vector<std::pair<std::string, double>>& timings() const { return timings_; }

  // A plate's parts in bed coordinates, named "plate-<n> connector <node>" (or "... coupon").
  std::vector<TriangleMesh> plate_parts(const Plate& plate) const;
  std::string layout_svg() const;
  std::string scaffold_svg() const;
  std::string assembly_md() const;
  std::string cut_list_csv() const;
  std::string labels_svg() const;
  nlohmann::json fea_report() const;
  nlohmann::json manifest() const;
  nlohmann::json plate_manifest(const Plate& plate) const;
  std::string summary() const;

 private:
  void run(const profiles::Settings& settings, const profiles::ProfileLoader& loader);
  static profiles::Settings connector_settings(const profiles::Settings& settings);
  FrameModel graph(const profiles::Settings& settings);
  void build_connectors();
  void pack(const profiles::Settings& settings);
  std::string where() const { return header_.source; }

  DesignHeader header_;
  ScaffoldDesign design_;
  profiles::RodMaterial rod_;
  std::optional<RepairReport> repair_;
  FrameModel initial_;
  RefinementReport report_;
  std::vector<RodBuckling> buckling_;  // of the refined scaffold, per rod
  std::vector<ConnectorSpec> specs_;
  std::vector<double> cut_lengths_mm_;
  std::vector<TriangleMesh> connectors_;
  std::optional<ClearanceCoupon> coupon_;
  std::vector<PlateItem> items_;
  std::vector<int> item_nodes_;  // the node of each item; −1: the coupon
  std::vector<Plate> plates_;
  profiles::Settings print_settings_;
  BuildVolume volume_;
  std::vector<std::pair<std::string, double>> timings_;
};

}  // namespace zipfab::geometry::wire_scaffold

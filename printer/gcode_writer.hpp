// GcodeWriter: writes a sliced LayerStack as G-code for one printer flavour (the only G-code
// writer).
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "geometry/arc_fitter.hpp"
#include "geometry/toolpath.hpp"
#include "printer/firmware_pause.hpp"
#include "printer/gcode_flavour.hpp"
#include "printer/link_budget.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::printer {

// What was written, for the summary and the manifest.
struct GcodeSummary {
  double filament_mm = 0;       // sum of the E written for extrusions (retractions excluded)
  double filament_g = 0;        // filament_mm × filament area × filament_density_g_cm3
  double estimated_time_s = 0;  // motion only (printer/gcode_time_estimate.hpp)
  int layer_count = 0;
  bool has_extrusion = false;
  geometry::BoundingBox3 extrusion_box;  // of every extrusion move's end points, as written
  std::size_t lines = 0;
  std::size_t bytes = 0;
  std::vector<std::size_t> layer_lines;  // 1-based line of each layer's ";LAYER:" comment
  std::vector<LayerLoad> layer_loads;    // what each layer costs the serial link
  std::vector<geometry::PausePoint> pauses;
  std::vector<std::size_t> pause_lines;  // 1-based line of each "@pause" or firmware sequence
};

// The layout of the file (docs/gcode.md; numbers: printer/gcode_format.hpp):
//   header comments (generator, flavour, E mode, printer, material, mesh, layers, temperatures)
//   M140 S<first bed> and the first-layer hotend target, each unless the start G-code sets that
//   heater itself (as PrusaSlicer and Cura do), the start G-code (settings.expand_template),
//   then bed and hotend waits unless the start G-code already waits for them, G90, M82|M83,
//   G92 E0, M107, [klipper: SET_PRINT_STATS_INFO TOTAL_LAYER]
//   per layer: ;LAYER:<i>  ;Z:<z>  [;REGION:<r> when it changes]  [klipper: CURRENT_LAYER]
//     [layer 1: hotend/bed to their later temperatures if different]
//     [layer fan_start_layer: M106 S<0..255>]
//     layers with paths: [absolute E: G92 E0]  G1 Z<z> at max_z_speed_mm_s, then per path:
//       ;TYPE:<feature> when it changes, travel (G0) with retraction when longer than
//       retract_min_travel (and travel_lift), unretract, G1 X Y E ... (closed: back to the start;
//       arc_fitting: G2|G3 X Y I J E for runs that lie on a circle within path_deviation_mm)
//       at the feature's speed, slowed on a layer shorter than min_layer_time_s or one whose
//       lines would come faster than link_line_rate_percent of the serial link
//     after the pause layer: "@pause mesh layer=<i> z=<z.3f>" (host) or the firmware sequence
//   M107, the end G-code, summary comments (filament, time).
// E per mm of path = flow × extrusion_multiplier × width × layer height / (π d² / 4)
// (rectangular cross-section, as CuraEngine). E is computed from the rounded coordinates that
// are written, so a reader recovers each move's E per mm to the E precision. Absolute E is
// reset with G92 E0 at every layer that extrudes, so the numbers stay small enough for the
// firmware's single-precision floats. F is written only when it changes (for G0 and G1
// separately as well as together, so firmware with a separate G0 feed rate agrees).
class GcodeWriter {
 public:
  // Reads every setting the writer uses; expands the start and end templates (an unknown
  // placeholder is an InputError naming the template).
  explicit GcodeWriter(const profiles::Settings& settings);

  GcodeSummary write(const geometry::LayerStack& stack, std::ostream& out) const;

  GcodeFlavour flavour() const { return flavour_; }
  PauseMode pause_mode() const { return pause_.mode; }
  bool relative_e() const { return relative_e_; }
  const std::string& start_gcode() const { return start_gcode_; }  // expanded
  const std::string& end_gcode() const { return end_gcode_; }      // expanded

  // E per mm of path for a width, layer height and flow (extrusion_multiplier applied).
  double e_per_mm(double width, double layer_height, double flow) const;
  double filament_area_mm2() const { return filament_area_mm2_; }

 private:
  friend class GcodeWriteSession;
  // The header comments (printer/gcode_header.cpp).
  void write_header(const geometry::LayerStack& stack, std::string& out) const;

  GcodeFlavour flavour_;
  bool relative_e_;
  std::string start_gcode_, end_gcode_;
  bool start_waits_hotend_ = false, start_waits_bed_ = false;
  bool start_sets_hotend_ = false, start_sets_bed_ = false;
  std::string printer_name_, material_name_, mesh_name_;
  double layer_height_, first_layer_height_, line_width_, nozzle_diameter_;
  double filament_diameter_, filament_area_mm2_, filament_density_g_cm3_, extrusion_multiplier_;
  double first_hotend_c_, hotend_c_, first_bed_c_, bed_c_;
  double fan_percent_;
  int fan_start_layer_;
  double retract_length_, retract_speed_mm_s_, retract_min_travel_, travel_lift_;
  double feature_speed_mm_s_[4];  // indexed by profiles::Feature
  double first_layer_speed_mm_s_, travel_speed_mm_s_, z_speed_mm_s_, acceleration_mm_s2_;
  double min_layer_time_s_, min_print_speed_mm_s_;
  double link_lines_s_;  // 0: no limit
  bool arc_fitting_;
  geometry::ArcFitter arc_fitter_{geometry::ArcFitOptions{}};
  FirmwarePauseOptions pause_;
};

}  // namespace zipfab::printer

// MeshEmbedder: turns another slicer's G-code into a mesh print (pause for the mesh, bonding
// layer, optional gap).
#pragma once

#include <cstddef>
#include <istream>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "printer/firmware_pause.hpp"
#include "printer/source_slicer.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::printer {

struct EmbedOptions {
  std::string mesh_name = "mesh";
  double mesh_thickness = 0.3;  // mm
  double mesh_bond_factor = 1.10;
  std::optional<int> after_layer;  // the layer the mesh is laid on, as the file numbers it
  std::optional<double> at_z;      // ... or the top Z of that layer
  bool insert_gap = false;         // lift every later Z by mesh_thickness
  bool gap_when_needed = false;    // ... only when the model leaves no gap for the mesh there
  FirmwarePauseOptions pause;  // mode host: the "@pause mesh" marker; else the firmware sequence
  double max_height = 200;     // lifted Z must stay below it
  // When set, the firmware flavour of the pause sequence comes from the file if it names one
  // (";FLAVOR:", "; gcode_flavor ="), rather than from `pause.flavour`.
  bool flavour_from_file = false;

  // mesh_name, mesh_thickness, mesh_bond_factor, pause (FirmwarePauseOptions::from_settings),
  // max_height. The layer choice is left unset.
  static EmbedOptions from_settings(const profiles::Settings& settings);
};

// What happened to one feature type of the bonding layer.
struct BondingFeature {
  FeatureClass feature_class = FeatureClass::none;
  bool scaled = false;
  std::size_t moves = 0;
  double filament_before_mm = 0;
  double filament_after_mm = 0;
};

struct EmbedReport {
  SlicerConventions source;
  bool relative_e = false;                      // E mode at the bonding layer
  bool firmware_retraction = false;             // G10/G11 seen
  GcodeFlavour flavour = GcodeFlavour::marlin;  // of the firmware pause sequence
  PauseMode pause_mode = PauseMode::host;
  int layer_count = 0;  // layers that extrude

  int pause_layer = -1;
  double pause_z = 0;                 // top of the pause layer (where the mesh is laid)
  std::size_t pause_after_line = 0;   // source line (1-based) of its last extrusion
  std::size_t pause_output_line = 0;  // output line of the pause marker or sequence start

  int bonding_layer = -1;
  double bonding_z = 0;             // in the output (lifted with --insert-gap)
  double bonding_layer_height = 0;  // its own height, used in the flow
  double bonding_flow = 0;          // (1 + thickness / height) × bond factor
  std::size_t bonding_first_line = 0, bonding_last_line = 0;  // source lines of its E moves
  std::map<std::string, BondingFeature> bonding_features;     // by ";TYPE:" ("" for none)

  bool gap_inserted = false;
  double gap_mm = 0;            // mesh thickness (inserted), or the gap found in the model
  std::vector<int> gap_layers;  // empty layers between the pause and the bonding layer
  std::size_t z_lifted_lines = 0;

  std::size_t lines_in = 0, lines_out = 0;
  std::size_t lines_changed = 0;  // source lines whose text changed
  std::size_t lines_inserted = 0;
  double e_added_mm = 0;                         // filament added, exactly as written
  std::optional<std::size_t> rebase_after_line;  // source line followed by the inserted G92 E

  std::vector<std::string> warnings;

  nlohmann::json to_json() const;
  std::string text() const;  // the CLI's summary, several lines
};

struct EmbedResult {
  std::vector<std::string> lines;  // output, without line ends
  EmbedReport report;
};

// input lines -> output lines + report. Throws InputError (naming the line) for input that is
// not G-code text, has no layers, a layer choice that is not in the file or has nothing above it,
// or a layer in the mesh's space that extrudes.
class MeshEmbedder {
 public:
  explicit MeshEmbedder(EmbedOptions options);

  EmbedResult embed(const std::vector<std::string>& lines) const;
  // The same for a seekable input (a file), read three times and never held in memory; the
  // output is written as it is made, so write it where a failure leaves nothing (AtomicOutput).
  EmbedReport embed(std::istream& in, std::ostream& out) const;

  // Reads lines split at '\n' (a '\r' before it stays in the line; inserted lines copy the
  // first line's ending). Throws InputError for data that is not text.
  static std::vector<std::string> read_lines(std::istream& in);
  // Writes every line followed by '\n'.
  static void write_lines(const std::vector<std::string>& lines, std::ostream& out);

  const EmbedOptions& options() const { return options_; }

 private:
  EmbedOptions options_;
};

}  // namespace zipfab::printer

// PlateLoop: a design's build written out, the same for `zipfab design`, zipfabd and the bench:
// every print (plate STL, sliced, G-code, plate manifest), every artifact, and
// design.manifest.json (the common part and the kind's).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_output.hpp"
#include "geometry/design_build.hpp"
#include "geometry/design_file.hpp"

namespace zipfab::output {

struct PlateLoopOptions {
  bool gcode = true;     // false: stop at the plate STLs (`zipfab design --no-gcode`)
  unsigned threads = 0;  // plates written at once; 0: one per core (the files are the same)
};

// One written plate; file names are inside the output directory.
struct WrittenPlate {
  int number = 0;
  std::string stl;
  std::string gcode;     // empty without G-code
  std::string manifest;  // <stem>.manifest.json; empty without G-code
  int layers = 0;
  std::optional<int> mesh_pause_after_layer;
  double filament_mm = 0, filament_g = 0, estimated_time_s = 0;
};

struct WrittenArtifact {
  std::string file;
  std::string role;  // geometry::to_string(ArtifactRole)
  std::string description;
};

struct WrittenDesign {
  std::vector<WrittenPlate> plates;
  std::vector<WrittenArtifact> artifacts;
  nlohmann::json manifest;                              // as written to design.manifest.json
  std::vector<std::pair<std::string, double>> timings;  // the kind's stages, then the loop's
};

class PlateLoop {
 public:
  // Writes everything into `out` (the caller commits it). Throws what the slicer, the writers
  // or the files throw; nothing is visible until the commit.
  static WrittenDesign write(const geometry::DesignFile& design, const geometry::DesignBuild& build,
                             AtomicOutput& out, PlateLoopOptions options = {});

  // One plate's G-code (<stem>.gcode) and manifest from its layers (the number and STL are the
  // caller's to fill): the loop's last step, also zipfabd's for an STL job. `input_sha256` is
  // the hash of what was sliced; `manifest_extra`'s keys are added to the manifest (an STL job's
  // mesh_repair).
  static WrittenPlate write_gcode(const geometry::LayerStack& stack,
                                  const profiles::Settings& settings, const std::string& stem,
                                  const std::string& input_sha256, AtomicOutput& out,
                                  const nlohmann::json& manifest_extra = nlohmann::json::object());

  static constexpr const char* manifest_file = "design.manifest.json";
};

}  // namespace zipfab::output

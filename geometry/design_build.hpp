// DesignBuild: what a design kind makes of a design: its prints (plates of part meshes, each
// with its own settings), its artifacts (files that are not printed) and its manifest part.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/design_artifact.hpp"
#include "geometry/triangle_mesh.hpp"
#include "profiles/settings.hpp"

namespace zipfab::geometry {

// One plate: one print.
struct DesignPrint {
  int number = 0;               // 1-based; the files are plate-<number>.*
  profiles::Settings settings;  // this plate's own (a connector plate: 100 % infill, no pause)
  // The plate's parts in bed coordinates (bottom at Z 0), in print order, each named for
  // messages ("plate-2 tooth 14"); made when the plate is written, not when it is built. The
  // plate loop slices them where they are (center_part false, whatever `settings` say).
  std::function<std::vector<TriangleMesh>()> parts;
  // The kind's fields for this plate in design.manifest.json's plates[] (segments, box, ...).
  nlohmann::json manifest = nlohmann::json::object();

  std::string stem() const { return "plate-" + std::to_string(number); }
};

struct DesignBuild {
  std::vector<DesignPrint> prints;
  std::vector<DesignArtifact> artifacts;
  // The kind's part of design.manifest.json; the common keys (generator, design, source, kind,
  // profiles, plates, artifacts, timings) are the plate loop's.
  nlohmann::json manifest = nlohmann::json::object();
  std::string summary;                                  // what `zipfab design` prints
  std::vector<std::pair<std::string, double>> timings;  // seconds per stage of the kind
};

// A kind's pipeline's part of its build: its manifest part (timed, as a stage of its own), its
// summary and its stages' timings.
template <typename Pipeline>
void add_manifest_and_summary(DesignBuild& build, const Pipeline& pipeline) {
  const auto start = std::chrono::steady_clock::now();
  build.manifest = pipeline.manifest();
  build.summary = pipeline.summary();
  build.timings = pipeline.timings();
  build.timings.push_back(
      {"manifest",
       std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
}

}  // namespace zipfab::geometry

// Helpers for the `zipfab embed` tests: slicing the test parts with PrusaSlicer and CuraEngine,
// running the command, and reading the results back through GcodeStats.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "printer/gcode_reader.hpp"
#include "printer/gcode_stats.hpp"
#include "tests/integration/cli_runner.hpp"

namespace zipfab::test {

namespace fs = std::filesystem;

inline const fs::path& embed_data_dir() {
  static const fs::path dir = fs::path(ZIPFAB_SOURCE_DIR) / "tests" / "embed";
  return dir;
}
// CI puts a copy of shared/ beside the repository clone.
inline const fs::path& anchors_dir() {
  static const fs::path dir = fs::path(ZIPFAB_SOURCE_DIR "/../shared") / "anchors";
  return dir;
}

enum class RefSlicer { prusaslicer, cura };

struct SliceCase {
  RefSlicer slicer = RefSlicer::prusaslicer;
  bool relative_e = false;
  bool firmware_retraction = false;
};

inline std::string slicer_name(RefSlicer slicer) {
  return slicer == RefSlicer::prusaslicer ? "prusaslicer" : "cura";
}

inline std::string case_name(const SliceCase& c) {
  return slicer_name(c.slicer) + (c.relative_e ? "_relative" : "_absolute") +
         (c.firmware_retraction ? "_fwretract" : "");
}

// Feature types the bonding flow leaves alone: the outer wall, and PrusaSlicer's perimeters over
// air (the first layer above a gap in the model has only those).
inline std::vector<std::string> kept_types(RefSlicer slicer) {
  if (slicer == RefSlicer::prusaslicer) return {"External perimeter", "Overhang perimeter"};
  return {"WALL-OUTER"};
}

inline bool have_program(const std::string& name) {
  return run_shell("command -v " + name).exit_code == 0;
}

// The reference slicers are part of the test environment (tools/setup --reference); a machine
// without them may skip these tests only on purpose.
#define ZIPFAB_REQUIRE_REFERENCE_SLICERS()                                               \
  do {                                                                                   \
    if (!::zipfab::test::have_program("prusa-slicer") ||                                 \
        !::zipfab::test::have_program("CuraEngine")) {                                   \
      if (std::getenv("ZIPFAB_SKIP_REFERENCE_SLICERS") != nullptr)                       \
        GTEST_SKIP() << "prusa-slicer or CuraEngine not installed";                      \
      FAIL() << "prusa-slicer and CuraEngine are needed (tools/setup --reference); set " \
                "ZIPFAB_SKIP_REFERENCE_SLICERS=1 to skip";                               \
    }                                                                                    \
  } while (false)

// Slices `stl` into dir/<name>.gcode with the matched anchor settings; the commands are the ones
// in tests/embed/README.md.
inline fs::path slice_with(const SliceCase& c, const fs::path& stl, const fs::path& dir,
                           const std::string& name) {
  const fs::path gcode = dir / (name + ".gcode");
  const fs::path log = dir / (name + ".log");
  std::string command;
  if (c.slicer == RefSlicer::prusaslicer) {
    const fs::path datadir = dir / "prusa-datadir";
    fs::create_directories(datadir);
    command = "prusa-slicer --datadir " + datadir.string() + " --load " +
              (anchors_dir() / "prusa_anchor.ini").string();
    if (c.relative_e) command += " --load " + (embed_data_dir() / "prusa_relative_e.ini").string();
    if (c.firmware_retraction)
      command += " --load " + (embed_data_dir() / "prusa_firmware_retraction.ini").string();
    command += " --export-gcode -o " + gcode.string() + " " + stl.string();
  } else {
    command = "CuraEngine slice -j " + (anchors_dir() / "cura_anchor.resolved.def.json").string();
    if (c.relative_e) command += " -s relative_extrusion=true";
    if (c.firmware_retraction) command += " -s machine_firmware_retract=true";
    command += " -l " + stl.string() + " -o " + gcode.string();
  }
  const int status = std::system((command + " >" + log.string() + " 2>&1").c_str());
  EXPECT_EQ(status, 0) << command << "\n" << read_text(log).substr(0, 2000);
  EXPECT_TRUE(fs::exists(gcode)) << command;
  return gcode;
}

inline printer::GcodeStats stats_of(const fs::path& gcode) {
  std::ifstream in(gcode);
  return printer::compute_gcode_stats(in);
}

struct EmbedRun {
  CliResult result;
  nlohmann::json report;  // from --json, when it succeeded
  fs::path output;
};

inline EmbedRun run_embed(const fs::path& input, const fs::path& output,
                          const std::string& arguments) {
  EmbedRun run;
  run.output = output;
  run.result =
      run_zipfab("embed " + input.string() + " " + arguments + " --json -o " + output.string());
  if (run.result.exit_code == 0) run.report = nlohmann::json::parse(run.result.out);
  return run;
}

// What the tests read back: every layer's E per feature, before and after.
struct EmbedExpectation {
  int pause_layer = 0;
  int bonding_layer = 1;
  double flow = 2.2;
  double lift = 0;                // Z added to every layer after the pause
  std::vector<std::string> kept;  // feature types not scaled in the bonding layer
};

// Bonding layer: every feature but the outer wall at `flow` (±1 %), the outer wall unchanged;
// every other layer: E per feature unchanged (±0.1 %); Z lifted after the pause; total filament up
// by exactly the reported amount.
inline void expect_embedded(const printer::GcodeStats& in, const printer::GcodeStats& out,
                            double e_added_mm, const EmbedExpectation& expected) {
  int layers_checked = 0;
  int scaled_features = 0, kept_features = 0;
  auto is_kept = [&](const std::string& type) {
    return std::find(expected.kept.begin(), expected.kept.end(), type) != expected.kept.end();
  };
  for (const auto& layer : in.layers) {
    if (layer.index < 0) continue;
    const auto* after = out.layer(layer.index);
    ASSERT_NE(after, nullptr) << "layer " << layer.index << " missing";
    EXPECT_EQ(after->features.size(), layer.features.size()) << "layer " << layer.index;
    for (const auto& [type, feature] : layer.features) {
      auto it = after->features.find(type);
      ASSERT_NE(it, after->features.end()) << "layer " << layer.index << " " << type;
      const double before_mm = feature.filament_mm, after_mm = it->second.filament_mm;
      EXPECT_NEAR(it->second.path_mm, feature.path_mm, 1e-6) << layer.index << " " << type;
      if (layer.index == expected.bonding_layer && !is_kept(type)) {
        EXPECT_NEAR(after_mm / before_mm, expected.flow, 0.01 * expected.flow)
            << "bonding layer " << layer.index << " " << type;
        ++scaled_features;
      } else {
        if (layer.index == expected.bonding_layer) ++kept_features;
        EXPECT_NEAR(after_mm, before_mm, 0.001 * before_mm + 1e-9)
            << "layer " << layer.index << " " << type;
      }
    }
    if (layer.z && after->z) {
      const double lift = layer.index > expected.pause_layer ? expected.lift : 0;
      EXPECT_NEAR(*after->z, *layer.z + lift, 0.0005) << "layer " << layer.index;
    }
    ++layers_checked;
  }
  EXPECT_GE(layers_checked, 5);
  EXPECT_GE(scaled_features, 1);
  EXPECT_GE(kept_features, 1) << "the bonding layer has no outer wall";
  EXPECT_NEAR(out.filament_mm - in.filament_mm, e_added_mm, 2e-4);
  EXPECT_GT(e_added_mm, 0);
  EXPECT_NEAR(out.extrusion_box.max_z, in.extrusion_box.max_z + expected.lift, 0.0005);
}

// The pause, read back: exactly one, right after the last extrusion of the pause layer, with the
// nozzle still at that layer's Z; the next extrusion belongs to the bonding layer.
inline void expect_pause_after(const fs::path& gcode, int pause_layer, int bonding_layer,
                               double pause_z, bool host_marker) {
  std::ifstream in(gcode);
  printer::GcodeReader reader;
  std::string line;
  int pauses = 0;
  int last_layer_before = -100, first_layer_after = -100;
  double z_last_extrusion = -1, z_first_after = -1;
  bool after_pause = false;
  while (std::getline(in, line)) {
    const bool is_pause =
        host_marker ? line.starts_with("@pause mesh") : line.starts_with(";PAUSE:mesh");
    const printer::GcodeMove* move = reader.read_line(line);
    if (is_pause) {
      ++pauses;
      after_pause = true;
      EXPECT_NEAR(reader.position().z, pause_z, 0.0005) << "the nozzle left the layer's Z";
      if (host_marker) {
        char z_text[32];
        std::snprintf(z_text, sizeof z_text, "%.3f", pause_z);
        EXPECT_EQ(line, "@pause mesh layer=" + std::to_string(pause_layer) + " z=" + z_text);
      }
      continue;
    }
    if (move == nullptr || move->kind != printer::MoveKind::extrusion) continue;
    if (!after_pause) {
      last_layer_before = move->layer;
      z_last_extrusion = move->to.z;
    } else if (first_layer_after == -100) {
      first_layer_after = move->layer;
      z_first_after = move->to.z;
    }
    if (after_pause) {
      EXPECT_NE(move->layer, pause_layer) << "extrusion after the pause: " << line;
    }
  }
  EXPECT_EQ(pauses, 1);
  EXPECT_EQ(last_layer_before, pause_layer);
  EXPECT_NEAR(z_last_extrusion, pause_z, 0.0005);
  EXPECT_EQ(first_layer_after, bonding_layer);
  EXPECT_GT(z_first_after, pause_z + 0.1);
}

}  // namespace zipfab::test

// `zipfab design DESIGN.yaml -o OUTDIR`: a design of any kind to its outputs: per plate the STL,
// G-code and manifest, the kind's artifacts (layout, cut sheets, ...) and design.manifest.json;
// `--check` validates only.
#include <fmt/format.h>

#include <iostream>

#include "geometry/design_file.hpp"
#include "output/plate_loop.hpp"
#include "profiles/profile_loader.hpp"
#include "tools/zipfab/commands.hpp"

namespace zipfab::cli {

namespace {

struct DesignOptions {
  std::string design;
  std::vector<std::string> overrides;
  std::string out_dir;
  bool check = false;
  bool no_gcode = false;
  bool quiet = false;
};

std::string plate_line(const output::WrittenPlate& plate) {
  if (plate.gcode.empty()) return fmt::format("  plate {}: {}\n", plate.number, plate.stl);
  return fmt::format("  plate {}: {} layers, {:.1f} g, {:.0f} min{}\n", plate.number, plate.layers,
                     plate.filament_g, plate.estimated_time_s / 60,
                     plate.mesh_pause_after_layer
                         ? fmt::format(", mesh pause after layer {}", *plate.mesh_pause_after_layer)
                         : std::string());
}

int run_design(const DesignOptions& options) {
  geometry::DesignFile design = geometry::DesignFile::load(options.design);
  for (const auto& assignment : options.overrides) design.apply_set(assignment);
  const geometry::DesignBuild build = design.build(profiles::ProfileLoader());
  if (options.check) {
    std::cout << build.summary << "design is valid; nothing written (--check)\n";
    return exit_ok;
  }
  if (options.out_dir.empty())
    throw InputError("design: -o OUTDIR is required unless --check is given");

  AtomicOutput out(options.out_dir);
  const auto written = output::PlateLoop::write(design, build, out, {!options.no_gcode});
  out.commit();
  if (!options.quiet) {
    std::cout << build.summary;
    for (const auto& plate : written.plates) std::cout << plate_line(plate);
    for (const auto& artifact : written.artifacts)
      std::cout << fmt::format("  {} ({}): {}\n", artifact.file, artifact.role,
                               artifact.description);
    std::cout << fmt::format("wrote {} plate(s), {} artifact(s) and {} to {}\n",
                             written.plates.size(), written.artifacts.size(),
                             output::PlateLoop::manifest_file, out.directory().string());
  }
  return exit_ok;
}

}  // namespace

void add_design_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<DesignOptions>();
  auto* command = app.add_subcommand(
      "design",
      "Turn a design (" + geometry::DesignKindRegistry::installed().names_text() +
          ") into its prints (STL, G-code and manifest per plate), its artifacts (layout, cut "
          "sheets, lists) and the design manifest");
  command->add_option("design", options->design, "The design file (YAML, docs/design-format.md)")
      ->required();
  command->add_option("--set", options->overrides,
                      "Override a design key (name, printer, material, mesh or one of the kind's, "
                      "e.g. tolerance) or a setting: key=value (repeatable)");
  command->add_option("-o,--output", options->out_dir, "Output directory (written atomically)");
  command->add_flag("--check", options->check,
                    "Validate the design and print its summary; write nothing");
  command->add_flag("--no-gcode", options->no_gcode, "Stop at the plate STLs (no slicing)");
  command->add_flag("-q,--quiet", options->quiet, "Print nothing on success");
  command->callback([&body, options] { body = [options] { return run_design(*options); }; });
}

}  // namespace zipfab::cli

// `zipfab design DESIGN.yaml -o OUTDIR`: a StructCurve design to plates (STL, G-code, manifests),
// the assembled shape, the layout SVG and the design manifest; `--check` validates only.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "geometry/plate_slicer.hpp"
#include "geometry/structcurve/design_pipeline.hpp"
#include "printer/gcode_writer.hpp"
#include "printer/print_hash.hpp"
#include "printer/print_manifest.hpp"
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

int run_design(const DesignOptions& options) {
  geometry::structcurve::Design design = geometry::structcurve::Design::load(options.design);
  for (const auto& assignment : options.overrides) design.apply_set(assignment);
  const profiles::ProfileLoader loader;
  const geometry::structcurve::DesignPipeline pipeline(design, loader);
  if (options.check) {
    std::cout << pipeline.summary() << "design is valid; nothing written (--check)\n";
    return exit_ok;
  }
  if (options.out_dir.empty())
    throw InputError("design: -o OUTDIR is required unless --check is given");

  geometry::DesignOutput out(options.out_dir);
  pipeline.write_geometry(out);
  nlohmann::json manifest = pipeline.manifest();
  std::string lines;
  if (!options.no_gcode) {
    // Plates are laid out in bed coordinates: the slicer must not centre them.
    profiles::Settings settings = pipeline.settings();
    settings.set("center_part", false, "zipfab design: plates are placed on the bed");
    const printer::GcodeWriter writer(settings);
    for (auto& plate_json : manifest["plates"]) {
      const int number = plate_json["number"];
      const auto& plate = pipeline.plates()[static_cast<std::size_t>(number - 1)];
      const std::string stem = geometry::structcurve::DesignPipeline::plate_stem(number);
      const auto stack = geometry::PlateSlicer::slice(pipeline.plate_parts(plate), settings);
      const std::string gcode_name = stem + ".gcode";
      std::ofstream gcode(out.path(gcode_name), std::ios::binary);
      const auto summary = writer.write(stack, gcode);
      gcode.close();
      if (!gcode) throw std::runtime_error(fmt::format("{}: cannot write", gcode_name));
      const auto plate_manifest = printer::PrintManifest::make(
          stack, settings, summary, printer::Sha256::file_hex(out.path(stem + ".stl")), gcode_name);
      out.write_text(printer::PrintManifest::file_name(stem), plate_manifest.dump(2) + "\n");
      plate_json["gcode"] = gcode_name;
      plate_json["manifest"] = printer::PrintManifest::file_name(stem);
      plate_json["layers"] = stack.layers.size();
      plate_json["filament_mm"] = std::round(summary.filament_mm * 10) / 10;
      plate_json["filament_g"] = std::round(summary.filament_g * 100) / 100;
      plate_json["estimated_time_s"] = std::round(summary.estimated_time_s);
      if (stack.mesh_pause) plate_json["mesh_pause_after_layer"] = stack.mesh_pause->after_layer;
      lines += fmt::format("  plate {}: {} layers, {:.1f} g, {:.0f} min{}\n", number,
                           stack.layers.size(), summary.filament_g, summary.estimated_time_s / 60,
                           stack.mesh_pause ? fmt::format(", mesh pause after layer {}",
                                                          stack.mesh_pause->after_layer)
                                            : std::string());
    }
  }
  out.write_text("design.manifest.json", manifest.dump(2) + "\n");
  out.commit();
  if (!options.quiet) {
    std::cout << pipeline.summary() << lines;
    std::cout << fmt::format(
        "wrote {} plate(s), assembled.stl, layout.svg and design.manifest.json to {}\n",
        pipeline.plates().size(), out.directory().string());
  }
  return exit_ok;
}

}  // namespace

void add_design_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<DesignOptions>();
  auto* command = app.add_subcommand(
      "design",
      "Turn a StructCurve design into plates: STL, G-code and manifest per plate, the assembled "
      "STL, a layout SVG and the design manifest");
  command->add_option("design", options->design, "The design file (YAML, docs/design-format.md)")
      ->required();
  command->add_option(
      "--set", options->overrides,
      "Override a design key (tolerance, template, tooth.pitch, tooth.width, tooth.height, "
      "printer, material, mesh, name) or a setting: key=value (repeatable)");
  command->add_option("-o,--output", options->out_dir, "Output directory (written atomically)");
  command->add_flag("--check", options->check,
                    "Validate the design and print its summary; write nothing");
  command->add_flag("--no-gcode", options->no_gcode, "Stop at the plate STLs (no slicing)");
  command->add_flag("-q,--quiet", options->quiet, "Print nothing on success");
  command->callback([&body, options] { body = [options] { return run_design(*options); }; });
}

}  // namespace zipfab::cli

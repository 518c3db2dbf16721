// `zipfab slice PART.stl`: a part's mesh (STL, OBJ, OFF, PLY, 3MF), repaired, to G-code and
// manifest, with the mesh pause when --mesh is given.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "core/atomic_output.hpp"
#include "geometry/mesh_repair.hpp"
#include "geometry/slicer.hpp"
#include "printer/gcode_writer.hpp"
#include "printer/print_hash.hpp"
#include "printer/print_manifest.hpp"
#include "profiles/profile_loader.hpp"
#include "tools/zipfab/commands.hpp"

namespace zipfab::cli {

namespace {

struct SliceOptions {
  std::string part;
  profiles::ProfileChoice profiles;
  std::string out_dir;
  bool quiet = false;
  bool strict = false;
};

std::string duration_text(double seconds) {
  auto total = static_cast<long long>(seconds + 0.5);
  if (total >= 3600) return fmt::format("{} h {:02} min", total / 3600, total / 60 % 60);
  if (total >= 60) return fmt::format("{} min {:02} s", total / 60, total % 60);
  return fmt::format("{} s", total);
}

// One screen: regions as ranges of layers rather than every layer, so tall parts fit.
std::string summary_text(const std::filesystem::path& gcode_path,
                         const profiles::Settings& settings, const geometry::LayerStack& stack,
                         const printer::GcodeSummary& summary) {
  std::string out =
      fmt::format("{} → {}\n", settings.get(profiles::key::printer_name), gcode_path.string());
  out +=
      fmt::format("  material {}, mesh {}\n", settings.get(profiles::key::material_name),
                  settings.get(profiles::key::mesh_embed) ? settings.get(profiles::key::mesh_name)
                                                          : std::string("none"));
  const auto& box = stack.part_box;
  out += fmt::format("  part {:.1f} × {:.1f} × {:.2f} mm at X {:.1f}…{:.1f} Y {:.1f}…{:.1f}\n",
                     box.max_x - box.min_x, box.max_y - box.min_y, box.max_z - box.min_z, box.min_x,
                     box.max_x, box.min_y, box.max_y);
  out += fmt::format("  {} layers (first {} mm, then {} mm)\n", stack.layers.size(),
                     settings.get(profiles::key::first_layer_height),
                     settings.get(profiles::key::layer_height));
  for (std::size_t begin = 0; begin < stack.layers.size();) {
    std::size_t end = begin;
    while (end + 1 < stack.layers.size() &&
           stack.layers[end + 1].region == stack.layers[begin].region)
      ++end;
    const auto& first = stack.layers[begin];
    const auto& last = stack.layers[end];
    std::string note;
    if (first.region == profiles::Region::placeholder)
      note = "  nothing printed: the mesh lies here";
    if (first.region == profiles::Region::upper && stack.bonding_flow > 0)
      note = fmt::format("  layer {} bonds through the mesh", first.index);
    out += begin == end
               ? fmt::format("    layer  {:>4}       {:<12} Z {:.3f}{}\n", first.index,
                             profiles::to_string(first.region), first.z, note)
               : fmt::format("    layers {:>4}–{:<4}  {:<12} Z {:.3f} … {:.3f}{}\n", first.index,
                             last.index, profiles::to_string(first.region), first.z, last.z, note);
    begin = end + 1;
  }
  if (stack.mesh_pause) {
    const auto& pause = *stack.mesh_pause;
    // Printing resumes with the first upper layer, whatever lies between it and the pause.
    const auto first_upper =
        std::find_if(stack.layers.begin(), stack.layers.end(),
                     [](const auto& layer) { return layer.region == profiles::Region::upper; });
    const double resume_z = first_upper == stack.layers.end() ? pause.z : first_upper->z;
    out += fmt::format(
        "  pause after layer {} at Z {:.3f} ({}): lay the mesh; printing resumes at Z {:.3f}\n",
        pause.after_layer, pause.z, settings.get(profiles::key::pause_mode), resume_z);
    out += fmt::format(
        "  bonding flow {:.0f} % (inner walls, skin, infill of the first upper layer; outer wall "
        "100 %)\n",
        stack.bonding_flow * 100);
  }
  out += fmt::format("  filament {:.1f} mm ({:.2f} g), estimated time {}\n", summary.filament_mm,
                     summary.filament_g, duration_text(summary.estimated_time_s));
  out += printer::PrintManifest::link_budget(settings, summary).summary_line();
  return out;
}

int run_slice(const SliceOptions& options) {
  const std::filesystem::path part(options.part);
  profiles::ProfileLoader loader;
  auto choice = options.profiles;
  if (options.strict) choice.overrides.push_back("repair_part=false");
  const auto settings = loader.load(choice);
  const auto part_mesh =
      geometry::MeshRepair::load(options.part, geometry::RepairOptions::from(settings));
  const auto stack =
      geometry::Slicer::slice(part_mesh.mesh, settings, settings.get(profiles::key::mesh_embed));
  const printer::GcodeWriter writer(settings);

  const std::string stem = part.stem().string();
  const std::string gcode_name = stem + ".gcode";
  AtomicOutput files(options.out_dir);
  const auto summary = writer.write(stack, files.open(gcode_name));
  auto manifest = printer::PrintManifest::make(stack, settings, summary,
                                               printer::Sha256::file_hex(part), gcode_name);
  manifest["mesh_repair"] = part_mesh.report.to_json();
  files.open(printer::PrintManifest::file_name(stem)) << manifest.dump(2) << "\n";
  files.commit();

  if (!options.quiet && !part_mesh.report.summary().empty())
    std::cout << part.filename().string() << ": " << part_mesh.report.summary() << "\n";
  if (!options.quiet)
    std::cout << summary_text(files.directory() / gcode_name, settings, stack, summary);
  std::cerr << printer::PrintManifest::link_budget(settings, summary).warning();
  return exit_ok;
}

}  // namespace

void add_slice_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<SliceOptions>();
  auto* command =
      app.add_subcommand("slice", "Slice a part's mesh into G-code and a manifest (repaired)");
  command
      ->add_option("part", options->part,
                   "The part: STL (binary or ASCII), OBJ, OFF, PLY or 3MF; repaired as read")
      ->required();
  command
      ->add_option("--printer", options->profiles.printer, "Printer profile: a name or a YAML file")
      ->required();
  command
      ->add_option("--material", options->profiles.material,
                   "Material profile: a name or a YAML file")
      ->required();
  command->add_option(
      "--mesh", options->profiles.mesh,
      "Mesh profile (a name or a YAML file): embed the mesh, pause for it, bond through it");
  command->add_option("--set", options->profiles.overrides,
                      "Override a setting: key=value (repeatable)");
  command->add_option("-o,--output", options->out_dir, "Output directory")->required();
  command->add_flag("-q,--quiet", options->quiet, "Print nothing on success");
  command->add_flag("--strict", options->strict,
                    "Refuse a mesh with any defect instead of repairing it (repair_part=false)");
  command->callback([&body, options] { body = [options] { return run_slice(*options); }; });
}

}  // namespace zipfab::cli

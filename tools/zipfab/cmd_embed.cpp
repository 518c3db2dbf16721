// `zipfab embed IN.gcode --mesh M --after-layer N -o OUT.gcode`: makes another slicer's G-code a
// mesh print (pause for the mesh, bonding layer, optional gap).
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "core/atomic_output.hpp"
#include "core/input_error.hpp"
#include "printer/mesh_embedder.hpp"
#include "profiles/profile_loader.hpp"
#include "tools/zipfab/commands.hpp"

namespace zipfab::cli {

namespace {

namespace fs = std::filesystem;

struct EmbedCommandOptions {
  std::string input;
  std::string output;
  std::string mesh;
  std::string printer;
  std::string material;
  std::vector<std::string> overrides;
  std::optional<int> after_layer;
  std::optional<double> at_z;
  bool insert_gap = false;
  std::string pause_mode;
  bool json = false;
  bool quiet = false;
};

// Defaults < printer < material < mesh < --set < --pause-mode; printer and material optional
// (without a printer the pause sequence follows the flavour the file names).
profiles::Settings load_settings(const EmbedCommandOptions& options) {
  const profiles::ProfileLoader loader;
  auto settings = profiles::Settings::defaults();
  if (!options.printer.empty())
    profiles::ProfileLoader::apply_file(settings, loader.resolve("printer", options.printer),
                                        profiles::SettingGroup::printer);
  if (!options.material.empty())
    profiles::ProfileLoader::apply_file(settings, loader.resolve("material", options.material),
                                        profiles::SettingGroup::material);
  const auto mesh_file = loader.resolve("mesh", options.mesh);
  settings.set("mesh_embed", true, mesh_file.string());
  profiles::ProfileLoader::apply_file(settings, mesh_file, profiles::SettingGroup::mesh);
  profiles::ProfileLoader::apply_overrides(settings, options.overrides);
  if (!options.pause_mode.empty())
    settings.set_from_text("pause_mode", options.pause_mode, "--pause-mode");
  return settings;
}

int run_embed(const EmbedCommandOptions& options) {
  if (!options.after_layer && !options.at_z)
    throw InputError("choose the layer the mesh is laid on: --after-layer N or --at-z Z");
  const auto settings = load_settings(options);
  auto embed_options = printer::EmbedOptions::from_settings(settings);
  embed_options.after_layer = options.after_layer;
  embed_options.at_z = options.at_z;
  embed_options.insert_gap = options.insert_gap;
  embed_options.flavour_from_file = options.printer.empty();

  const fs::path input(options.input);
  std::error_code error;
  if (fs::is_directory(input, error))
    throw InputError(input.string() + ": is a directory, not a G-code file");
  const fs::path output(options.output);
  if (fs::is_directory(output, error))
    throw InputError(output.string() + ": is a directory; -o takes the output file's name");

  std::ifstream in(input, std::ios::binary);
  if (!in) throw InputError(input.string() + ": cannot be opened: " + std::strerror(errno));
  printer::MeshEmbedder embedder(embed_options);
  printer::EmbedReport report;
  auto embed_into = [&](std::ostream& out) {
    try {
      report = embedder.embed(in, out);
    } catch (const InputError& bad) {
      throw InputError(input.string() + ": " + bad.what());
    }
  };
  const auto status = fs::status(output, error);
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    // A device or a pipe (/dev/null, /dev/stdout, a FIFO): written in place, never replaced.
    // A dry run first, so that a refusal writes nothing there either.
    std::ostream discard(nullptr);
    embed_into(discard);
    std::ofstream out(output, std::ios::binary);
    if (!out) throw InputError(output.string() + ": cannot be written: " + std::strerror(errno));
    embed_into(out);
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + output.string());
  } else {
    // Streamed and written as it is made, so a large file is never held in memory; a refusal
    // leaves no output (the temporary is removed), a success replaces the file at once.
    const fs::path directory = output.has_parent_path() ? output.parent_path() : fs::path(".");
    AtomicOutput files(directory);
    embed_into(files.open(output.filename().string()));
    files.commit();
  }

  if (options.json) {
    auto json = report.to_json();
    json["input"] = input.string();
    json["output"] = output.string();
    json["mesh"] = {{"name", embed_options.mesh_name},
                    {"thickness_mm", embed_options.mesh_thickness},
                    {"bond_factor", embed_options.mesh_bond_factor}};
    std::cout << json.dump(2) << "\n";
  } else if (!options.quiet) {
    std::cout << "zipfab embed: " << input.string() << " → " << output.string() << "\n";
    std::cout << "  mesh: " << embed_options.mesh_name << ", " << embed_options.mesh_thickness
              << " mm thick, bond factor " << embed_options.mesh_bond_factor << "\n";
    std::cout << report.text();
  }
  return exit_ok;
}

}  // namespace

void add_embed_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<EmbedCommandOptions>();
  auto* command = app.add_subcommand(
      "embed",
      "Make G-code from PrusaSlicer, Cura or zipfab a mesh print: pause for the mesh after a "
      "layer, bond the next layer through it");
  command->add_option("input", options->input, "The G-code file to embed the mesh into")
      ->required();
  command->add_option("--mesh", options->mesh, "Mesh profile: a name or a YAML file")->required();
  auto* after = command->add_option(
      "--after-layer", options->after_layer,
      "The layer the mesh is laid on, numbered as in the file (Cura's ;LAYER:n; PrusaSlicer: "
      "the n-th ;LAYER_CHANGE from 0)");
  auto* at_z = command->add_option("--at-z", options->at_z,
                                   "... or the top Z of that layer, mm (the Z the slicer shows)");
  after->excludes(at_z);
  command->add_flag("--insert-gap", options->insert_gap,
                    "Lift every later Z by the mesh thickness (the model has no gap for the mesh)");
  command->add_option("--printer", options->printer,
                      "Printer profile (a name or a YAML file): flavour, park position, "
                      "max_height; without it the file's flavour is used");
  command->add_option("--material", options->material,
                      "Material profile (a name or a YAML file): the standby temperature");
  command
      ->add_option("--pause-mode", options->pause_mode,
                   "host: a `@pause mesh` marker for `zipfab stream`; m0, m600, m25: the full "
                   "firmware pause sequence for printing from the printer's own storage")
      ->check(CLI::IsMember({"host", "m0", "m600", "m25"}));
  command->add_option("--set", options->overrides, "Override a setting: key=value (repeatable)");
  command->add_option("-o,--output", options->output, "The G-code file to write")->required();
  command->add_flag("--json", options->json, "Print the report as JSON");
  command->add_flag("-q,--quiet", options->quiet, "Print nothing on success");
  command->callback([&body, options] { body = [options] { return run_embed(*options); }; });
}

}  // namespace zipfab::cli

#include "daemon/job_preparer.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "core/input_error.hpp"
#include "geometry/design_file.hpp"
#include "geometry/mesh_repair.hpp"
#include "geometry/slicer.hpp"
#include "output/plate_loop.hpp"
#include "printer/gcode_source.hpp"
#include "printer/line_protocol.hpp"
#include "printer/mesh_embedder.hpp"
#include "printer/print_hash.hpp"
#include "printer/print_manifest.hpp"
#include "printer/slicer_pause.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::daemon {

namespace {

std::vector<std::string> job_overrides(const nlohmann::json& options) {
  std::vector<std::string> out;
  if (auto it = options.find("set"); it != options.end() && it->is_array()) {
    for (const auto& item : *it) out.push_back(item.get<std::string>());
  }
  return out;
}

std::string option_text(const nlohmann::json& options, const char* key) {
  auto it = options.find(key);
  return it != options.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::string plate_stem(int number) {
  return "plate-" + std::to_string(number);
}

// A written plate as the daemon keeps it: files relative to the job directory, and the number of
// commands the streamer will send (the firmware's line limit is the plate's).
PlateInfo plate_info(AtomicOutput& out, int number, const output::WrittenPlate& written,
                     const profiles::Settings& settings) {
  PlateInfo plate;
  plate.number = number;
  plate.gcode = "plates/" + written.gcode;
  plate.manifest = "plates/" + written.manifest;
  plate.layers = written.layers;
  const printer::LineProtocol protocol(
      static_cast<std::size_t>(settings.get(profiles::key::max_line_bytes)));
  plate.commands = printer::GcodeSource::scan(out.path(written.gcode), protocol).commands;
  plate.mesh_pause_after_layer = written.mesh_pause_after_layer;
  plate.estimated_time_s = written.estimated_time_s;
  plate.filament_g = written.filament_g;
  return plate;
}

PreparedJob prepare_design(const std::filesystem::path& input,
                           const std::filesystem::path& source_dir, const nlohmann::json& options,
                           const PrinterConfig& printer, AtomicOutput& out) {
  geometry::DesignFile design = geometry::DesignFile::load(input.string());
  if (!source_dir.empty()) design.set_base_dir(source_dir);
  // The plates are packed for the bed they are printed on: this printer's profile.
  design.apply_set("printer=" + printer.profile);
  if (auto material = option_text(options, "material"); !material.empty())
    design.apply_set("material=" + material);
  if (auto mesh = option_text(options, "mesh"); !mesh.empty()) design.apply_set("mesh=" + mesh);
  for (const auto& assignment : printer.overrides) design.apply_set(assignment);
  for (const auto& assignment : job_overrides(options)) design.apply_set(assignment);

  const geometry::DesignBuild build = design.build(profiles::ProfileLoader());
  const auto written = output::PlateLoop::write(design, build, out);
  PreparedJob prepared;
  for (std::size_t k = 0; k < written.plates.size(); ++k)
    prepared.plates.push_back(
        plate_info(out, written.plates[k].number, written.plates[k], build.prints[k].settings));
  for (const auto& artifact : written.artifacts)
    prepared.artifacts.push_back({"plates/" + artifact.file, artifact.role, artifact.description});
  return prepared;
}

// A part's mesh in any format MeshReader reads, repaired as `zipfab slice` repairs it; what the
// repair did goes into the plate's manifest and the job's journal.
PreparedJob prepare_mesh(const std::filesystem::path& input, const nlohmann::json& options,
                         const PrinterConfig& printer, AtomicOutput& out) {
  const auto settings = JobPreparer::settings_for(options, printer);
  const auto part =
      geometry::MeshRepair::load(input.string(), geometry::RepairOptions::from(settings));
  const auto stack =
      geometry::Slicer::slice(part.mesh, settings, settings.get(profiles::key::mesh_embed));
  PreparedJob prepared;
  prepared.mesh_repair = part.report.to_json();
  const auto written = output::PlateLoop::write_gcode(stack, settings, plate_stem(1),
                                                      printer::Sha256::file_hex(input), out,
                                                      {{"mesh_repair", prepared.mesh_repair}});
  prepared.plates = {plate_info(out, 1, written, settings)};
  return prepared;
}

// When the job asks for it (uploads from a slicer) and the printer has a mesh: the M601 or
// ";ZIPFAB_MESH" the slicer left becomes zipfab's mesh pause with the bonding layer after it,
// written to `plate`. Returns the report for the journal, or null when there is no such pause.
nlohmann::json embed_slicer_pause(const std::filesystem::path& input, const nlohmann::json& options,
                                  const profiles::Settings& settings,
                                  const std::filesystem::path& plate) {
  if (!options.value("slicer_pause", false) || !settings.get(profiles::key::mesh_embed))
    return nullptr;
  std::ifstream scan(input, std::ios::binary);
  const auto mark = printer::SlicerPause::find(scan);
  if (!mark) return nullptr;
  const auto stripped = plate.string() + ".slicer";
  {
    std::ifstream in(input, std::ios::binary);
    std::ofstream out(stripped, std::ios::binary);
    printer::SlicerPause::strip(in, out, *mark);
    if (!out.flush()) throw std::runtime_error("cannot write " + stripped);
  }
  auto embed = printer::EmbedOptions::from_settings(settings);
  embed.at_z = mark->layer_z_mm;
  // A slicer's model rarely leaves room for the mesh: lift what follows by its thickness then.
  embed.gap_when_needed = true;
  std::ifstream in(stripped, std::ios::binary);
  std::ofstream out(plate, std::ios::binary);
  const auto report = printer::MeshEmbedder(embed).embed(in, out);
  if (!out.flush()) throw std::runtime_error("cannot write " + plate.string());
  std::filesystem::remove(stripped);
  return {{"line", mark->line},
          {"what", mark->what},
          {"z", mark->layer_z_mm},
          {"embed", report.to_json()}};
}

PreparedJob prepare_gcode(const std::filesystem::path& input, const nlohmann::json& options,
                          const PrinterConfig& printer, AtomicOutput& out) {
  const auto settings = JobPreparer::settings_for(options, printer);
  const printer::LineProtocol protocol(
      static_cast<std::size_t>(settings.get(profiles::key::max_line_bytes)));
  // Checked before anything is copied: a line too long for the firmware names its line.
  printer::GcodeSource::scan(input, protocol);
  const std::string stem = plate_stem(1);
  PreparedJob prepared;
  prepared.slicer_pause = embed_slicer_pause(input, options, settings, out.path(stem + ".gcode"));
  if (prepared.slicer_pause.is_null()) std::filesystem::copy_file(input, out.path(stem + ".gcode"));
  const auto scan = printer::GcodeSource::scan(out.path(stem + ".gcode"), protocol);
  // A G-code job has no layer stack: its manifest holds what the streamer needs (settings).
  nlohmann::json manifest;
  manifest["generator"] = "zipfabd";
  manifest["gcode_file"] = stem + ".gcode";
  manifest["input_sha256"] = printer::Sha256::file_hex(input);
  manifest["layer_count"] = scan.layers;
  manifest["gcode_lines"] = scan.file_lines;
  manifest["settings"] = printer::PrintManifest::settings_json(settings);
  if (!prepared.slicer_pause.is_null()) manifest["slicer_pause"] = prepared.slicer_pause;
  const std::string manifest_name = printer::PrintManifest::file_name(stem);
  out.write_text(manifest_name, manifest.dump(2) + "\n");

  PlateInfo plate;
  plate.number = 1;
  plate.gcode = "plates/" + stem + ".gcode";
  plate.manifest = "plates/" + manifest_name;
  plate.layers = scan.layers;
  plate.commands = scan.commands;
  if (!prepared.slicer_pause.is_null())
    plate.mesh_pause_after_layer = prepared.slicer_pause["embed"]["pause"].value("layer", -1);
  prepared.plates = {plate};
  return prepared;
}

}  // namespace

profiles::Settings JobPreparer::settings_for(const nlohmann::json& options,
                                             const PrinterConfig& printer) {
  profiles::ProfileChoice choice;
  choice.printer = printer.profile;
  choice.material = option_text(options, "material");
  if (choice.material.empty()) choice.material = printer.material;
  choice.mesh = options.contains("mesh") ? option_text(options, "mesh") : printer.mesh;
  choice.overrides = printer.overrides;
  for (auto& assignment : job_overrides(options)) choice.overrides.push_back(assignment);
  return profiles::ProfileLoader().load(choice);
}

PreparedJob JobPreparer::prepare(JobKind kind, const std::filesystem::path& input,
                                 const nlohmann::json& options, const PrinterConfig& printer,
                                 const std::filesystem::path& job_dir,
                                 const std::filesystem::path& source_dir) {
  AtomicOutput out(job_dir / "plates");
  PreparedJob prepared;
  switch (kind) {
    case JobKind::design:
      prepared = prepare_design(input, source_dir, options, printer, out);
      break;
    case JobKind::stl:
      prepared = prepare_mesh(input, options, printer, out);
      break;
    case JobKind::gcode:
      prepared = prepare_gcode(input, options, printer, out);
      break;
  }
  out.commit();
  prepared.artifacts_dir = job_dir / "plates";
  return prepared;
}

profiles::Settings JobPreparer::plate_settings(const std::filesystem::path& manifest_path) {
  std::ifstream in(manifest_path);
  if (!in) throw std::runtime_error(manifest_path.string() + ": cannot read");
  const auto manifest = nlohmann::json::parse(in, nullptr, false);
  if (manifest.is_discarded() || !manifest.contains("settings"))
    throw std::runtime_error(manifest_path.string() + ": not a plate manifest");
  return printer::PrintManifest::settings_from(manifest, manifest_path.string());
}

}  // namespace zipfab::daemon

#include "output/plate_loop.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "geometry/plate_slicer.hpp"
#include "geometry/stl_writer.hpp"
#include "printer/gcode_writer.hpp"
#include "printer/print_hash.hpp"
#include "printer/print_manifest.hpp"

namespace zipfab::output {

namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double rounded(double value, double scale) {
  return std::round(value * scale) / scale;
}

// The plate's STL (its parts in one file), then with G-code: sliced, written, its manifest.
WrittenPlate write_plate(const geometry::DesignPrint& print, DesignOutput& out, bool gcode) {
  const std::string stem = print.stem();
  const std::vector<geometry::TriangleMesh> parts = print.parts();
  const std::string stl = stem + ".stl";
  {
    geometry::TriangleMesh mesh(stl);
    for (const auto& part : parts) mesh.append(part);
    geometry::StlWriter::write_binary(mesh, out.path(stl).string());
  }
  WrittenPlate plate;
  if (gcode) {
    const auto stack = geometry::PlateSlicer::slice(parts, print.settings);
    plate = PlateLoop::write_gcode(stack, print.settings, stem,
                                   printer::Sha256::file_hex(out.path(stl)), out);
  }
  plate.number = print.number;
  plate.stl = stl;
  return plate;
}

// The kind's fields of the plate and what the loop wrote.
Json plate_json(const geometry::DesignPrint& print, const WrittenPlate& plate) {
  Json json = print.manifest;
  json["number"] = plate.number;
  json["stl"] = plate.stl;
  if (plate.gcode.empty()) return json;
  json["gcode"] = plate.gcode;
  json["manifest"] = plate.manifest;
  json["layers"] = plate.layers;
  json["filament_mm"] = plate.filament_mm;
  json["filament_g"] = plate.filament_g;
  json["estimated_time_s"] = plate.estimated_time_s;
  if (plate.mesh_pause_after_layer) json["mesh_pause_after_layer"] = *plate.mesh_pause_after_layer;
  return json;
}

// The common part around the kind's: what the design is and where it came from.
Json manifest_json(const geometry::DesignFile& design, const geometry::DesignBuild& build) {
  const auto& header = design.header();
  Json manifest = build.manifest;
  for (const char* key :
       {"generator", "design", "source", "kind", "profiles", "plates", "artifacts", "timings"})
    if (manifest.contains(key))
      throw std::logic_error(fmt::format(
          "design kind {}: its manifest must not set the common key '{}'", header.kind, key));
  manifest["generator"] = "zipfab design";
  manifest["design"] = header.name;
  manifest["source"] = header.source;
  manifest["kind"] = header.kind;
  manifest["profiles"] = {
      {"printer", header.printer}, {"material", header.material}, {"mesh", header.mesh}};
  return manifest;
}

// The files the design manifest of an earlier run in the same directory lists, if there is one.
std::vector<std::string> files_of_earlier_run(const DesignOutput& out) {
  std::ifstream in(out.directory() / PlateLoop::manifest_file);
  const Json manifest = in ? Json::parse(in, nullptr, false) : Json();
  std::vector<std::string> files;
  if (!manifest.is_object()) return files;
  for (const char* list : {"plates", "artifacts"})
    if (auto items = manifest.find(list); items != manifest.end() && items->is_array())
      for (const auto& item : *items)
        for (const char* key : {"stl", "gcode", "manifest", "file"})
          if (auto name = item.find(key); name != item.end() && name->is_string())
            files.push_back(name->get<std::string>());
  return files;
}

}  // namespace

WrittenPlate PlateLoop::write_gcode(const geometry::LayerStack& stack,
                                    const profiles::Settings& settings, const std::string& stem,
                                    const std::string& input_sha256, DesignOutput& out) {
  WrittenPlate plate;
  plate.gcode = stem + ".gcode";
  std::ofstream file(out.path(plate.gcode), std::ios::binary);
  const auto summary = printer::GcodeWriter(settings).write(stack, file);
  file.close();
  if (!file) throw std::runtime_error(fmt::format("{}: cannot write", plate.gcode));
  plate.manifest = printer::PrintManifest::file_name(stem);
  const auto manifest =
      printer::PrintManifest::make(stack, settings, summary, input_sha256, plate.gcode);
  out.write_text(plate.manifest, manifest.dump(2) + "\n");
  plate.layers = static_cast<int>(stack.layers.size());
  if (stack.mesh_pause) plate.mesh_pause_after_layer = stack.mesh_pause->after_layer;
  plate.filament_mm = rounded(summary.filament_mm, 10);
  plate.filament_g = rounded(summary.filament_g, 100);
  plate.estimated_time_s = std::round(summary.estimated_time_s);
  return plate;
}

WrittenDesign PlateLoop::write(const geometry::DesignFile& design,
                               const geometry::DesignBuild& build, DesignOutput& out,
                               PlateLoopOptions options) {
  WrittenDesign written;
  written.timings = build.timings;
  out.supersedes(files_of_earlier_run(out));
  Json manifest = manifest_json(design, build);
  Json plates = Json::array();
  for (const auto& print : build.prints) {
    const auto start = Clock::now();
    written.plates.push_back(write_plate(print, out, options.gcode));
    plates.push_back(plate_json(print, written.plates.back()));
    written.timings.push_back({print.stem(), seconds_since(start)});
  }
  manifest["plates"] = std::move(plates);

  const auto start = Clock::now();
  Json artifacts = Json::array();
  for (const auto& artifact : build.artifacts) {
    artifact.write(out.path(artifact.file));
    written.artifacts.push_back(
        {artifact.file, std::string(geometry::to_string(artifact.role)), artifact.description});
    artifacts.push_back({{"file", artifact.file},
                         {"role", geometry::to_string(artifact.role)},
                         {"description", artifact.description}});
  }
  manifest["artifacts"] = std::move(artifacts);
  written.timings.push_back({"artifacts", seconds_since(start)});

  Json timings = Json::array();
  for (const auto& [stage, s] : written.timings)
    timings.push_back({{"stage", stage}, {"s", rounded(s, 1000)}});
  manifest["timings"] = std::move(timings);
  out.write_text(manifest_file, manifest.dump(2) + "\n");
  written.manifest = std::move(manifest);
  return written;
}

}  // namespace zipfab::output

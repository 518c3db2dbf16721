#include "output/plate_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <thread>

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

// Where one plate's files go. They are registered with the output by the calling thread:
// AtomicOutput is not shared between the threads that write plates.
struct PlateFiles {
  std::string stem;
  std::filesystem::path stl, gcode, manifest;
};

PlateFiles files_of(const std::string& stem, AtomicOutput& out, bool gcode) {
  PlateFiles files{stem, out.path(stem + ".stl"), {}, {}};
  if (gcode) {
    files.gcode = out.path(stem + ".gcode");
    files.manifest = out.path(printer::PrintManifest::file_name(stem));
  }
  return files;
}

WrittenPlate write_gcode_to(const geometry::LayerStack& stack, const profiles::Settings& settings,
                            const PlateFiles& files, const std::string& input_sha256,
                            const Json& manifest_extra = Json::object()) {
  WrittenPlate plate;
  plate.gcode = files.gcode.filename().string();
  std::ofstream file(files.gcode, std::ios::binary);
  const auto summary = printer::GcodeWriter(settings).write(stack, file);
  file.close();
  if (!file) throw std::runtime_error(fmt::format("{}: cannot write", plate.gcode));
  plate.manifest = files.manifest.filename().string();
  auto manifest = printer::PrintManifest::make(stack, settings, summary, input_sha256, plate.gcode);
  for (const auto& [key, value] : manifest_extra.items()) manifest[key] = value;
  std::ofstream text(files.manifest, std::ios::binary);
  text << manifest.dump(2) << "\n";
  text.close();
  if (!text) throw std::runtime_error(fmt::format("{}: cannot write", plate.manifest));
  plate.layers = static_cast<int>(stack.layers.size());
  if (stack.mesh_pause) plate.mesh_pause_after_layer = stack.mesh_pause->after_layer;
  plate.filament_mm = rounded(summary.filament_mm, 10);
  plate.filament_g = rounded(summary.filament_g, 100);
  plate.estimated_time_s = std::round(summary.estimated_time_s);
  return plate;
}

// The plate's STL (its parts in one file), then with G-code: sliced, written, its manifest.
WrittenPlate write_plate(const geometry::DesignPrint& print, const PlateFiles& files) {
  const std::vector<geometry::TriangleMesh> parts = print.parts();
  {
    geometry::TriangleMesh mesh(files.stl.filename().string());
    for (const auto& part : parts) mesh.append(part);
    geometry::StlWriter::write_binary(mesh, files.stl.string());
  }
  WrittenPlate plate;
  if (!files.gcode.empty()) {
    // A print's parts are placed on the bed already (DesignPrint::parts): never centred.
    profiles::Settings settings = print.settings;
    settings.set(profiles::key::center_part.name, false,
                 "zipfab design: plates are placed on the bed");
    const auto stack = geometry::PlateSlicer::slice(parts, settings);
    plate = write_gcode_to(stack, settings, files, printer::Sha256::file_hex(files.stl));
  }
  plate.number = print.number;
  plate.stl = files.stl.filename().string();
  return plate;
}

// Plates are independent prints: they are written on up to one thread per core, each writing
// only its own files, and gathered in plate order; the first plate that failed (in plate order)
// throws, and no new plate starts after a failure.
std::vector<WrittenPlate> write_plates(const std::vector<geometry::DesignPrint>& prints,
                                       AtomicOutput& out, PlateLoopOptions options,
                                       std::vector<double>& seconds) {
  const std::size_t count = prints.size();
  std::vector<PlateFiles> files;
  for (const auto& print : prints) files.push_back(files_of(print.stem(), out, options.gcode));
  std::vector<WrittenPlate> plates(count);
  std::vector<std::exception_ptr> errors(count);
  seconds.assign(count, 0);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  const auto work = [&] {
    for (std::size_t k; !failed && (k = next++) < count;) {
      const auto start = Clock::now();
      try {
        plates[k] = write_plate(prints[k], files[k]);
      } catch (...) {
        errors[k] = std::current_exception();
        failed = true;
      }
      seconds[k] = seconds_since(start);
    }
  };
  unsigned threads = options.threads ? options.threads : std::thread::hardware_concurrency();
  threads =
      static_cast<unsigned>(std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(count, 1)));
  std::vector<std::thread> workers;
  for (unsigned t = 1; t < threads; ++t) workers.emplace_back(work);
  work();
  for (auto& worker : workers) worker.join();
  for (const auto& error : errors)
    if (error) std::rethrow_exception(error);
  return plates;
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
std::vector<std::string> files_of_earlier_run(const AtomicOutput& out) {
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
                                    const std::string& input_sha256, AtomicOutput& out,
                                    const Json& manifest_extra) {
  return write_gcode_to(stack, settings, files_of(stem, out, true), input_sha256, manifest_extra);
}

WrittenDesign PlateLoop::write(const geometry::DesignFile& design,
                               const geometry::DesignBuild& build, AtomicOutput& out,
                               PlateLoopOptions options) {
  WrittenDesign written;
  written.timings = build.timings;
  out.supersedes(files_of_earlier_run(out));
  // Plate files of an earlier run with more plates: a plate that is no longer made must not be
  // printed.
  static const std::regex plate_file(R"(plate-\d+\.(stl|gcode|manifest\.json))");
  out.supersedes_matching(plate_file);
  Json manifest = manifest_json(design, build);
  std::vector<double> seconds;
  written.plates = write_plates(build.prints, out, options, seconds);
  Json plates = Json::array();
  for (std::size_t k = 0; k < build.prints.size(); ++k) {
    plates.push_back(plate_json(build.prints[k], written.plates[k]));
    written.timings.push_back({build.prints[k].stem(), seconds[k]});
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

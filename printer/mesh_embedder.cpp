#include "printer/mesh_embedder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>

#include "core/input_error.hpp"
#include "printer/embed_analysis.hpp"
#include "printer/embed_text.hpp"
#include "printer/embed_writer.hpp"
#include "printer/gcode_format.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/gcode_text.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

EmbedOptions EmbedOptions::from_settings(const profiles::Settings& settings) {
  EmbedOptions options;
  options.mesh_name = settings.get(profiles::key::mesh_name);
  options.mesh_thickness = settings.get(profiles::key::mesh_thickness);
  options.mesh_bond_factor = settings.get(profiles::key::mesh_bond_factor);
  options.pause = FirmwarePauseOptions::from_settings(settings);
  options.max_height = settings.get(profiles::key::max_height);
  return options;
}

MeshEmbedder::MeshEmbedder(EmbedOptions options) : options_(std::move(options)) {
  if (!(options_.mesh_thickness > 0)) throw InputError("mesh_thickness must be greater than 0");
  if (!(options_.mesh_bond_factor > 0)) throw InputError("mesh_bond_factor must be greater than 0");
  if (options_.after_layer && options_.at_z)
    throw InputError("give either --after-layer or --at-z, not both");
}

namespace {

using namespace embed;

// Three passes over the lines (slicer, layers, output); `for_each_line(f)` calls f(line) for
// every input line in order, `sink(line)` takes every output line.
template <class ForEachLine, class Sink>
EmbedReport embed_lines(const EmbedOptions& options, ForEachLine&& for_each_line, Sink&& sink) {
  EmbedReport report;
  SlicerDetector detector;
  std::string ending;  // "\r" when the file's lines end in "\r\n"; inserted lines copy it
  for_each_line([&](const std::string& line) {
    if (report.lines_in++ == 0 && !line.empty() && line.back() == '\r') ending = "\r";
    detector.add_line(line);
  });
  report.source = detector.result();
  report.pause_mode = options.pause.mode;
  const SlicerConventions& conventions = report.source;

  const Analysis analysis = analyse(for_each_line, conventions);
  check_layers(analysis, conventions);
  const auto& layers = analysis.layers;
  report.layer_count = static_cast<int>(std::count_if(
      layers.begin(), layers.end(), [](const auto& layer) { return layer.extrudes(); }));
  report.firmware_retraction = analysis.firmware_retraction;
  const Choice choice = choose_layers(analysis, options);
  plan_bonding(analysis, choice, options, report);
  for (const auto& [line, what] : analysis.pauses)
    report.warnings.push_back(
        fmt::format("line {}: the file already pauses here ({}); that pause stays", line, what));
  if (!conventions.has_feature_types)
    report.warnings.push_back(
        "the file has no feature types (;TYPE:): the outer wall cannot be told apart, so every "
        "extrusion of the bonding layer is scaled");
  FirmwarePauseOptions pause_options = options.pause;
  if (options.flavour_from_file && conventions.flavour)
    pause_options.flavour = *conventions.flavour;
  report.flavour = pause_options.flavour;

  EmbedWriter writer(options, analysis, choice, conventions, pause_options, ending, report,
                     [&sink](std::string line) { sink(std::move(line)); });
  for_each_line([&](const std::string& line) { writer.line(line); });
  writer.finish();
  return report;
}

}  // namespace

EmbedResult MeshEmbedder::embed(const std::vector<std::string>& lines) const {
  EmbedResult result;
  result.lines.reserve(lines.size() + 32);
  result.report = embed_lines(
      options_,
      [&lines](auto&& f) {
        for (const auto& line : lines) f(line);
      },
      [&result](std::string&& line) { result.lines.push_back(std::move(line)); });
  return result;
}

EmbedReport MeshEmbedder::embed(std::istream& in, std::ostream& out) const {
  auto for_each_line = [&in](auto&& f) {
    in.clear();
    in.seekg(0);
    if (!in) throw std::runtime_error("cannot read the G-code input twice (not a file?)");
    std::string line;
    while (std::getline(in, line)) f(line);
    if (in.bad()) throw std::runtime_error("error reading the G-code input");
  };
  std::string buffer;
  constexpr std::size_t flush_bytes = 1 << 16;
  auto sink = [&](std::string&& line) {
    buffer += line;
    buffer += '\n';
    if (buffer.size() >= flush_bytes) {
      out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      buffer.clear();
    }
  };
  EmbedReport report = embed_lines(options_, for_each_line, sink);
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  return report;
}

std::vector<std::string> MeshEmbedder::read_lines(std::istream& in) {
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    check_text(line, lines.size() + 1);
    lines.push_back(line);
  }
  return lines;
}

void MeshEmbedder::write_lines(const std::vector<std::string>& lines, std::ostream& out) {
  std::string buffer;
  buffer.reserve(1 << 16);
  for (const auto& line : lines) {
    buffer += line;
    buffer += '\n';
    if (buffer.size() >= (1 << 16)) {
      out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      buffer.clear();
    }
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

namespace {

std::string_view class_name(FeatureClass feature_class) {
  switch (feature_class) {
    case FeatureClass::outer_wall:
      return "outer_wall";
    case FeatureClass::part:
      return "part";
    case FeatureClass::off_part:
      return "off_part";
    case FeatureClass::unknown:
      return "unknown";
    case FeatureClass::none:
      return "none";
  }
  return "?";
}

double rounded(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

}  // namespace

nlohmann::json EmbedReport::to_json() const {
  nlohmann::json features = nlohmann::json::object();
  for (const auto& [type, feature] : bonding_features)
    features[type.empty() ? "(none)" : type] = {
        {"class", class_name(feature.feature_class)},
        {"scaled", feature.scaled},
        {"moves", feature.moves},
        {"filament_before_mm", rounded(feature.filament_before_mm, 5)},
        {"filament_after_mm", rounded(feature.filament_after_mm, 5)}};
  nlohmann::json out = {{"source",
                         {{"slicer", to_string(source.slicer)},
                          {"generator", source.generator},
                          {"layer_markers", to_string(source.markers)},
                          {"z_move_before_marker", source.z_move_before_marker},
                          {"feature_types", source.has_feature_types},
                          {"relative_e", relative_e},
                          {"firmware_retraction", firmware_retraction}}},
                        {"layer_count", layer_count},
                        {"pause",
                         {{"layer", pause_layer},
                          {"z", rounded(pause_z, 3)},
                          {"after_line", pause_after_line},
                          {"output_line", pause_output_line},
                          {"mode", to_string(pause_mode)},
                          {"flavour", to_string(flavour)}}},
                        {"bonding",
                         {{"layer", bonding_layer},
                          {"z", rounded(bonding_z, 3)},
                          {"layer_height", rounded(bonding_layer_height, 3)},
                          {"flow", rounded(bonding_flow, 4)},
                          {"first_line", bonding_first_line},
                          {"last_line", bonding_last_line},
                          {"features", features}}},
                        {"gap",
                         {{"inserted", gap_inserted},
                          {"mm", rounded(gap_mm, 3)},
                          {"empty_layers", gap_layers},
                          {"z_lifted_lines", z_lifted_lines}}},
                        {"lines_in", lines_in},
                        {"lines_out", lines_out},
                        {"lines_changed", lines_changed},
                        {"lines_inserted", lines_inserted},
                        {"e_added_mm", rounded(e_added_mm, 5)},
                        {"warnings", warnings}};
  if (rebase_after_line) out["rebase_after_line"] = *rebase_after_line;
  return out;
}

std::string EmbedReport::text() const {
  std::string out;
  out += fmt::format("  source: {}, {} E{}\n", source.description(),
                     relative_e ? "relative" : "absolute",
                     firmware_retraction ? ", firmware retraction (G10/G11)" : "");
  std::string pause_kind =
      pause_mode == PauseMode::host
          ? fmt::format("host marker `@pause mesh layer={} z={}`", pause_layer,
                        fmt::format("{:.3f}", pause_z))
          : fmt::format("firmware sequence, {} ({})", to_string(pause_mode), to_string(flavour));
  out +=
      fmt::format("  pause: after layer {} at Z {} (source line {}; output line {}), {}\n",
                  pause_layer, xyz_text(pause_z), pause_after_line, pause_output_line, pause_kind);
  if (gap_inserted)
    out += fmt::format("  gap: inserted, every later Z lifted by {} mm ({} lines)\n",
                       xyz_text(gap_mm), z_lifted_lines);
  else
    out += fmt::format("  gap: in the model, {} mm{}\n", xyz_text(gap_mm),
                       gap_layers.empty()
                           ? std::string()
                           : fmt::format(" (empty layers: {})", fmt::join(gap_layers, ", ")));
  out += fmt::format(
      "  bonding layer {} at Z {} (height {} mm): flow {} except the outer wall, lines {}–{}\n",
      bonding_layer, xyz_text(bonding_z), xyz_text(bonding_layer_height),
      percent_text(bonding_flow), bonding_first_line, bonding_last_line);
  for (const auto& [type, feature] : bonding_features)
    out +=
        fmt::format("    {:<28} {:>5} moves  E {} → {} mm{}\n", type.empty() ? "(no type)" : type,
                    feature.moves, format_e(feature.filament_before_mm),
                    format_e(feature.filament_after_mm), feature.scaled ? "" : "  (kept)");
  out += fmt::format("  lines changed {}, inserted {}; E added {} mm{}\n", lines_changed,
                     lines_inserted, format_e(e_added_mm),
                     rebase_after_line
                         ? fmt::format("; G92 E re-base after line {}", *rebase_after_line)
                         : std::string());
  if (warnings.empty()) {
    out += "  warnings: none\n";
  } else {
    out += fmt::format("  warnings: {}\n", warnings.size());
    for (const auto& warning : warnings) out += "    - " + warning + "\n";
  }
  return out;
}

}  // namespace zipfab::printer

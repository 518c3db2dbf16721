#include "printer/embed_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/input_error.hpp"
#include "printer/embed_text.hpp"
#include "printer/gcode_text.hpp"

namespace zipfab::printer::embed {

namespace {

// The numbers the embedder rewrites are held in fixed steps (to_scaled): refuse, naming the
// line, any that no print can mean. 10 km is beyond any spool and far inside what steps hold.
constexpr double kMaxCoordinateMm = 1e7;

void check_range(const GcodeReader& reader, std::size_t n) {
  const auto refuse = [&](std::string_view what, double value) {
    throw InputError(fmt::format("line {}: {} {} is beyond any print (at most {:g} mm)", n, what,
                                 value, kMaxCoordinateMm));
  };
  const GcodeCommand& command = reader.command();
  for (const char letter : {'X', 'Y', 'Z', 'E'}) {
    if (command.has(letter) && !(std::fabs(command.get(letter)) <= kMaxCoordinateMm))
      refuse(std::string(1, letter), command.get(letter));
  }
  const auto at = reader.position();
  for (const double value : {at.x, at.y, at.z})
    if (!(std::fabs(value) <= kMaxCoordinateMm)) refuse("the position", value);
  if (!(std::fabs(reader.e()) <= kMaxCoordinateMm)) refuse("E in total", reader.e());
}

}  // namespace

Analysis analyse(const LineSource& for_each_line, const SlicerConventions& conventions) {
  Analysis analysis;
  GcodeReader reader;
  LayerTracker tracker(conventions.markers);
  std::size_t n = 0;
  for_each_line([&](const std::string& raw) {
    ++n;
    check_text(raw, n);
    const std::size_t host_lines = reader.host_lines().size();
    const GcodeMove* move = reader.read_line(raw);
    check_range(reader, n);
    const std::string& name = reader.command().name;
    if (name == "G20")
      throw InputError(fmt::format("line {}: inch units (G20) are not supported", n));
    if (!name.empty()) ++analysis.commands;
    if (tracker.update(reader, move)) {
      LayerInfo layer;
      layer.index = tracker.index();
      layer.start_line = n;
      layer.z_start = reader.position().z;
      analysis.layers.push_back(layer);
    }
    LayerInfo* layer = tracker.slot() >= 0 ? &analysis.layers[tracker.slot()] : nullptr;
    const std::string& comment = reader.comment();
    if (layer != nullptr && comment.starts_with("Z:") && !layer->z_comment) {
      double z = 0;
      if (parse_real(std::string_view(comment).substr(2), z)) {
        if (!(std::fabs(z) <= kMaxCoordinateMm)) {
          throw InputError(fmt::format("line {}: ;Z:{} is beyond any print (at most {:g} mm)", n, z,
                                       kMaxCoordinateMm));
        }
        layer->z_comment = z;
      }
    }
    if (reader.host_lines().size() > host_lines) {
      const std::string& text = reader.host_lines().back().text;
      if (text.starts_with("pause")) {
        analysis.pauses.emplace_back(n, "@" + text);
        if (text.starts_with("pause mesh")) analysis.mesh_pause_line = n;
      }
    }
    if (comment.starts_with("PAUSE:mesh")) analysis.mesh_pause_line = n;
    if (is_pause_command(name)) analysis.pauses.emplace_back(n, name);
    if (move == nullptr) return;
    if (move->firmware_retraction) analysis.firmware_retraction = true;
    if (layer != nullptr && is_move_command(name) && reader.command().has('E')) {
      if (layer->first_e_line == 0) layer->first_e_line = n;
      layer->last_e_line = n;
    }
    if (move->kind != MoveKind::extrusion) return;
    analysis.last_extrusion_line = n;
    if (layer == nullptr) return;  // a purge line in the start G-code
    if (layer->extrusions++ == 0) {
      layer->first_extrusion_line = n;
      layer->z_extrusion = move->to.z;
      layer->relative_e = reader.relative_e();
    }
    layer->last_extrusion_line = n;
  });
  return analysis;
}

namespace {

// The most common step between consecutive printed layers: the file's layer height.
double nominal_layer_height(const std::vector<LayerInfo>& layers) {
  std::map<std::int64_t, int> steps;
  const LayerInfo* previous = nullptr;
  for (const auto& layer : layers) {
    if (!layer.extrudes()) continue;
    if (previous != nullptr) {
      const auto step = to_scaled(layer.z() - previous->z(), 3);
      if (step > 0) ++steps[step];
    }
    previous = &layer;
  }
  std::int64_t best = 0;
  int best_count = 0;
  for (const auto& [step, count] : steps)
    if (count > best_count) best = step, best_count = count;
  return static_cast<double>(best) / 1000.0;
}

std::string layer_range_text(const std::vector<LayerInfo>& layers) {
  int first = 0, last = 0;
  bool any = false;
  for (const auto& layer : layers) {
    if (!layer.extrudes()) continue;
    if (!any) first = layer.index;
    last = layer.index;
    any = true;
  }
  return fmt::format("{}–{}", first, last);
}

}  // namespace

Choice choose_layers(const Analysis& analysis, const EmbedOptions& options) {
  const auto& layers = analysis.layers;
  std::optional<std::size_t> pause;
  if (options.after_layer) {
    const int wanted = *options.after_layer;
    for (std::size_t slot = 0; slot < layers.size(); ++slot)
      if (layers[slot].index == wanted) {
        pause = slot;
        break;
      }
    if (!pause) {
      int highest = layers.front().index, lowest = layers.front().index;
      for (const auto& layer : layers) {
        highest = std::max(highest, layer.index);
        lowest = std::min(lowest, layer.index);
      }
      if (wanted > highest)
        throw InputError(fmt::format("layer {} is past the end: the file's layers are {}", wanted,
                                     layer_range_text(layers)));
      if (wanted < lowest)
        throw InputError(fmt::format("layer {} is not in the file: its layers are {}", wanted,
                                     layer_range_text(layers)));
      throw InputError(fmt::format(
          "layer {} is not in the file (the slicer left it out because it prints nothing): "
          "choose the last printed layer below the mesh",
          wanted));
    }
    if (!layers[*pause].extrudes())
      throw InputError(fmt::format(
          "layer {} (line {}) prints nothing: choose the last printed layer below the mesh", wanted,
          layers[*pause].start_line));
  } else if (options.at_z) {
    const double z = *options.at_z;
    const LayerInfo *below = nullptr, *above = nullptr;
    for (std::size_t slot = 0; slot < layers.size(); ++slot) {
      const auto& layer = layers[slot];
      if (!layer.extrudes()) continue;
      if (std::fabs(layer.z() - z) <= z_tolerance) {
        pause = slot;
        break;
      }
      if (layer.z() < z && (below == nullptr || layer.z() > below->z())) below = &layer;
      if (layer.z() > z && (above == nullptr || layer.z() < above->z())) above = &layer;
    }
    if (!pause) {
      if (above == nullptr)
        throw InputError(fmt::format("Z {} is past the end: the top layer {} ends at Z {}",
                                     xyz_text(z), below ? below->index : 0,
                                     xyz_text(below ? below->z() : 0)));
      if (below == nullptr)
        throw InputError(fmt::format("Z {} is below the first layer (layer {} at Z {})",
                                     xyz_text(z), above->index, xyz_text(above->z())));
      throw InputError(fmt::format(
          "no printed layer ends at Z {}: the nearest are layer {} (Z {}) and layer {} (Z {})",
          xyz_text(z), below->index, xyz_text(below->z()), above->index, xyz_text(above->z())));
    }
  } else {
    throw InputError("choose the layer the mesh is laid on: --after-layer N or --at-z Z");
  }
  std::optional<std::size_t> bonding;
  for (std::size_t slot = *pause + 1; slot < layers.size(); ++slot)
    if (layers[slot].extrudes()) {
      bonding = slot;
      break;
    }
  const auto& p = layers[*pause];
  if (!bonding)
    throw InputError(
        fmt::format("layer {} (Z {}) is the last printed layer: nothing is printed above the mesh",
                    p.index, xyz_text(p.z())));
  const auto& b = layers[*bonding];
  if (b.z() <= p.z() + z_tolerance / 2)
    throw InputError(fmt::format(
        "layer {} (line {}, Z {}) is not above layer {} (Z {}): objects printed one after "
        "another (sequential printing) cannot share a mesh",
        b.index, b.start_line, xyz_text(b.z()), p.index, xyz_text(p.z())));
  return {*pause, *bonding};
}

// The layers as a mesh print needs them: something extrudes, one object after another is
// refused (it cannot share a mesh), and the file has no mesh pause of its own yet.
void check_layers(const Analysis& analysis, const SlicerConventions& conventions) {
  if (analysis.commands == 0) throw InputError("not G-code: no G-code commands found");
  const auto& layers = analysis.layers;
  const bool any_extrusion =
      std::any_of(layers.begin(), layers.end(), [](const auto& layer) { return layer.extrudes(); });
  if (!any_extrusion)
    throw InputError(
        "no recognisable layers: no ;LAYER: or ;LAYER_CHANGE comments with extrusion in them, "
        "and no extrusion moves");
  if (conventions.markers == LayerMarkers::layer_n)
    for (std::size_t slot = 1; slot < layers.size(); ++slot)
      if (layers[slot].index <= layers[slot - 1].index)
        throw InputError(
            fmt::format("line {}: layer {} comes after layer {}: objects printed one after another "
                        "(sequential printing) cannot share a mesh",
                        layers[slot].start_line, layers[slot].index, layers[slot - 1].index));
  // Objects printed one after another start again at the bed.
  const LayerInfo* previous = nullptr;
  for (const auto& layer : layers) {
    if (!layer.extrudes()) continue;
    if (previous != nullptr && layer.z() < previous->z() - z_tolerance)
      throw InputError(fmt::format(
          "line {}: layer {} (Z {}) is below layer {} (Z {}): objects printed one after another "
          "(sequential printing) cannot share a mesh",
          layer.first_extrusion_line, layer.index, xyz_text(layer.z()), previous->index,
          xyz_text(previous->z())));
    previous = &layer;
  }
  if (analysis.mesh_pause_line)
    throw InputError(fmt::format(
        "line {}: the file already has a mesh pause (slice it without a mesh, then embed)",
        *analysis.mesh_pause_line));
}

// The bonding layer's height, the gap the mesh lies in and the flow through it, into the
// report (with its warnings); returns the flow.
double plan_bonding(const Analysis& analysis, const Choice& choice, const EmbedOptions& options,
                    EmbedReport& report) {
  const auto& layers = analysis.layers;
  const double thickness = options.mesh_thickness;
  const LayerInfo& pause = layers[choice.pause_slot];
  const LayerInfo& bonding = layers[choice.bonding_slot];
  report.pause_layer = pause.index;
  report.pause_z = pause.z();
  report.pause_after_line = pause.last_extrusion_line;
  report.bonding_layer = bonding.index;
  report.bonding_first_line = bonding.first_e_line;
  report.bonding_last_line = bonding.last_e_line;
  report.relative_e = bonding.relative_e;
  for (std::size_t slot = choice.pause_slot + 1; slot < choice.bonding_slot; ++slot)
    report.gap_layers.push_back(layers[slot].index);

  // The bonding layer's own height: its step from the layer below, unless that step spans a gap
  // the slicer left out (then the file's usual layer height).
  const double nominal = nominal_layer_height(layers);
  const double step = bonding.z() - layers[choice.bonding_slot - 1].z();
  double height = step;
  if (nominal > 0 && (step <= 0 || step > 1.5 * nominal + 1e-6)) height = nominal;
  if (!(height > 0))
    throw InputError(fmt::format("layer {} (line {}): cannot tell its layer height", bonding.index,
                                 bonding.start_line));
  report.bonding_layer_height = height;
  const double model_gap = bonding.z() - height - pause.z();
  if (options.insert_gap || (options.gap_when_needed && model_gap < thickness - z_tolerance)) {
    report.gap_inserted = true;
    report.gap_mm = thickness;
    if (model_gap > 0.5 * height)
      report.warnings.push_back(fmt::format(
          "the model already leaves {} mm empty above layer {}; with --insert-gap the mesh lies "
          "in {} mm",
          xyz_text(model_gap), pause.index, xyz_text(model_gap + thickness)));
  } else {
    if (model_gap < thickness - z_tolerance)
      throw InputError(fmt::format(
          "layer {} (line {}, Z {}) extrudes in the mesh's space above layer {} (Z {}–{}): the "
          "model has no {} mm gap there; use --insert-gap to make one, or choose the layer below "
          "the gap",
          bonding.index, bonding.first_extrusion_line, xyz_text(bonding.z()), pause.index,
          xyz_text(pause.z()), xyz_text(pause.z() + thickness), xyz_text(thickness)));
    report.gap_mm = model_gap;
    if (model_gap > thickness + 0.5 * height)
      report.warnings.push_back(fmt::format(
          "the gap in the model above layer {} is {} mm, the mesh {} mm: the bonding layer will "
          "not press the mesh onto the part",
          pause.index, xyz_text(model_gap), xyz_text(thickness)));
  }
  const double flow = (1 + thickness / height) * options.mesh_bond_factor;
  report.bonding_flow = flow;
  report.bonding_z = bonding.z() + (report.gap_inserted ? thickness : 0);
  return flow;
}

}  // namespace zipfab::printer::embed

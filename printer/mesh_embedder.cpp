#include "printer/mesh_embedder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>

#include "core/input_error.hpp"
#include "printer/gcode_format.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/gcode_text.hpp"
#include "profiles/settings.hpp"

namespace zipfab::printer {

namespace {

constexpr double z_tolerance = 0.0015;   // mm: slicers write Z with 3 decimals
constexpr double new_layer_dz = 0.0005;  // files without markers: a new Z of extrusion
constexpr std::int64_t e_scale = GcodeFormat::e_scale;

bool parse_int(std::string_view text, int& value) {
  text = trim(text);
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end != text.data();
}

bool parse_real(std::string_view text, double& value) {
  text = trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  auto [end, error] =
      std::from_chars(text.data(), text.data() + text.size(), value, std::chars_format::fixed);
  return error == std::errc() && end != text.data();
}

bool is_move_command(std::string_view name) {
  return name == "G0" || name == "G1" || name == "G2" || name == "G3";
}

// Commands that stop a print for the operator.
bool is_pause_command(std::string_view name) {
  return name == "M0" || name == "M1" || name == "M25" || name == "M125" || name == "M226" ||
         name == "M600" || name == "M601" || name == "PAUSE";
}

std::string xyz_text(double mm) {
  std::string text;
  append_xyz(text, mm);
  return text;
}

std::string e_steps_text(std::int64_t steps) {
  std::string text;
  append_fixed(text, steps, GcodeFormat::e_decimals);
  return text;
}

std::string percent_text(double flow) {
  std::string text;
  append_number(text, flow * 100, 1);
  return text + " %";
}

// Where the number of `letter`'s word is in a move line: [begin, end) into the line.
struct Span {
  std::size_t begin = 0, end = 0;
};

std::optional<Span> number_span(const std::string& line, char letter) {
  // Bounded as GcodeReader reads the line: the comment, then the last '*' before it.
  std::size_t end = std::min(line.find(';'), line.size());
  if (const auto star = line.rfind('*', end); star != std::string::npos && star < end) end = star;
  std::size_t i = 0;
  auto skip_spaces = [&] {
    while (i < end && is_space(line[i])) ++i;
  };
  skip_spaces();
  if (i + 1 < end && upper(line[i]) == 'N' && (is_digit(line[i + 1]) || line[i + 1] == '-')) {
    while (i < end && !is_space(line[i])) ++i;  // "N12 "
    skip_spaces();
  }
  if (i < end) ++i;  // the command word: "G1", "G01"
  while (i < end && (is_digit(line[i]) || line[i] == '.')) ++i;
  for (; i < end; ++i) {
    if (upper(line[i]) != letter) continue;
    std::size_t j = i + 1;
    while (j < end && (is_digit(line[j]) || line[j] == '.' || line[j] == '-' || line[j] == '+'))
      ++j;
    if (j > i + 1) return Span{i + 1, j};
    // A bare flag ("G1 X5 E"), which the reader takes as 0: the number goes right after it.
    if (j == end || is_space(line[j])) return Span{j, j};
  }
  return std::nullopt;
}

// "N12 G1 X5*71": the checksum is the XOR of every byte before '*'.
void fix_checksum(std::string& line) {
  const auto semicolon = line.find(';');
  const auto star = line.rfind('*', semicolon);
  const auto first = line.find_first_not_of(" \t");
  if (star == std::string::npos || first == std::string::npos || upper(line[first]) != 'N') return;
  if (semicolon < star) return;
  unsigned checksum = 0;
  for (std::size_t i = 0; i < star; ++i) checksum ^= static_cast<unsigned char>(line[i]);
  std::size_t end = star + 1;
  while (end < line.size() && is_digit(line[end])) ++end;
  line.replace(star + 1, end - star - 1, std::to_string(checksum));
}

void replace_number(std::string& line, char letter, const std::string& text) {
  const auto span = number_span(line, letter);
  if (!span)
    throw std::logic_error("mesh embedder: no " + std::string(1, letter) + " word in \"" + line +
                           "\"");
  line.replace(span->begin, span->end - span->begin, text);
  fix_checksum(line);
}

// Keeps a '\r' line end when a whole line is replaced.
std::string same_ending(const std::string& original, std::string replacement) {
  if (!original.empty() && original.back() == '\r') replacement += '\r';
  return replacement;
}

void check_text(const std::string& line, std::size_t number) {
  for (unsigned char c : line)
    if (c == 0 || (c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f)
      throw InputError(fmt::format("line {}: not G-code text (binary data)", number));
}

// Follows the layers of a file the same way in both passes: markers, or new Z of extrusion.
class LayerTracker {
 public:
  explicit LayerTracker(LayerMarkers markers) : markers_(markers) {}

  // Called after every line; returns true if the line starts a layer.
  bool update(const GcodeReader& reader, const GcodeMove* move) {
    const std::string& comment = reader.comment();
    switch (markers_) {
      case LayerMarkers::layer_change:
        if (comment == "LAYER_CHANGE") return start(count_);
        break;
      case LayerMarkers::layer_n:
        if (comment.starts_with("LAYER:")) {
          int index = 0;
          if (parse_int(std::string_view(comment).substr(6), index)) return start(index);
        }
        break;
      case LayerMarkers::none:
        if (move != nullptr && move->kind == MoveKind::extrusion &&
            (slot_ < 0 || std::fabs(move->to.z - z_) > new_layer_dz)) {
          z_ = move->to.z;
          return start(count_);
        }
        break;
    }
    return false;
  }

  int slot() const { return slot_; }    // position in file order, -1 before the first layer
  int index() const { return index_; }  // as the file numbers it

 private:
  bool start(int index) {
    ++slot_;
    ++count_;
    index_ = index;
    return true;
  }

  LayerMarkers markers_;
  int slot_ = -1, index_ = -1, count_ = 0;
  double z_ = 0;
};

struct LayerInfo {
  int index = -1;
  std::size_t start_line = 0;
  std::optional<double> z_comment;    // ";Z:"
  std::optional<double> z_extrusion;  // Z of the first extrusion
  double z_start = 0;                 // nozzle Z where the layer starts
  std::size_t extrusions = 0, first_extrusion_line = 0, last_extrusion_line = 0;
  std::size_t first_e_line = 0, last_e_line = 0;  // moves with an E word
  bool relative_e = false;

  double z() const { return z_comment ? *z_comment : z_extrusion ? *z_extrusion : z_start; }
  bool extrudes() const { return extrusions > 0; }
};

struct Analysis {
  std::vector<LayerInfo> layers;  // by slot
  std::size_t last_extrusion_line = 0;
  std::size_t commands = 0;
  bool firmware_retraction = false;
  std::vector<std::pair<std::size_t, std::string>> pauses;  // already in the file
  std::optional<std::size_t> mesh_pause_line;  // a zipfab mesh pause already in the file
};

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

template <class ForEachLine>
Analysis analyse(ForEachLine&& for_each_line, const SlicerConventions& conventions) {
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

struct Choice {
  std::size_t pause_slot = 0;
  std::size_t bonding_slot = 0;
};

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

}  // namespace

EmbedOptions EmbedOptions::from_settings(const profiles::Settings& settings) {
  EmbedOptions options;
  options.mesh_name = settings.get_string("mesh_name");
  options.mesh_thickness = settings.get_real("mesh_thickness");
  options.mesh_bond_factor = settings.get_real("mesh_bond_factor");
  options.pause = FirmwarePauseOptions::from_settings(settings);
  options.max_height = settings.get_real("max_height");
  return options;
}

MeshEmbedder::MeshEmbedder(EmbedOptions options) : options_(std::move(options)) {
  if (!(options_.mesh_thickness > 0)) throw InputError("mesh_thickness must be greater than 0");
  if (!(options_.mesh_bond_factor > 0)) throw InputError("mesh_bond_factor must be greater than 0");
  if (options_.after_layer && options_.at_z)
    throw InputError("give either --after-layer or --at-z, not both");
}

namespace {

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
  if (options.insert_gap) {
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
  report.bonding_z = bonding.z() + (options.insert_gap ? thickness : 0);
  return flow;
}

// The last pass: every source line, rewritten where the mesh print needs it (E scaled in the
// bonding layer, Z lifted over an inserted gap), with the pause inserted after the pause
// layer's last extrusion and E re-based after the bonding layer.
class EmbedWriter {
 public:
  using Sink = std::function<void(std::string)>;

  EmbedWriter(const EmbedOptions& options, const Analysis& analysis, const Choice& choice,
              const SlicerConventions& conventions, FirmwarePauseOptions pause_options,
              std::string ending, EmbedReport& report, Sink sink)
      : options_(options),
        analysis_(analysis),
        choice_(choice),
        conventions_(conventions),
        pause_options_(std::move(pause_options)),
        ending_(std::move(ending)),
        report_(report),
        sink_(std::move(sink)),
        tracker_(conventions.markers),
        pause_(analysis.layers[choice.pause_slot]),
        bonding_(analysis.layers[choice.bonding_slot]),
        flow_(report.bonding_flow) {
    for (const auto& layer : analysis.layers)
      if (layer.extrudes()) top_z_ = std::max(top_z_, layer.z());
  }

  void line(const std::string& line) {
    ++n_;
    const GcodeMove* move = reader_.read_line(line);
    tracker_.update(reader_, move);
    const GcodeCommand& command = reader_.command();
    const std::string& name = command.name;
    std::string text = line;
    note_hotend(command);
    if (name == "M83" && offset_ != 0) rebase(n_ - 1);
    if (is_move_command(name) && command.has('E'))
      scale_e(command, move, text);
    else if (name == "G92")
      set_e(command);
    if (options_.insert_gap && paused_) lift_z(command, line, text);
    if (text != line) ++report_.lines_changed;
    emit(std::move(text));
    if (n_ == pause_.last_extrusion_line) pause_here();
    if (n_ == bonding_.last_e_line && offset_ != 0) rebase(n_);
  }

  // After the last line: the figures and the warnings only the whole pass can give.
  void finish() {
    if (offset_ != 0) throw std::logic_error("mesh embedder: E offset left at the end");
    report_.e_added_mm = static_cast<double>(added_) / e_scale;
    report_.lines_out = lines_out_;
    for (const auto& [type, feature] : report_.bonding_features)
      if (feature.feature_class == FeatureClass::unknown)
        report_.warnings.push_back(fmt::format(
            "bonding layer {}: feature type `{}` ({} moves) is not one zipfab knows; scaled",
            bonding_.index, type, feature.moves));
    std::string bridges;
    for (const auto& [type, feature] : report_.bonding_features)
      if (SlicerConventions::is_bridge(type))
        bridges += (bridges.empty() ? "`" : ", `") + type + "`";
    if (!bridges.empty())
      report_.warnings.push_back(fmt::format(
          "bonding layer {} is printed as a bridge ({}): the slicer's bridge flow is scaled by "
          "the bonding flow on top, and overhang perimeters are kept like the outer wall; for a "
          "gap in the model prefer a slicer that prints that layer normally, or slice without the "
          "gap and use --insert-gap",
          bonding_.index, bridges));
    if (none_moves_ > 0 && conventions_.has_feature_types)
      report_.warnings.push_back(fmt::format(
          "bonding layer {}: {} extrusion moves without a feature type (lines {}–{}); scaled",
          bonding_.index, none_moves_, none_first_, none_last_));
  }

 private:
  void emit(std::string line) {
    ++lines_out_;
    sink_(std::move(line));
  }
  void insert(std::string line) {
    emit(std::move(line) + ending_);
    ++report_.lines_inserted;
  }
  void rebase(std::size_t after_line) {
    insert("G92 E" + e_steps_text(source_e_));
    offset_ = 0;
    report_.rebase_after_line = after_line;
  }

  // The print's last hotend target, for a firmware pause's reheat.
  void note_hotend(const GcodeCommand& command) {
    const std::string& name = command.name;
    if ((name == "M104" || name == "M109") && command.get('S') > 0 &&
        (!command.has('T') || command.get('T') == 0))
      hotend_c_ = command.get('S');
    if (name == "M568" && command.get('P') == 0 && command.get('S') > 0)
      hotend_c_ = command.get('S');
  }

  void scale_e(const GcodeCommand& command, const GcodeMove* move, std::string& text) {
    const std::int64_t word = to_scaled(command.get('E'), GcodeFormat::e_decimals);
    const bool relative = reader_.relative_e();
    const std::int64_t delta = relative ? word : word - source_e_;
    source_e_ = relative ? source_e_ + word : word;
    std::int64_t new_delta = delta;
    const bool in_bonding = tracker_.slot() == static_cast<int>(choice_.bonding_slot);
    if (in_bonding && move != nullptr && move->kind == MoveKind::extrusion) {
      const std::string type(move->feature);
      const FeatureClass feature_class = conventions_.classify(type);
      auto& feature = report_.bonding_features[type];
      feature.feature_class = feature_class;
      feature.scaled = feature_class == FeatureClass::part ||
                       feature_class == FeatureClass::unknown ||
                       feature_class == FeatureClass::none;
      if (feature.scaled) new_delta = std::llround(static_cast<double>(delta) * flow_);
      ++feature.moves;
      feature.filament_before_mm += static_cast<double>(delta) / e_scale;
      feature.filament_after_mm += static_cast<double>(new_delta) / e_scale;
      if (feature_class == FeatureClass::none) {
        if (none_moves_++ == 0) none_first_ = n_;
        none_last_ = n_;
      }
    }
    added_ += new_delta - delta;
    if (relative) {
      if (new_delta != delta) replace_number(text, 'E', e_steps_text(new_delta));
    } else {
      offset_ += new_delta - delta;
      if (offset_ != 0) replace_number(text, 'E', e_steps_text(source_e_ + offset_));
    }
  }

  void set_e(const GcodeCommand& command) {
    if (!command.axes_given()) {
      source_e_ = 0;
      offset_ = 0;
    } else if (command.has('E')) {
      source_e_ = to_scaled(command.get('E'), GcodeFormat::e_decimals);
      offset_ = 0;
    }
  }

  void lift_z(const GcodeCommand& command, const std::string& line, std::string& text) {
    const double thickness = options_.mesh_thickness;
    if (is_move_command(command.name) && command.has('Z') && !reader_.relative_xyz()) {
      const double z = command.get('Z');
      // In the end G-code only what would come down into the lifted print is lifted; parking
      // moves above it stay where the slicer put them.
      const bool end_block = n_ > analysis_.last_extrusion_line;
      if (!end_block || z < top_z_ + thickness - 1e-9) {
        const double lifted = z + thickness;
        if (lifted > options_.max_height + 1e-9)
          throw InputError(fmt::format(
              "line {}: lifting Z {} by the mesh thickness gives {}, above the printer's "
              "max_height {}",
              n_, xyz_text(z), xyz_text(lifted), xyz_text(options_.max_height)));
        replace_number(text, 'Z', xyz_text(lifted));
        ++report_.z_lifted_lines;
      }
    } else if (command.name.empty() && reader_.comment().starts_with("Z:") &&
               trim(line).starts_with(';')) {
      double z = 0;
      if (parse_real(std::string_view(reader_.comment()).substr(2), z)) {
        text = same_ending(line, ";Z:" + xyz_text(z + thickness));
        ++report_.z_lifted_lines;
      }
    }
  }

  void pause_here() {
    if (reader_.relative_xyz())
      throw InputError(fmt::format(
          "line {}: the file moves in relative coordinates (G91) at the end of layer {}; the "
          "mesh pause needs absolute coordinates there",
          n_, pause_.index));
    paused_ = true;
    insert("; zipfab embed: pause for the mesh (" + options_.mesh_name + ") after layer " +
           std::to_string(pause_.index) + " at Z " + xyz_text(pause_.z()) + "; layer " +
           std::to_string(bonding_.index) + " bonds through it at " + percent_text(flow_) +
           " flow");
    report_.pause_output_line = lines_out_ + 1;
    if (pause_options_.mode == PauseMode::host) {
      std::string marker = "@pause mesh layer=" + std::to_string(pause_.index) + " z=";
      append_fixed_untrimmed(marker, to_scaled(pause_.z(), 3), 3);
      insert(std::move(marker));
      return;
    }
    PauseState state;
    state.x = reader_.position().x;
    state.y = reader_.position().y;
    state.z = reader_.position().z;
    state.e = static_cast<double>(source_e_ + offset_) / e_scale;
    state.relative_e = reader_.relative_e();
    state.feed_mm_s = reader_.feed_mm_min() / 60.0;
    FirmwarePauseOptions here = pause_options_;
    if (hotend_c_ > 0) here.hotend_temperature_c = hotend_c_;
    insert(";PAUSE:mesh after_layer=" + std::to_string(pause_.index) +
           " z=" + xyz_text(pause_.z()) + " mode=" + std::string(to_string(here.mode)));
    const PauseSequence sequence = firmware_pause_sequence(here, state);
    for (const auto* part : {&sequence.park, &sequence.pause, &sequence.resume})
      for (const auto& command_line : *part) insert(command_line);
  }

  const EmbedOptions& options_;
  const Analysis& analysis_;
  const Choice& choice_;
  const SlicerConventions& conventions_;
  const FirmwarePauseOptions pause_options_;
  const std::string ending_;
  EmbedReport& report_;
  Sink sink_;
  GcodeReader reader_;
  LayerTracker tracker_;
  const LayerInfo& pause_;
  const LayerInfo& bonding_;
  const double flow_;
  double top_z_ = 0;  // of the source's printed layers
  std::size_t n_ = 0, lines_out_ = 0;
  std::int64_t source_e_ = 0;  // the source's E counter, in steps of the format
  std::int64_t offset_ = 0;    // output E minus source E (absolute E, not yet re-based)
  std::int64_t added_ = 0;
  double hotend_c_ = 0;  // the print's last hotend target
  bool paused_ = false;
  std::size_t none_first_ = 0, none_last_ = 0, none_moves_ = 0;
};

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

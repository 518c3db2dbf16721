#include "printer/embed_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/input_error.hpp"
#include "printer/embed_text.hpp"
#include "printer/gcode_format.hpp"
#include "printer/gcode_text.hpp"

namespace zipfab::printer::embed {

void EmbedWriter::line(const std::string& line) {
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
  if (report_.gap_inserted && paused_) lift_z(command, line, text);
  if (text != line) ++report_.lines_changed;
  emit(std::move(text));
  if (n_ == pause_.last_extrusion_line) pause_here();
  if (n_ == bonding_.last_e_line && offset_ != 0) rebase(n_);
}

void EmbedWriter::finish() {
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
    if (SlicerConventions::is_bridge(type)) bridges += (bridges.empty() ? "`" : ", `") + type + "`";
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

void EmbedWriter::emit(std::string line) {
  ++lines_out_;
  sink_(std::move(line));
}
void EmbedWriter::insert(std::string line) {
  emit(std::move(line) + ending_);
  ++report_.lines_inserted;
}
void EmbedWriter::rebase(std::size_t after_line) {
  insert("G92 E" + e_steps_text(source_e_));
  offset_ = 0;
  report_.rebase_after_line = after_line;
}

void EmbedWriter::note_hotend(const GcodeCommand& command) {
  const std::string& name = command.name;
  if ((name == "M104" || name == "M109") && command.get('S') > 0 &&
      (!command.has('T') || command.get('T') == 0))
    hotend_c_ = command.get('S');
  if (name == "M568" && command.get('P') == 0 && command.get('S') > 0) hotend_c_ = command.get('S');
}

void EmbedWriter::scale_e(const GcodeCommand& command, const GcodeMove* move, std::string& text) {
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
                     feature_class == FeatureClass::unknown || feature_class == FeatureClass::none;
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

void EmbedWriter::set_e(const GcodeCommand& command) {
  if (!command.axes_given()) {
    source_e_ = 0;
    offset_ = 0;
  } else if (command.has('E')) {
    source_e_ = to_scaled(command.get('E'), GcodeFormat::e_decimals);
    offset_ = 0;
  }
}

void EmbedWriter::lift_z(const GcodeCommand& command, const std::string& line, std::string& text) {
  const double thickness = options_.mesh_thickness;
  if (is_move_command(command.name) && command.has('Z') && !reader_.relative_xyz()) {
    const double z = command.get('Z');
    // In the end G-code only what would come down into the lifted print is lifted; parking
    // moves above it stay where the slicer put them.
    const bool end_block = n_ > analysis_.last_extrusion_line;
    if (!end_block || z < top_z_ + thickness - 1e-9) {
      const double lifted = z + thickness;
      if (lifted > options_.max_height + 1e-9)
        throw InputError(
            fmt::format("line {}: lifting Z {} by the mesh thickness gives {}, above the printer's "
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

void EmbedWriter::pause_here() {
  if (reader_.relative_xyz())
    throw InputError(fmt::format(
        "line {}: the file moves in relative coordinates (G91) at the end of layer {}; the "
        "mesh pause needs absolute coordinates there",
        n_, pause_.index));
  paused_ = true;
  insert("; zipfab embed: pause for the mesh (" + options_.mesh_name + ") after layer " +
         std::to_string(pause_.index) + " at Z " + xyz_text(pause_.z()) + "; layer " +
         std::to_string(bonding_.index) + " bonds through it at " + percent_text(flow_) + " flow");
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
  insert(";PAUSE:mesh after_layer=" + std::to_string(pause_.index) + " z=" + xyz_text(pause_.z()) +
         " mode=" + std::string(to_string(here.mode)));
  const PauseSequence sequence = firmware_pause_sequence(here, state);
  for (const auto* part : {&sequence.park, &sequence.pause, &sequence.resume})
    for (const auto& command_line : *part) insert(command_line);
}

}  // namespace zipfab::printer::embed

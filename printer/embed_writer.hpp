// The last pass of MeshEmbedder: every source line, rewritten where the mesh print needs it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "printer/embed_analysis.hpp"
#include "printer/firmware_pause.hpp"

namespace zipfab::printer::embed {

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

  void line(const std::string& line);
  // After the last line: the figures and the warnings only the whole pass can give.
  void finish();

 private:
  void emit(std::string line);
  void insert(std::string line);
  void rebase(std::size_t after_line);
  // The print's last hotend target, for a firmware pause's reheat.
  void note_hotend(const GcodeCommand& command);
  void scale_e(const GcodeCommand& command, const GcodeMove* move, std::string& text);
  void set_e(const GcodeCommand& command);
  void lift_z(const GcodeCommand& command, const std::string& line, std::string& text);
  void pause_here();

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

}  // namespace zipfab::printer::embed

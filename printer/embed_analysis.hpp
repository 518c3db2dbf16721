// The first passes of MeshEmbedder: what a file is (its layers as the slicer marks them, where
// they extrude, their E mode, pauses already in it), which layer the mesh is laid on and which
// bonds through it, and the flow of that bonding layer.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "printer/embed_text.hpp"
#include "printer/gcode_reader.hpp"
#include "printer/mesh_embedder.hpp"
#include "printer/source_slicer.hpp"

namespace zipfab::printer::embed {

// Calls its argument with every input line in order (the file is read again for each pass).
using LineSource = std::function<void(const std::function<void(const std::string&)>&)>;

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

// Reads every line (InputError for binary data or a coordinate beyond 10 km, naming the line).
Analysis analyse(const LineSource& for_each_line, const SlicerConventions& conventions);

struct Choice {
  std::size_t pause_slot = 0, bonding_slot = 0;  // indices into Analysis::layers
};
// The layers the options name (after_layer or at_z), or an InputError naming what is wrong.
Choice choose_layers(const Analysis& analysis, const EmbedOptions& options);

// The layers as a mesh print needs them: something extrudes, one object after another is
// refused (it cannot share a mesh), and the file has no mesh pause of its own yet.
void check_layers(const Analysis& analysis, const SlicerConventions& conventions);

// The bonding layer's height, the gap the mesh lies in and the flow through it, into the
// report (with its warnings); returns the flow.
double plan_bonding(const Analysis& analysis, const Choice& choice, const EmbedOptions& options,
                    EmbedReport& report);

}  // namespace zipfab::printer::embed

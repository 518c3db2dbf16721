// DesignArtifact: a file a design makes that is not printed (a cut sheet, a cut list, a bender
// program, assembly steps, labels, the layout, the assembled model), with its role.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace zipfab::geometry {

enum class ArtifactRole {
  cut_sheet,       // SVG or DXF outlines to laser-cut or knife-cut
  cut_list,        // CSV: what to cut from stock (rods, wires, strips), how long
  bender_program,  // a wire bender's program
  assembly_steps,  // Markdown steps with their figures
  figure,          // an image the assembly steps show
  labels,          // stickers or tags to print on paper
  layout,          // where the prints lie on the bed (an SVG)
  model,           // the assembled shape (STL), to look at
  report,          // an analysis to read or check (JSON: a scaffold's frame analysis)
};

// Wire strings: "cut-sheet", "cut-list", "bender-program", "assembly-steps", "figure", "labels",
// "layout", "model", "report".
std::string_view to_string(ArtifactRole role);
std::optional<ArtifactRole> artifact_role_from(std::string_view text);

struct DesignArtifact {
  std::string file;  // name in the output directory: "sheet-1.dxf"
  ArtifactRole role = ArtifactRole::layout;
  std::string description;  // one line for the operator: "cut sheet 1 of 2 (600 × 400 mm)"
  // Writes the file at the path it is given (called once, when the outputs are written);
  // throws std::exception on failure.
  std::function<void(const std::filesystem::path&)> write;

  // An artifact whose content is text made when it is written.
  static DesignArtifact text(std::string file, ArtifactRole role, std::string description,
                             std::function<std::string()> content);
};

}  // namespace zipfab::geometry

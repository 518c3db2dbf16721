// GcodeFigures: what a slicer's G-code costs the serial link, read back with zipfab's reader
// (G0-G3, M82/M83, G92, any slicer's comments): commands sent, extrusion moves, their median
// length, how many are shorter than 0.2 mm, and the net filament.
#pragma once

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

#include "printer/gcode_reader.hpp"

namespace zipfab::bench {

struct GcodeFigures {
  std::size_t commands = 0;          // lines with a command: what a host streams
  std::size_t extrusions = 0;        // moves that extrude while moving in XY
  std::size_t arcs = 0;              // G2/G3 among them
  std::size_t short_extrusions = 0;  // under 0.2 mm
  double median_extrusion_mm = 0;
  double net_e_mm = 0;

  // nullopt when the file cannot be read or holds a malformed move.
  static std::optional<GcodeFigures> read(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) return std::nullopt;
    GcodeFigures figures;
    std::vector<double> lengths;
    printer::GcodeReader reader;
    try {
      reader.read(in, [&](const printer::GcodeMove& move) {
        figures.net_e_mm += move.delta_e;
        if (move.kind != printer::MoveKind::extrusion) return;
        ++figures.extrusions;
        if (move.arc) ++figures.arcs;
        const double length = move.arc ? move.length : move.length_xy();
        lengths.push_back(length);
        if (length < 0.2) ++figures.short_extrusions;
      });
    } catch (const std::exception&) {
      return std::nullopt;
    }
    figures.commands = reader.command_count();
    if (!lengths.empty()) {
      auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
      std::nth_element(lengths.begin(), mid, lengths.end());
      figures.median_extrusion_mm = *mid;
    }
    return figures;
  }
};

}  // namespace zipfab::bench

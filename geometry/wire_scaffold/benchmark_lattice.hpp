// The benchmark lattices of Shape Structuralizer's Table 1 (spec 001 §4): k×k×k nodes, the
// sizes the paper times its solver on (k = 2..5: 8, 27, 64 and 125 nodes).
#pragma once

#include "geometry/wire_scaffold/frame_model.hpp"

namespace zipfab::geometry::wire_scaffold {

// k³ nodes `spacing_mm` apart; rods between lattice neighbours and one diagonal in every unit
// face (so the frame is braced, not only held by its joints); the bottom layer pinned and
// `top_load_N` straight down on each top node; 8 mm steel rods.
FrameModel benchmark_lattice(int k, double spacing_mm = 100, double top_load_N = 10);

}  // namespace zipfab::geometry::wire_scaffold

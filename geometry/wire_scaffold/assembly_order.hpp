// AssemblyOrder: the order in which a scaffold is put together by hand (spec 001 §5 [E]):
// breadth-first from the ground, each rod of the spanning tree bringing one new connector, and
// the loop-closing rods last, flagged, because each needs the frame to flex to go in.
#pragma once

#include <string>
#include <vector>

#include "geometry/artifacts/assembly_steps.hpp"
#include "geometry/wire_scaffold/frame_model.hpp"

namespace zipfab::geometry::wire_scaffold {

struct AssemblyMove {
  int rod = 0;
  int from_node = 0;  // placed already
  int to_node = 0;    // tree rods: placed by this move; loop rods: placed already
  int depth = 0;      // rods from the first ground node to `to_node` in the tree
  bool closes_loop = false;
};

struct AssemblyOrder {
  int first_node = 0;               // a ground node: where building starts
  std::vector<AssemblyMove> moves;  // the tree's rods in breadth-first order, then the loops'

  std::size_t loop_rods() const;
};

// From the first supported node, breadth-first; neighbours on the ground come first (the base
// is built before the rest), then by node number. Loop-closing rods go last, lowest first.
// InputError "<where>: node N is not connected to the ground (node G) by any rod" for a
// scaffold in pieces, and for one without supports.
AssemblyOrder assembly_order(const FrameModel& model, const std::string& where);

// assembly.md's steps: one per move, naming the rod, its cut length (`cut_length_mm`, one per
// rod, or empty) and the connectors it joins; loop-closing rods flagged. `title` heads them (the
// design's name); `figure`, when given, is shown with the first step (scaffold.svg, where every
// connector's number is).
AssemblySteps assembly_steps(const AssemblyOrder& order, const FrameModel& model,
                             const std::vector<double>& cut_length_mm,
                             const std::string& title = "the scaffold",
                             const std::string& figure = {});

}  // namespace zipfab::geometry::wire_scaffold

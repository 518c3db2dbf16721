// build_connector: the printed connector of one scaffold node as a watertight solid (spec 001 §5):
// a sphere hub, one sleeve per rod, each bored from the stop radius outwards, the node number
// embossed where no sleeve is, the hub cut flat to stand on; then turned and placed for printing.
#pragma once

#include "geometry/triangle_mesh.hpp"
#include "geometry/wire_scaffold/connector_spec.hpp"

namespace zipfab::geometry {

struct ConnectorBuildOptions {
  bool emboss = true;      // the node number, in seven-segment digits, on the hub
  double emboss_mm = 0.6;  // how far the digits stand out of the hub (spec 001 §5)
  int segments = 48;       // around each sleeve, bore and the hub (about half that pole to pole)
};

// The connector in the scaffold's axes with the node's centre at the origin: closed, outward
// facing, not self-intersecting (checked after rounding). Throws std::runtime_error naming the node
// if CGAL's corefinement fails or rounding breaks the solid on every try, which the specs of
// connector_specs have not been seen to do.
TriangleMesh build_connector(const wire_scaffold::ConnectorSpec& spec,
                             const ConnectorBuildOptions& options = {});

// `connector` (as build_connector gives it) turned so that the spec's down direction points along
// −Z (every sleeve leans away from the bed as far as the node allows, and the flat, if any, lies
// on it), with its lowest point at z = 0 and the node's centre over x = y = 0.
TriangleMesh oriented_for_print(const TriangleMesh& connector,
                                const wire_scaffold::ConnectorSpec& spec);

}  // namespace zipfab::geometry

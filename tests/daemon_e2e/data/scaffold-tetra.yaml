# A tetrahedron of 3.175 mm steel rods for the daemon's end-to-end tests: its four small
# connectors need two plates on the 100 × 40 mm bed of small-bed.yaml, with no mesh pause.
zipfab: 1
kind: wire_scaffold
name: scaffold-tetra
rods: {diameter_mm: 3.175, material: steel}
scaffold:
  mode: explicit
  explicit:
    nodes: [[0, 0, 0], [80, 0, 0], [40, 69.282, 0], [40, 23.094, 65.320]]
    edges: [[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]]
analysis:
  ground: {select: z_min, bc: pinned}
  loads: [{nodes: top, total_N: 20, dir: [0, 0, -1]}]
connectors: {fit_clearance_mm: 0.15}
printer: prusa-mk4
material: pla
set: {infill_density: 20}

# A stool: a 420 mm frustum (examples/parts/stool-frustum.stl) cut by three planes into rings of
# four points, linked with least twist into four legs. An 80 kg person on the seat (785 N) with
# a 5 % sideways push as they sit down, on 3/16 in (4.76 mm) aluminium rods.
zipfab: 1
kind: wire_scaffold
name: scaffold-stool
input: {mesh: parts/stool-frustum.stl, units: mm}
rods: {diameter_mm: 4.76, material: aluminium}
scaffold:
  mode: sections
  sections:
    - {point: [0, 0, 10], normal: [0, 0, 1], N: 4, phase_deg: 0}
    - {point: [0, 0, 210], normal: [0, 0, 1], N: 4}
    - {point: [0, 0, 410], normal: [0, 0, 1], N: 4}
constraints: {min_wire_mm: 30, min_angle_deg: 35}
analysis:
  ground: {select: z_min, tol_mm: 1.0, bc: pinned}
  loads:                                         # shared by the seat ring's four nodes
    - {nodes: top, total_N: 785, dir: [0, 0, -1]}
    - {nodes: top, total_N: 39, dir: [1, 0, 0]}
refine: {max_iters: 20, pick: top}
connectors: {fit_clearance_mm: 0.15, emboss: true}
printer: prusa-mk4
material: petg

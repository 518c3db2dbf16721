# The paper's first user-study task (Shape Structuralizer, CHI 2019): a 15 cm cube of 1/8 in
# (3.175 mm) steel rods that carries 6 kg (about two books) on its top. The mesh simplifies to
# its 8 corners; the faces' diagonals stay as rods and brace it.
zipfab: 1
kind: wire_scaffold
name: scaffold-cube
input: {mesh: parts/cube-150.stl, units: mm, scale: 1.0}
rods: {diameter_mm: 3.175, material: steel}      # 3.175 … 15.84 mm; profiles/rods/
scaffold:
  mode: auto                                     # auto | sections | explicit
  auto: {target_vertices: 8}
constraints: {min_wire_mm: 30, min_angle_deg: 35}
analysis:
  ground: {select: z_min, tol_mm: 1.0, bc: pinned}
  loads: [{nodes: top, total_N: 58.84, dir: [0, 0, -1]}]   # 6 kg shared by the top corners
refine: {max_iters: 20, pick: top}
connectors: {fit_clearance_mm: 0.15, emboss: true}
printer: prusa-mk4
material: petg

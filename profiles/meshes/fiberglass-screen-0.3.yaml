# Fiberglass window screen, 0.3 mm thick (the StructCurves paper's mesh backbone).
mesh_name: fiberglass window screen 0.3 mm
mesh_thickness: 0.3
mesh_bond_factor: 1.10
mesh_lower_layers: 3

# Nylon netting, 0.5 mm: a coarse, strong backbone for large structures.
mesh_name: nylon netting 0.5 mm
mesh_thickness: 0.5
mesh_bond_factor: 1.10
mesh_lower_layers: 4

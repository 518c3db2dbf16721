# Polyester tulle, 0.15 mm: a light, open fabric for wearables.
mesh_name: polyester tulle 0.15 mm
mesh_thickness: 0.15
mesh_bond_factor: 1.10
mesh_lower_layers: 3

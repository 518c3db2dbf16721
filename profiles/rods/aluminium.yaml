# Aluminium rod, 6061-T6 (the common extruded rod stock): E 68.9 GPa, G 26 GPa, yield 276 MPa
# (typical datasheet values). Half as stiff as steel for the same yield: a scaffold of it bends
# about three times as far under the same load.
name: aluminium
E_GPa: 68.9
G_GPa: 26
yield_MPa: 276

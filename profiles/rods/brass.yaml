# Brass rod, C36000 free-cutting brass, half hard (the common round stock): E 97 GPa, G 37 GPa,
# yield 310 MPa (typical datasheet values). Annealed (soft) brass yields at a third of that:
# for such rod, copy this file under a new name with your rod's figure.
name: brass
E_GPa: 97
G_GPa: 37
yield_MPa: 310

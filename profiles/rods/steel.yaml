# Mild steel rod (drill rod, music wire and hobby-shop steel rod behave alike here): the
# Shape Structuralizer spec's steel. E and G are steel's textbook values; the yield is the
# conservative end of mild steel (AISI 1018 and its kin: 250 MPa annealed, more cold drawn).
name: steel
E_GPa: 200
G_GPa: 79.3
yield_MPa: 250

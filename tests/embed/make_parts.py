#!/usr/bin/env python3
"""Writes the test parts of tests/embed/ as small ASCII STL files (run from anywhere)."""
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def box(x0, y0, z0, sx, sy, sz):
    """An axis-aligned box: 12 triangles, outward normals."""
    v = [(x0 + dx * sx, y0 + dy * sy, z0 + dz * sz) for dz in (0, 1) for dy in (0, 1) for dx in (0, 1)]
    faces = [((0, 2, 3), (0, 3, 1), (0, 0, -1)), ((4, 5, 7), (4, 7, 6), (0, 0, 1)),
             ((0, 1, 5), (0, 5, 4), (0, -1, 0)), ((2, 6, 7), (2, 7, 3), (0, 1, 0)),
             ((0, 4, 6), (0, 6, 2), (-1, 0, 0)), ((1, 3, 7), (1, 7, 5), (1, 0, 0))]
    return [(normal, [v[i] for i in tri]) for a, b, normal in faces for tri in (a, b)]


def write(name, triangles):
    with open(os.path.join(HERE, name), "w") as out:
        out.write("solid %s\n" % name)
        for normal, points in triangles:
            out.write(" facet normal %g %g %g\n  outer loop\n" % normal)
            for p in points:
                out.write("   vertex %g %g %g\n" % p)
            out.write("  endloop\n endfacet\n")
        out.write("endsolid %s\n" % name)


# A plain part: the mesh gap is made by `zipfab embed --insert-gap`.
write("box-20x10x3.stl", box(0, 0, 0, 20, 10, 3))
# A part with the mesh's gap in the model: a 0.9 mm base (3 layers of 0.3 mm), nothing from 0.9 to
# 1.2 mm (one layer: the 0.3 mm fiberglass screen), and the upper part from 1.2 to 3 mm.
write("gap-box-20x10x3.stl", box(0, 0, 0, 20, 10, 0.9) + box(0, 0, 1.2, 20, 10, 1.8))

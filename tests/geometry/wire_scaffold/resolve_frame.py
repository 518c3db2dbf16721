#!/usr/bin/python3
"""An independent re-solve of a zipfab fea-report.json with numpy.

Its own 3D frame elements (Euler-Bernoulli, 6 DOF a node, a dense stiffness matrix, its own
choice of the rods' local axes), the report's scaffold as the only input. Prints the largest
differences from the report's displacements, reactions and nodal stresses, relative to their
largest magnitude, and exits 1 when one is above the tolerance (default 1e-6)."""
import json
import sys

import numpy as np


def element_stiffness(E, G, A, I, J, L):
    """The 12x12 stiffness in local axes, DOFs u v w rx ry rz at each end."""
    k = np.zeros((12, 12))
    axial, torsion = E * A / L, G * J / L
    for a, b, value in ((0, 6, axial), (3, 9, torsion)):
        k[a, a] = k[b, b] = value
        k[a, b] = k[b, a] = -value
    b12, b6, b4, b2 = 12 * E * I / L**3, 6 * E * I / L**2, 4 * E * I / L, 2 * E * I / L
    # Bending in x-y (v, rz) and in x-z (w, ry): the same terms, the coupling signs mirrored.
    for v, r, sign in ((1, 5, 1.0), (2, 4, -1.0)):
        block = np.array([[b12, sign * b6, -b12, sign * b6],
                          [sign * b6, b4, -sign * b6, b2],
                          [-b12, -sign * b6, b12, -sign * b6],
                          [sign * b6, b2, -sign * b6, b4]])
        dofs = [v, r, v + 6, r + 6]
        for i, di in enumerate(dofs):
            for j, dj in enumerate(dofs):
                k[di, dj] = block[i, j]
    return k


def rotation(axis):
    """Rows: local x (along the rod), y, z in global axes. Y is the reference here (zipfab
    takes Z): for a round section the result does not depend on it."""
    x = axis / np.linalg.norm(axis)
    reference = np.array([0.0, 1.0, 0.0]) if abs(x[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    z = np.cross(x, reference)
    z /= np.linalg.norm(z)
    y = np.cross(z, x)
    return np.array([x, y, z])


def solve(scaffold):
    nodes = np.array(scaffold["nodes_mm"], dtype=float)
    rod = scaffold["rod"]
    d, E, G = rod["diameter_mm"], rod["E_MPa"], rod["G_MPa"]
    A, I, J = np.pi * d**2 / 4, np.pi * d**4 / 64, np.pi * d**4 / 32
    n = len(nodes)
    K = np.zeros((6 * n, 6 * n))
    elements = []
    for a, b in scaffold["rods"]:
        axis = nodes[b] - nodes[a]
        L = np.linalg.norm(axis)
        T = np.kron(np.eye(4), rotation(axis))
        k_local = element_stiffness(E, G, A, I, J, L)
        dofs = list(range(6 * a, 6 * a + 6)) + list(range(6 * b, 6 * b + 6))
        K[np.ix_(dofs, dofs)] += T.T @ k_local @ T
        elements.append((a, b, T, k_local, dofs))
    f = np.zeros(6 * n)
    for load in scaffold["loads"]:
        f[6 * load["node"]:6 * load["node"] + 3] += load["force_N"]
    fixed = set()
    for support in scaffold["supports"]:
        count = 6 if support["condition"] == "fixed" else 3
        fixed.update(range(6 * support["node"], 6 * support["node"] + count))
    free = [i for i in range(6 * n) if i not in fixed]
    u = np.zeros(6 * n)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
    reactions = K @ u - f
    stress = np.zeros(n)
    for a, b, T, k_local, dofs in elements:
        forces = k_local @ (T @ u[dofs])
        for node, offset in ((a, 0), (b, 6)):
            N, Tq, My, Mz = forces[offset], forces[offset + 3], forces[offset + 4], forces[offset + 5]
            sigma = abs(N) / A + np.hypot(My, Mz) * (d / 2) / I
            tau = abs(Tq) * (d / 2) / J
            stress[node] = max(stress[node], np.sqrt(sigma**2 + 3 * tau**2))
    return u.reshape(n, 6), reactions.reshape(n, 6), stress


def relative_difference(ours, theirs):
    ours, theirs = np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)
    scale = max(np.max(np.abs(ours)), 1e-300)
    return float(np.max(np.abs(ours - theirs)) / scale)


def main(path, tolerance):
    with open(path) as file:
        report = json.load(file)
    u, reactions, stress = solve(report["scaffold"])
    solution = report["solution"]
    supported = [r["node"] for r in solution["reactions"]]
    reported_reactions = [r["force_N"] + r["moment_Nmm"] for r in solution["reactions"]]
    differences = {
        "displacements": relative_difference(u, solution["displacements"]),
        "reactions": relative_difference(reactions[supported], reported_reactions),
        "node_stress_MPa": relative_difference(stress, solution["node_stress_MPa"]),
        "max_displacement_mm": relative_difference(
            [np.max(np.linalg.norm(u[:, :3], axis=1))], [solution["max_displacement_mm"]]),
    }
    worst = 0.0
    for name, difference in differences.items():
        print(f"{name}: largest relative difference {difference:.3e}")
        worst = max(worst, difference)
    print(f"{len(u)} nodes, {len(report['scaffold']['rods'])} rods, numpy dense solve")
    return 0 if worst <= tolerance else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], float(sys.argv[2]) if len(sys.argv) > 2 else 1e-6))

"""How stiff each surface kind bends for one xi: a flat 1 m sheet (40 x 40 cells) rolled
isometrically onto a cylinder of radius 2 m along x, along z and along the diagonal, its
elastic energy against the plate's xi kappa^2 A / 2 (eta ~ 0, so bending is all there is).
The grid reads 0.975-0.987 (its boundary row); imported meshes bend by hinges, whose energy
depends on the triangulation and on the direction. Run:
    PYTHONPATH=build/python /usr/bin/python3 apps/bench/bending_anisotropy.py
"""
import math

import numpy as np

import malha

N = 40; L = 1.0; h = L / N; xi = 1e-3; R = 2.0; kappa = 1 / R
def grid_pts():
    xs = np.linspace(0, L, N + 1)
    X, Z = np.meshgrid(xs, xs, indexing="ij")
    return np.column_stack([X.ravel(), np.zeros(X.size), Z.ravel()])
def idx(i, j): return i * (N + 1) + j
def right_tris(alternate=False):
    F = []
    for i in range(N):
        for j in range(N):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            if alternate and (i + j) % 2:
                F += [[a, b, d], [b, c, d]]
            else:
                F += [[a, b, c], [a, c, d]]
    return F
def quads():
    return [[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)] for i in range(N) for j in range(N)]
def bend_x(P):  # roll about the z axis: isometric, curvature kappa along x
    x = P[:, 0]
    return np.column_stack([R * np.sin(x / R), R * (1 - np.cos(x / R)), P[:, 2]])
def bend_z(P):
    z = P[:, 2]
    return np.column_stack([P[:, 0], R * (1 - np.cos(z / R)), R * np.sin(z / R)])
def bend_diag(P):
    u = (P[:, 0] + P[:, 2]) / math.sqrt(2); v = (P[:, 0] - P[:, 2]) / math.sqrt(2)
    x2 = R * np.sin(u / R); y = R * (1 - np.cos(u / R))
    return np.column_stack([(x2 + v) / math.sqrt(2), y, (x2 - v) / math.sqrt(2)])
target = 0.5 * xi * kappa ** 2 * L * L
base = {"material": {"eta": 1e-9, "xi": xi}, "gravity": [0, 0, 0], "integrator": "explicit", "dt": 1e-4}
P = grid_pts()
for form in ("energy", "hinges"):
    material = dict(base["material"], bending=form)
    for name, F in [("right triangles", right_tris()), ("alternating diagonals", right_tris(True)), ("quads", quads())]:
        pb = malha.Problem(dict(base, material=material, surface={"weld": False}), positions=P, faces=F)
        rest = pb.rest_positions
        out = [pb.elastic_energy(bend(rest)) / target for bend in (bend_x, bend_z, bend_diag)]
        print(f"{form:7s} {name:22s} E / (xi kappa^2 A / 2): along x {out[0]:.3f}, along z {out[1]:.3f}, diagonal {out[2]:.3f}")
g = malha.Problem(dict(base, surface={"kind": "plane", "rows": N + 1, "cols": N + 1}))
rest = g.rest_positions
print("grid", [round(g.elastic_energy(b(rest)) / target, 3) for b in (bend_x, bend_z, bend_diag)])

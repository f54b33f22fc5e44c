#!/usr/bin/python3
"""Frames of an imported mesh keep the file's layout, on real runs of the program.

    mesh_layout.py MALHA WORK

- an exporter-style UV sphere (seam and pole vertices duplicated, vt per corner, vn per vertex,
  two groups with their own materials, smoothing groups, comments, CR LF line ends) inflated by
  pressure: every frame is the file byte for byte except its v and vn lines; the v lines are
  the run's positions and the vn lines unit normals pointing out of the inflated sphere;
- an OFF with vertex and face colours: frames keep the colours, comments and face order.
"""
import json
import math
import os
import shutil
import subprocess
import sys

malha, work = sys.argv[1:3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


# The UV sphere: rings 0..R (poles duplicated per column), columns 0..C (seam duplicated).
R, C = 8, 12
lines = ["# exporter-style UV sphere", "mtllib sphere.mtl", "o sphere"]
index = {}
for i in range(R + 1):
    for j in range(C + 1):
        th, ph = math.pi * i / R, 2 * math.pi * j / C
        index[i, j] = len(index) + 1
        lines.append("v %.6f %.6f %.6f" % (0.5 * math.sin(th) * math.cos(ph), 0.5 * math.cos(th), 0.5 * math.sin(th) * math.sin(ph)))
for i in range(R + 1):
    for j in range(C + 1):
        lines.append("vt %.6f %.6f" % (j / C, 1 - i / R))
for i in range(R + 1):
    for j in range(C + 1):
        th, ph = math.pi * i / R, 2 * math.pi * j / C
        lines.append("vn %.4f %.4f %.4f" % (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)))
for half, (lo, hi) in enumerate(((0, R // 2), (R // 2, R))):
    lines += ["g %s" % ("north", "south")[half], "usemtl %s" % ("red", "blue")[half], "s 1"]
    for i in range(lo, hi):
        for j in range(C):
            a, b, c, d = index[i, j], index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]
            # Counter-clockwise seen from outside, as exporters write them.
            if i == 0:
                lines.append("f %d/%d/%d %d/%d/%d %d/%d/%d" % (a, a, a, c, c, c, b, b, b))
            elif i == R - 1:
                lines.append("f %d/%d/%d %d/%d/%d %d/%d/%d" % (a, a, a, d, d, d, b, b, b))
            else:
                lines.append("f %d/%d/%d %d/%d/%d %d/%d/%d %d/%d/%d  # a quad" % (a, a, a, d, d, d, c, c, c, b, b, b))
obj = "\r\n".join(lines) + "\r\n"
open(os.path.join(work, "sphere.obj"), "w", newline="").write(obj)
scene = {"surface": {"mesh": "sphere.obj"}, "material": {"eta": 1.0, "density": 0.05, "damping": 0.5},
         "gravity": [0, 0, 0], "pressure": 0.8, "integrator": "quasi_newton", "dt": 0.01, "steps": 40,
         "output": {"every": 20, "formats": ["obj", "off"]}}
json.dump(scene, open(os.path.join(work, "sphere.json"), "w"))
r = subprocess.run([malha, "simulate", os.path.join(work, "sphere.json"), "--out", os.path.join(work, "s"), "--quiet"],
                   capture_output=True, text=True)
check(r.returncode == 0, f"sphere run exited {r.returncode}: {r.stderr}")


def split(text):
    return text.split("\r\n")


src = split(obj)
for k in (0, 1, 2):
    frame = open(os.path.join(work, "s", "frame_%05d.obj" % k), newline="").read()
    out = split(frame)
    check(len(out) == len(src), f"frame {k}: {len(out)} lines for the file's {len(src)}")
    kept = [(a, b) for a, b in zip(src, out) if not (a.startswith("v ") or a.startswith("vn "))]
    check(all(a == b for a, b in kept), f"frame {k}: a line other than v / vn changed: "
          + str(next(((a, b) for a, b in kept if a != b), None)))
    v = [[float(x) for x in l.split()[1:4]] for l in out if l.startswith("v ")]
    vn = [[float(x) for x in l.split()[1:4]] for l in out if l.startswith("vn ")]
    check(len(v) == (R + 1) * (C + 1) and len(vn) == len(v), f"frame {k}: {len(v)} v and {len(vn)} vn lines")
    centre = [sum(p[i] for p in v) / len(v) for i in range(3)]
    radius = sum(math.dist(p, centre) for p in v) / len(v)
    # The two pole copies no face uses (column C at each pole) keep their vn as written.
    unused = {index[0, C] - 1, index[R, C] - 1}
    for q, (p, n) in enumerate(zip(v, vn)):
        if q in unused:
            continue
        length = math.sqrt(sum(x * x for x in n))
        outward = sum((p[i] - centre[i]) * n[i] for i in range(3)) / (math.dist(p, centre) * length)
        check(abs(length - 1) < 1e-6 and outward > 0.95, f"frame {k}: normal {n} at {p} is not a unit outward normal")
    if k == 2:
        check(radius > 0.52, f"the sphere did not inflate: radius {radius}")
# The OFF frames of an OBJ input are plain OFF (the file's layout is an OBJ's).
off = open(os.path.join(work, "s", "frame_00002.off")).read().split("\n")
check(off[0] == "OFF", f"OFF frame header: {off[0]}")

# An OFF with colours and comments.
cube = """OFF
# a cube with vertex and face colours
8 6 0
-0.5 -0.5 -0.5 255 0 0
0.5 -0.5 -0.5 0 255 0
0.5 0.5 -0.5 0 0 255
-0.5 0.5 -0.5 255 255 0
-0.5 -0.5 0.5 0 255 255
0.5 -0.5 0.5 255 0 255
0.5 0.5 0.5 10 20 30
-0.5 0.5 0.5 40 50 60
4 0 3 2 1 0.1 0.2 0.3
4 4 5 6 7 0.4 0.5 0.6
4 0 1 5 4 0.7 0.8 0.9
4 2 3 7 6 1 0 0
4 1 2 6 5 0 1 0
4 3 0 4 7 0 0 1
"""
open(os.path.join(work, "cube.off"), "w").write(cube)
scene = {"surface": {"mesh": "cube.off"}, "gravity": [0, 0, 0], "pressure": 0.2, "material": {"damping": 1.0},
         "dt": 0.01, "steps": 20, "output": {"every": 10, "formats": ["off"]}}
json.dump(scene, open(os.path.join(work, "cube.json"), "w"))
r = subprocess.run([malha, "simulate", os.path.join(work, "cube.json"), "--out", os.path.join(work, "c"), "--quiet"],
                   capture_output=True, text=True)
check(r.returncode == 0, f"cube run exited {r.returncode}: {r.stderr}")
src = cube.split("\n")
frame = open(os.path.join(work, "c", "frame_00002.off")).read().split("\n")
check(len(frame) == len(src), "the OFF frame has another number of lines")
for i, (a, b) in enumerate(zip(src, frame)):
    if 3 <= i < 11:  # vertex lines: new coordinates, the same colour
        check(a.split()[3:] == b.split()[3:] and a.split()[:3] != b.split()[:3], f"OFF vertex line {i}: {a!r} -> {b!r}")
    else:
        check(a == b, f"OFF line {i} changed: {a!r} -> {b!r}")

if failures:
    print("\n".join(failures[:20]))
    sys.exit(1)
print("mesh_layout: all checks passed")

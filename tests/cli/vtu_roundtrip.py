#!/usr/bin/python3
"""ParaView frames read back through a real reader (meshio): every frame's points and faces are
the OBJ frame's, the fields mean what they say, and frames.pvd lists every frame with its
simulated time, as does each file's TimeValue and DIR/frames.csv; binary (the default) and ASCII
frames read back identically.

    vtu_roundtrip.py MALHA SCENES WORK
"""
import json
import math
import os
import re
import subprocess
import sys

import meshio
import numpy as np

malha, scenes, work = sys.argv[1:4]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def obj(path):
    v, f = [], []
    for line in open(path):
        t = line.split()
        if t and t[0] == "v":
            v.append([float(x) for x in t[1:4]])
        elif t and t[0] == "f":
            f.append([int(x.split("/")[0]) - 1 for x in t[1:]])
    return np.array(v), f


def run(name, scene_file, steps, encoding=None):
    scene = json.load(open(os.path.join(scenes, scene_file)))
    scene["output"] = {"every": 1, "formats": ["obj", "vtu"]}
    if encoding:
        scene["output"]["vtu_encoding"] = encoding
    scene["steps"] = steps
    scene.pop("duration", None)
    for o in scene.get("obstacles", []):  # mesh obstacles resolve beside the original scene
        if "mesh" in o:
            o["mesh"] = os.path.join(scenes, o["mesh"])
    os.makedirs(work, exist_ok=True)
    path = os.path.join(work, name + ".json")
    json.dump(scene, open(path, "w"))
    out = os.path.join(work, name)
    subprocess.run([malha, "simulate", path, "--out", out, "--overwrite", "--quiet"], check=True)
    return scene, out


# The crush's 100 frames are written as ASCII: Debian's meshio converts a raw appended file by
# rewriting each DataArray's offset in place and then looking the next one up by its old
# offset, so a rewritten offset that equals a later array's old one makes it read the wrong
# array (the crush's frame 25: its points' base64 length, 10828, is its area_ratio's raw offset).
# The files are valid (each array decodes at its own offset); fig4 and fig5 test the raw encoding.
for name, scene_file, steps, encoding in [("fig4", "figure4_sphere_stays_closed.json", 8, None),
                                          ("fig5", "figure5_plane_onto_sphere.json", 8, None),
                                          ("crush", "self_sphere_crushed.json", 100, "ascii")]:
    scene, out = run(name, scene_file, steps, encoding)
    summary = json.load(open(os.path.join(out, "summary.json")))
    dt = scene["dt"]
    pvd = open(os.path.join(out, "frames.pvd")).read()
    entries = re.findall(r'timestep="([^"]+)" part="0" file="([^"]+)"', pvd)
    check(len(entries) == summary["frames"] == steps + 1, f"{name}: {len(entries)} pvd entries for {summary['frames']} frames")
    frames_csv = [l.split(",") for l in open(os.path.join(out, "frames.csv")).read().splitlines()[1:]]
    check([int(r[1]) for r in frames_csv] == list(range(summary["frames"])), f"{name}: frames.csv lists {len(frames_csv)} frames")
    previous = None
    least = math.inf
    for k, (t, file) in enumerate(entries):
        check(file == f"frame_{k:05d}.vtu", f"{name}: entry {k} names {file}")
        check(abs(float(t) - k * dt) <= 1e-12, f"{name}: frame {k} at t = {t}, expected {k * dt}")
        m = meshio.read(os.path.join(out, file))
        check(m.field_data.get("TimeValue", [None])[0] == float(t), f"{name}: frame {k}'s TimeValue is not the pvd's {t}")
        check(k >= len(frames_csv) or (int(frames_csv[k][0]) == k and float(frames_csv[k][2]) == float(t)),
              f"{name}: frames.csv row {k} is {frames_csv[k] if k < len(frames_csv) else None}, the pvd's time {t}")
        v, faces = obj(os.path.join(out, f"frame_{k:05d}.obj"))
        check(m.points.shape == v.shape and np.abs(m.points - v).max() <= 1e-12 * max(1.0, np.abs(v).max()),
              f"{name}: frame {k} points differ from the OBJ frame's")
        polygons = [list(c) for block in m.cells if block.type != "line" for c in block.data]
        check(sorted(map(tuple, polygons)) == sorted(map(tuple, faces)), f"{name}: frame {k} faces differ from the OBJ's")
        lines = sum(len(b.data) for b in m.cells if b.type == "line")
        if name == "fig4":
            check(lines > 0, f"{name}: no seam lines on the welded sphere")
        for field in ["velocity", "stretch_ratio", "fixed"]:
            check(field in m.point_data, f"{name}: frame {k} lacks {field}")
        fixed = m.point_data["fixed"].ravel() == 1
        check(fixed.sum() >= 1 or name == "crush", f"{name}: no fixed vertex")  # the crushed sphere is free
        vel = m.point_data["velocity"]
        if previous is not None:
            # The paper's scheme: V_{t+dt} = (R_{t+dt} - R_t) / dt, eq. 25 (fig 5 has contact:
            # only the nodes the safety net did not move satisfy it, so check fig 4 only).
            if name == "fig4":
                expected = (m.points - previous) / dt
                check(np.abs(vel - expected).max() <= 1e-9 * max(1.0, np.abs(expected).max()),
                      f"{name}: frame {k} velocity is not the frame difference over dt")
            check(not fixed.any() or np.abs(m.points[fixed] - previous[fixed]).max() == 0.0, f"{name}: a fixed vertex moved at frame {k}")
        else:
            check(np.abs(vel).max() == 0.0, f"{name}: the first frame is not at rest")
            check(np.abs(m.point_data["stretch_ratio"] - 1).max() <= 1e-12, f"{name}: rest stretch ratio is not 1")
        ratios = [r for block, r in zip(m.cells, m.cell_data["area_ratio"]) if block.type != "line"]
        check(all(np.all(r > 0) for r in ratios), f"{name}: frame {k} has a non-positive area ratio")
        check(all(np.all(np.isnan(r)) for block, r in zip(m.cells, m.cell_data["area_ratio"]) if block.type == "line"),
              f"{name}: seam lines carry an area ratio")
        if name == "fig5":
            d = m.point_data.get("contact_distance")
            check(d is not None and np.isfinite(d).all(), f"{name}: frame {k} lacks a finite contact_distance")
            if d is not None:
                check(d.min() >= summary["min_obstacle_distance"] - 1e-12,
                      f"{name}: frame {k} is closer to the obstacle than the summary's minimum")
        if name == "crush":
            d = m.point_data.get("self_contact_distance")
            h = scene["self_collision"]["thickness"]
            check(d is not None and np.isfinite(d).all() and d.max() <= h, f"{name}: frame {k}: no self_contact_distance in (0, h]")
            if d is not None:
                check(d.min() >= h / 2, f"{name}: frame {k}: two elements closer than h / 2 ({d.min()})")
                least = min(least, d.min())
        previous = m.points
    if name == "crush":
        h = scene["self_collision"]["thickness"]
        check(least < h, f"{name}: the sphere never touched itself in its frames")
        # The summary's is over every substep's end, frames are steps' ends.
        check(least >= summary["self_collision"]["min_separation"] - 1e-12,
              f"{name}: the frames' least separation {least} is below the summary's {summary['self_collision']['min_separation']}")
    check("vtu" in summary["frame_formats"], f"{name}: the summary does not list vtu")
    # The obstacles' series: their shapes' triangles in their pose at each frame.
    if scene.get("obstacles"):
        series = re.findall(r'timestep="([^"]+)" part="0" file="([^"]+)"', open(os.path.join(out, "obstacles.pvd")).read())
        check([t for t, _ in series] == [t for t, _ in entries], f"{name}: obstacles.pvd's times are not the frames'")
        moving = any("path" in o for o in scene["obstacles"])
        check(all(f == (f"obstacles_{k:05d}.vtu" if moving else "obstacles.vtu") for k, (_, f) in enumerate(series)),
              f"{name}: obstacle files {sorted(set(f for _, f in series))}")
        for k, (t, f) in enumerate(series):
            m = meshio.read(os.path.join(out, f))
            which = m.point_data["obstacle"].ravel()
            check(m.cells[0].type == "triangle" and len(m.points) == len(which) >= 4, f"{name}: {f} is not the shapes' triangles")
            for j, o in enumerate(scene["obstacles"]):
                p = m.points[which == j]
                if o["kind"] == "sphere":
                    r = np.linalg.norm(p - np.array(o["center"]), axis=1)
                    check(np.abs(r - o["radius"]).max() < 1e-9, f"{name}: {f}: vertices off the sphere by {np.abs(r - o['radius']).max()}")
                elif o["kind"] == "plane":
                    # The plate's offset along its path at t, linear between keyframes.
                    path = o.get("path", [[0, 0, 0, 0]])
                    offset = np.array([np.interp(float(t), [q[0] for q in path], [q[1 + c] for q in path]) for c in range(3)])
                    d = (p - np.array(o["point"]) - offset) @ np.array(o["normal"])
                    check(np.abs(d).max() < 1e-9, f"{name}: {f}: plate {j} vertices off its plane at t = {t} by {np.abs(d).max()}")

# The same frames in ASCII: every array the same numbers, the binary files smaller.
_, binary = run("fig4", "figure4_sphere_stays_closed.json", 8)
_, ascii_ = run("fig4_ascii", "figure4_sphere_stays_closed.json", 8, "ascii")
sizes = [0, 0]
for k in range(9):
    a, b = (meshio.read(os.path.join(d, f"frame_{k:05d}.vtu")) for d in (binary, ascii_))
    sizes[0] += os.path.getsize(os.path.join(binary, f"frame_{k:05d}.vtu"))
    sizes[1] += os.path.getsize(os.path.join(ascii_, f"frame_{k:05d}.vtu"))
    same = np.array_equal(a.points, b.points) and len(a.cells) == len(b.cells) and all(
        x.type == y.type and np.array_equal(x.data, y.data) for x, y in zip(a.cells, b.cells))
    same = same and a.point_data.keys() == b.point_data.keys() and all(
        np.array_equal(a.point_data[f], b.point_data[f], equal_nan=True) for f in a.point_data)
    same = same and all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a.cell_data["area_ratio"], b.cell_data["area_ratio"]))
    check(same and a.field_data["TimeValue"][0] == b.field_data["TimeValue"][0], f"frame {k}: binary and ASCII differ")
check(sizes[0] < sizes[1] / 2, f"binary frames {sizes[0]} bytes, ASCII {sizes[1]}: not smaller")
print(f"fig4: binary frames {sizes[0]} bytes, ASCII {sizes[1]} ({sizes[1] / sizes[0]:.1f}x)")
bad = os.path.join(work, "bad.json")
open(bad, "w").write('{"surface": {}, "output": {"formats": ["vtu"], "vtu_encoding": "base64"}}')
r = subprocess.run([malha, "simulate", bad, "--out", os.path.join(work, "bad"), "--overwrite"], capture_output=True, text=True)
check(r.returncode == 2 and "output.vtu_encoding" in r.stderr, f"a bad vtu_encoding: exit {r.returncode} {r.stderr}")

for f in failures:
    print("FAIL", f)
print(f"vtu_roundtrip: {len(failures)} failures")
sys.exit(1 if failures else 0)

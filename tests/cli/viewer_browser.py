#!/usr/bin/python3
"""The viewer in a real browser (headless Chromium), and `malha render`.

    viewer_browser.py MALHA SCENES WORK

For a run of Figure 4 and one of a mesh scene: the page reports the number of frames it loaded
and that WebGL drew; a rendered PNG has the requested size, is not blank, shows the surface's
colour, and the surface's pixels change between two frames of the moving scene.
"""
import json
import os
import re
import subprocess
import sys

from PIL import Image

malha, scenes, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
failures = []
CHROMIUM = ["chromium", "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--virtual-time-budget=5000"]


def check(ok, what):
    if not ok:
        failures.append(what)


def simulate(name, scene_file, steps, every):
    scene = json.load(open(os.path.join(scenes, scene_file))) if isinstance(scene_file, str) else scene_file
    scene["steps"], scene["output"] = steps, {"every": every}
    scene.pop("duration", None)
    # Mesh paths resolve beside the scene: absolute in the copy.
    for part in [scene["surface"]] + scene.get("obstacles", []):
        for key in ("mesh", "file"):
            if key in part:
                part[key] = os.path.abspath(os.path.join(scenes, part[key]))
    path = os.path.join(work, name + ".json")
    json.dump(scene, open(path, "w"))
    out = os.path.join(work, name)
    subprocess.run([malha, "simulate", path, "--out", out, "--overwrite", "--quiet"], check=True)
    return out


def surface_mask(png):
    img = Image.open(png).convert("RGB")
    px = img.load()
    w, h = img.size
    # The surface's colour when no field is chosen: (0.88, 0.44, 0.13), shaded by the lights.
    return {(x, y) for y in range(h) for x in range(w)
            if px[x, y][0] > 90 and px[x, y][0] > 1.5 * px[x, y][1] and px[x, y][1] > 1.6 * px[x, y][2]}, img


for name, scene_file, steps, every in [("fig4", "figure4_sphere_stays_closed.json", 120, 6),
                                       # An imported mesh (the welded UV sphere) hung from one vertex.
                                       ("mesh", {"surface": {"mesh": "../uv_sphere_seams.obj"}, "dt": 0.005,
                                                 "material": {"density": 0.02, "damping": 0.04},
                                                 "fixed": [{"vertex": 0}]}, 120, 6)]:
    out = simulate(name, scene_file, steps, every)
    summary = json.load(open(os.path.join(out, "summary.json")))
    r = subprocess.run([malha, "view", out], capture_output=True, text=True)
    check(r.returncode == 0, f"{name}: view exited {r.returncode}: {r.stderr}")
    page = os.path.join(out, "index.html")
    dom = subprocess.run(CHROMIUM + ["--dump-dom", "file://" + os.path.abspath(page)], capture_output=True, text=True).stdout
    m = re.search(r'<div id="status" data-frames="(\d+)" data-webgl="(\w+)"', dom)
    check(m is not None, f"{name}: the page has no status element")
    if m:
        check(int(m.group(1)) == summary["frames"], f"{name}: the page loaded {m.group(1)} of {summary['frames']} frames")
        check(m.group(2) == "drawn", f"{name}: WebGL status '{m.group(2)}'")
    pictures = []
    for k in (0, summary["frames"] - 1):
        png = os.path.join(work, f"{name}_{k}.png")
        r = subprocess.run([malha, "render", out, "--frame", str(k), "--out", png, "--width", "320", "--height", "240"],
                           capture_output=True, text=True)
        check(r.returncode == 0, f"{name}: render exited {r.returncode}: {r.stderr}")
        mask, img = surface_mask(png)
        check(img.size == (320, 240), f"{name}: frame {k} is {img.size}, asked for 320 x 240")
        grey = img.convert("L")
        values = list(grey.getdata())
        mean = sum(values) / len(values)
        variance = sum((v - mean) ** 2 for v in values) / len(values)
        check(variance > 50, f"{name}: frame {k} is nearly blank (variance {variance:.1f})")
        check(len(mask) > 0.02 * 320 * 240, f"{name}: frame {k} shows the surface's colour on {len(mask)} pixels only")
        pictures.append(mask)
    changed = len(pictures[0] ^ pictures[1])
    check(changed > 0.01 * 320 * 240, f"{name}: the surface moved but only {changed} pixels changed")
r = subprocess.run([malha, "render", os.path.join(work, "fig4"), "--frame", "999", "--out", os.path.join(work, "x.png")],
                   capture_output=True, text=True)
check(r.returncode == 2 and "frame 999 does not exist" in r.stderr, f"render of a frame past the end: {r.returncode} {r.stderr}")
check(not os.path.exists(os.path.join(work, "x.png")), "a refused render left a picture")
r = subprocess.run([malha, "render", os.path.join(work, "nothing"), "--out", os.path.join(work, "x.png")],
                   capture_output=True, text=True)
check(r.returncode == 2 and "not a malha run directory" in r.stderr, f"render of no run: {r.returncode} {r.stderr}")

for f in failures:
    print("FAIL", f)
print(f"viewer_browser: {len(failures)} failures")
sys.exit(1 if failures else 0)

#!/usr/bin/python3
"""The viewer in a real browser (headless Chromium), and `malha render`.

    viewer_browser.py MALHA SCENES WORK

For a run of Figure 4 and one of a mesh scene: the page reports the number of frames it loaded
and that WebGL drew; a rendered PNG has the requested size, is not blank, shows the surface's
colour, and the surface's pixels change between two frames of the moving scene. A picture for
print: a strip's panels share one colour range (the union of the frames' own, or --range), drawn
as a colour bar with the field's name; a value maps to the ramp's colour in every panel; the
camera's up axis follows gravity (or --up); the title and each panel's time are drawn.
"""
import array
import base64
import json
import math
import os
import re
import signal
import subprocess
import sys
import urllib.error
import urllib.request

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
    scene["steps"], scene["output"] = steps, {"every": every, **({"formats": ["vtu"]} if name == "vtu_only" else {})}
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


def status_of(dom):
    """The viewer page's status element's data- attributes."""
    m = re.search(r'<div id="status"([^>]*)>', dom)
    return dict(re.findall(r'data-(\w+)="([^"]*)"', m.group(1))) if m else {}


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
    status = status_of(dom)
    check(status.get("frames") == str(summary["frames"]), f"{name}: the page knows {status.get('frames')} of {summary['frames']} frames")
    check(status.get("webgl") == "drawn", f"{name}: WebGL status '{status.get('webgl')}'")
    # It opens on the last frame, having loaded only the frames its camera needs (the first and
    # the last): three chunk files with the mesh's.
    check(status.get("frame") == str(summary["frames"] - 1), f"{name}: the page opened on frame {status.get('frame')}")
    check(status.get("loaded") == "2" and status.get("requests") == "3",
          f"{name}: opening loaded {status.get('loaded')} frames in {status.get('requests')} chunk requests, not 2 in 3")
    check("<td>ended</td><td>complete</td>" in dom, f"{name}: the summary table does not say the run completed")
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


def page_status(out, hash_):
    """The viewer page's status element after it drew with this URL hash."""
    page = "file://" + os.path.abspath(os.path.join(out, "index.html")) + "#" + hash_
    dom = subprocess.run(CHROMIUM + ["--dump-dom", page], capture_output=True, text=True).stdout
    return status_of(dom), dom


def dominant(px, x, y):
    """Which of r, g, b is largest at (x, y)."""
    return "rgb"[max(range(3), key=lambda c: px[x, y][c])]


fig4 = os.path.join(work, "fig4")
last = json.load(open(os.path.join(fig4, "summary.json")))["frames"] - 1
ranges = [tuple(map(float, page_status(fig4, f"render&field=stretch&frame={k}")[0].get("range", "nan,nan").split(",")))
          for k in (0, last)]
strip = tuple(map(float, page_status(fig4, f"render&field=stretch&frames=0,{last}")[0].get("range", "nan,nan").split(",")))
check(ranges[0] != ranges[1], f"frames 0 and {last} have the same stretch range {ranges[0]}: nothing to compare")
check(strip == (min(ranges[0][0], ranges[1][0]), max(ranges[0][1], ranges[1][1])),
      f"the strip's range {strip} is not the union of its frames' {ranges}")
# Stretch is 1 everywhere at rest: on 0.5 to 1.5 the ramp's middle, green, also in the strip's
# first panel (a range of its own would make it blue).
png = os.path.join(work, "strip.png")
r = subprocess.run([malha, "render", fig4, "--frames", f"0,{last}", "--field", "stretch", "--range", "0.5,1.5",
                    "--title", "Figure 4 <sphere> & seams", "--out", png, "--width", "640", "--height", "300"],
                   capture_output=True, text=True)
check(r.returncode == 0, f"strip render exited {r.returncode}: {r.stderr}")
img = Image.open(png).convert("RGB")
px = img.load()
w, h = img.size
panel = [dominant(px, x, y) for y in range(40, h - 50) for x in range(0, w // 2)
         if max(px[x, y]) - min(px[x, y]) > 60]  # coloured, not the grey background
check(len(panel) > 500 and panel.count("g") > 0.9 * len(panel),
      f"frame 0 at stretch 1 on 0.5..1.5 is not green: {len(panel)} coloured pixels, {panel.count('g')} green")
bar_y = h - 46 + 14
check([dominant(px, int(w * f), bar_y) for f in (0.26, 0.5, 0.74)] == ["b", "g", "r"],
      f"the colour bar does not run blue, green, red at y {bar_y}: {[px[int(w * f), bar_y] for f in (0.26, 0.5, 0.74)]}")
dark = sum(1 for y in range(0, 30) for x in range(w) if max(px[x, y]) < 100)
check(dark > 100, f"no title drawn above the picture ({dark} dark pixels)")
status, dom = page_status(fig4, "render&field=stretch&range=0.5,1.5&title=Figure%204%20%3Csphere%3E&frames=0," + str(last))
check("Figure 4 &lt;sphere&gt;" in dom, "the title is not on the page as text")
check("stretch (" in dom and "frame 0, t = 0 s" in dom, "the colour bar's name or a panel's time is missing")
# Up: against gravity, or as asked.
check(page_status(fig4, "render&frame=0")[0].get("up") == "0,1,0", "fig4 (gravity -y): up is not y")
check(page_status(fig4, "render&frame=0&up=-z")[0].get("up") == "0,0,-1", "--up -z was not taken")
genus2 = simulate("genus2", "mesh_drop_genus2.json", 4, 2)
subprocess.run([malha, "view", genus2], check=True, capture_output=True)
check(page_status(genus2, "render&frame=0")[0].get("up") == "0,0,1", "the genus-2 drop (gravity -z): up is not z")
for bad in ("1", "2,1", "0,inf", "a,b"):
    r = subprocess.run([malha, "render", fig4, "--range", bad, "--out", os.path.join(work, "x.png")], capture_output=True, text=True)
    check(r.returncode == 2 and "--range" in r.stderr, f"--range {bad}: exit {r.returncode} {r.stderr}")

r = subprocess.run([malha, "render", os.path.join(work, "fig4"), "--frame", "999", "--out", os.path.join(work, "x.png")],
                   capture_output=True, text=True)
check(r.returncode == 2 and "frame 999 does not exist" in r.stderr, f"render of a frame past the end: {r.returncode} {r.stderr}")
check(not os.path.exists(os.path.join(work, "x.png")), "a refused render left a picture")
r = subprocess.run([malha, "render", os.path.join(work, "nothing"), "--out", os.path.join(work, "x.png")],
                   capture_output=True, text=True)
check(r.returncode == 2 and "not a malha run directory" in r.stderr, f"render of no run: {r.returncode} {r.stderr}")

# Served: the page over HTTP loads frames lazily (the server's log counts the requests), and
# nothing but the page and its chunks is served.
server = subprocess.Popen([malha, "view", fig4, "--serve"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
url = server.stdout.readline().strip()
check(re.fullmatch(r"http://127\.0\.0\.1:\d+/index\.html", url) is not None, f"--serve printed {url!r}")
if url:
    served = status_of(subprocess.run(CHROMIUM + ["--dump-dom", url], capture_output=True, text=True).stdout)
    check(served.get("webgl") == "drawn" and served.get("frame") == str(last), f"the served page: {served}")
    base = url.rsplit("/", 1)[0]
    for refused in ("summary.json", "frame_00000.obj", ".malha-manifest", "..%2Fsummary.json"):
        try:
            code = urllib.request.urlopen(base + "/" + refused).status
        except urllib.error.HTTPError as e:
            code = e.code
        check(code == 404, f"--serve gave /{refused} with status {code}")
server.send_signal(signal.SIGTERM)
log = server.communicate(timeout=20)[1]
check(server.returncode == 0, f"--serve after SIGTERM exited {server.returncode}")
frame_requests = re.findall(r"^GET /viewer_frame_\d+\.js 200$", log, re.M)
check(len(frame_requests) == 2, f"the served page asked for {len(frame_requests)} frame chunks of {last + 1}, not 2: {log}")

# Obstacles are drawn as their shapes: Figure 5's sphere (radius 0.3) arrives as triangles
# enclosing the drawn sphere's volume, 0.71% short of the ball's.
fig5 = simulate("fig5", "figure5_plane_onto_sphere.json", 12, 6)
subprocess.run([malha, "view", fig5], check=True, capture_output=True)
chunk = open(os.path.join(fig5, "viewer_mesh.js")).read()
m = re.fullmatch(r'MALHA_CHUNK\("mesh", 0, (.*), "([0-9-]+)"\);\n', chunk, re.S)
check(m is not None, "viewer_mesh.js is not one MALHA_CHUNK call with its generation")
mesh = json.loads(m.group(1)) if m else {"obstacles": [{"vertices": "", "triangles": "", "poses": []}]}
page = open(os.path.join(fig5, "index.html")).read()
check(m is not None and f'"generation":"{m.group(2)}"' in page, "the page and its mesh chunk are of different views")
obstacle = mesh["obstacles"][0]
xyz = array.array("f", base64.b64decode(obstacle["vertices"]))
tri = array.array("I", base64.b64decode(obstacle["triangles"]))
corner = lambda v: [xyz[3 * v + c] for c in range(3)]
volume = 0.0
for t in range(0, len(tri), 3):
    a, b, c = corner(tri[t]), corner(tri[t + 1]), corner(tri[t + 2])
    volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6
radius = json.load(open(os.path.join(scenes, "figure5_plane_onto_sphere.json")))["obstacles"][0]["radius"]
ratio = volume / (4 / 3 * math.pi * radius ** 3)
check(abs(ratio - 0.99288) < 1e-3, f"Figure 5's sphere is drawn enclosing {ratio:.5f} of its volume")
check(len(obstacle["poses"]) == json.load(open(os.path.join(fig5, "summary.json")))["frames"], "an obstacle pose per frame")

# A run written only as VTU is viewed from its .vtu frames.
vtu_scene = json.load(open(os.path.join(scenes, "figure5_plane_onto_sphere.json")))
vtu_only = simulate("vtu_only", vtu_scene, 12, 6)
summary = json.load(open(os.path.join(vtu_only, "summary.json")))
check(summary["frame_formats"] == ["vtu"], f"the VTU-only run wrote {summary['frame_formats']}")
r = subprocess.run([malha, "view", vtu_only], capture_output=True, text=True)
check(r.returncode == 0, f"view of a VTU-only run exited {r.returncode}: {r.stderr}")
viewed = page_status(vtu_only, "")[0]
check(viewed.get("webgl") == "drawn" and viewed.get("frame") == "2", f"the VTU-only run's page: {viewed}")

# A run of 10^5 vertices: the page stays small (its frames are chunks beside it) and plays
# (opening shows one frame, playing at least one more: software WebGL draws 2·10^5 triangles
# slowly, so how many more depends on the machine).
big = simulate("big", {"surface": {"kind": "plane", "rows": 317, "cols": 317}, "dt": 1e-5, "integrator": "explicit",
                       "initial": {"velocity": [0, 0, 1]}}, 2, 1)
subprocess.run([malha, "view", big], check=True, capture_output=True)
size = os.path.getsize(os.path.join(big, "index.html"))
check(size < 1_000_000, f"the 10^5-vertex page is {size} bytes")
played = status_of(subprocess.run(CHROMIUM[:-1] + ["--virtual-time-budget=20000", "--dump-dom",
                                                   "file://" + os.path.abspath(os.path.join(big, "index.html")) + "#play"],
                                  capture_output=True, text=True).stdout)
check(played.get("webgl") == "drawn" and played.get("loaded") == "3" and int(played.get("shown", "0")) >= 2,
      f"the 10^5-vertex page did not play its 3 frames: {played}")
# A field the run does not have is refused before anything is drawn; --port needs --serve.
r = subprocess.run([malha, "render", fig4, "--field", "contact_distance", "--out", os.path.join(work, "y.png")],
                   capture_output=True, text=True)
check(r.returncode == 2 and "the run has no obstacles" in r.stderr, f"render --field contact_distance without obstacles: {r.returncode} {r.stderr}")
check(not os.path.exists(os.path.join(work, "y.png")), "a refused render left a picture")
r = subprocess.run([malha, "view", fig4, "--port", "8000"], capture_output=True, text=True)
check(r.returncode == 2 and "--serve" in r.stderr, f"view --port without --serve: {r.returncode} {r.stderr}")

for f in failures:
    print("FAIL", f)
print(f"viewer_browser: {len(failures)} failures")
sys.exit(1 if failures else 0)

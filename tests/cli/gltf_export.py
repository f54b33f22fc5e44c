#!/usr/bin/python3
"""`malha export` read back by two readers that share nothing with it.

    gltf_export.py MALHA SCENES WORK

- Python's struct on the .glb's bytes: the header and chunks as glTF 2.0 lays them out; each
  frame's positions (frame 0 plus its morph target) equal the OBJ frame's to float32 precision;
  the animation's times are DIR/frames.csv's; at frame k's time only target k has weight 1; the
  moving plate's translation at each frame is its path's offset.
- three.js's GLTFLoader in headless Chromium: it parses the asset, finds the morph targets, one
  animation as long as the run, and the obstacles' nodes, each its shape's triangles.
"""
import base64
import json
import os
import re
import struct
import subprocess
import sys

import numpy as np

malha, scenes, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def obj_vertices(path):
    return np.array([[float(x) for x in l.split()[1:4]] for l in open(path) if l.startswith("v ")])


def read_glb(path):
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<III", data, 0)
    check(magic == 0x46546C67 and version == 2 and length == len(data), f"header {magic:#x} {version} {length} of {len(data)}")
    json_len, json_type = struct.unpack_from("<II", data, 12)
    check(json_type == 0x4E4F534A and json_len % 4 == 0, "the first chunk is not JSON, 4-byte aligned")
    gltf = json.loads(data[20:20 + json_len])
    bin_len, bin_type = struct.unpack_from("<II", data, 20 + json_len)
    check(bin_type == 0x004E4942 and bin_len == gltf["buffers"][0]["byteLength"], "the second chunk is not the buffer")
    return gltf, data[28 + json_len:28 + json_len + bin_len]


def accessor(gltf, binary, index):
    a = gltf["accessors"][index]
    view = gltf["bufferViews"][a["bufferView"]]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[a["type"]]
    fmt = {5126: "f", 5125: "I"}[a["componentType"]]
    values = struct.unpack_from("<%d%s" % (a["count"] * width, fmt), binary, view["byteOffset"] + a.get("byteOffset", 0))
    check(view["byteOffset"] % 4 == 0 and view["byteLength"] == a["count"] * width * 4, f"accessor {index}'s view")
    out = np.array(values).reshape(a["count"], width) if width > 1 else np.array(values)
    if "min" in a:
        check(np.allclose(np.min(out, axis=0), a["min"]) and np.allclose(np.max(out, axis=0), a["max"]), f"accessor {index}'s bounds")
    return out


scene = json.load(open(os.path.join(scenes, "self_sphere_crushed.json")))
scene.pop("duration")
scene["steps"], scene["output"] = 150, {"every": 25}
path = os.path.join(work, "crush.json")
json.dump(scene, open(path, "w"))
out = os.path.join(work, "crush")
subprocess.run([malha, "simulate", path, "--out", out, "--overwrite", "--quiet", "--no-fsync"], check=True)
glb = os.path.join(work, "crush.glb")
r = subprocess.run([malha, "export", out, "--out", glb, "--overwrite"], capture_output=True, text=True)
check(r.returncode == 0 and "7 frames of 338 vertices, 2 obstacles" in r.stdout, f"export: {r.returncode} {r.stdout} {r.stderr}")

gltf, binary = read_glb(glb)
check(gltf["asset"]["version"] == "2.0" and gltf["asset"]["generator"].startswith("malha "), f"asset {gltf['asset']}")
surface = gltf["meshes"][gltf["nodes"][0]["mesh"]]["primitives"][0]
base = accessor(gltf, binary, surface["attributes"]["POSITION"])
triangles = accessor(gltf, binary, surface["indices"])
check(surface["mode"] == 4 and len(triangles) % 3 == 0 and triangles.max() < len(base), "the surface's triangles")
frames_csv = [l.split(",") for l in open(os.path.join(out, "frames.csv")).read().splitlines()[1:]]
check(len(surface["targets"]) == len(frames_csv) - 1 == 6, f"{len(surface['targets'])} morph targets for {len(frames_csv)} frames")
for k in range(len(frames_csv)):
    want = obj_vertices(os.path.join(out, f"frame_{k:05d}.obj"))
    got = base + (accessor(gltf, binary, surface["targets"][k - 1]["POSITION"]) if k else 0)
    err = np.abs(got - want).max()
    check(err <= 4e-7 * max(1.0, np.abs(want).max()), f"frame {k}: positions differ from the OBJ's by {err}")
animation = gltf["animations"][0]
weights = next(s for s, c in zip(animation["samplers"], animation["channels"]) if c["target"]["path"] == "weights")
times = accessor(gltf, binary, weights["input"])
check(np.array_equal(times, np.array([float(r[2]) for r in frames_csv], dtype=np.float32)), f"animation times {times}")
w = accessor(gltf, binary, weights["output"]).reshape(len(times), len(times) - 1)
check(np.array_equal(w, np.eye(len(times))[:, 1:]), "weights: at frame k's time target k alone at 1")
plate = scene["obstacles"][1]
moving = [c for c in animation["channels"] if c["target"]["node"] == 2]
check(sorted(c["target"]["path"] for c in moving) == ["rotation", "translation"], f"the plate's channels {moving}")
translation = next(animation["samplers"][c["sampler"]] for c in moving if c["target"]["path"] == "translation")
offsets = accessor(gltf, binary, translation["output"])
path_t = [q[0] for q in plate["path"]]
for k, t in enumerate(times):
    want = [np.interp(t, path_t, [q[1 + c] for q in plate["path"]]) for c in range(3)]
    check(np.abs(offsets[k] - want).max() < 1e-6, f"the plate at t = {t}: {offsets[k]}, its path says {want}")
check(not any(c["target"]["node"] == 1 for c in animation["channels"]), "the resting plate has channels")
# Each plate is drawn as its square: triangles of total area size^2, facing its normal.
for node, obstacle in ((1, scene["obstacles"][0]), (2, plate)):
    shape = gltf["meshes"][gltf["nodes"][node]["mesh"]]["primitives"][0]
    xyz = accessor(gltf, binary, shape["attributes"]["POSITION"]).astype(np.float64)
    tri = accessor(gltf, binary, shape["indices"]).reshape(-1, 3)
    normals = np.cross(xyz[tri[:, 1]] - xyz[tri[:, 0]], xyz[tri[:, 2]] - xyz[tri[:, 0]])
    area = np.linalg.norm(normals, axis=1).sum() / 2
    facing = normals.sum(axis=0) / np.linalg.norm(normals.sum(axis=0))
    check(shape["mode"] == 4 and abs(area - obstacle["size"] ** 2) < 1e-5 and np.abs(facing - obstacle["normal"]).max() < 1e-6,
          f"obstacle node {node}: mode {shape['mode']}, area {area}, facing {facing}")

# three.js's own loader, on the bytes, in a real browser.
three = "/usr/share/javascript/three"
page = os.path.join(work, "load.html")
with open(page, "w") as f:
    f.write("<!DOCTYPE html><html><body><div id=out>pending</div>")
    for js in ("build/three.min.js", "examples/js/loaders/GLTFLoader.js"):
        f.write("<script>" + open(os.path.join(three, js)).read().replace("</script", "<\\/script") + "</script>")
    f.write("<script>const b64 = '" + base64.b64encode(open(glb, "rb").read()).decode() + "';\n")
    f.write("""const bin = atob(b64), bytes = new Uint8Array(bin.length);
for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
new THREE.GLTFLoader().parse(bytes.buffer, '', function (g) {
  let targets = -1, meshes = 0;
  g.scene.traverse(function (o) {
    if (!o.isMesh) return;
    meshes += 1;
    if (o.geometry.morphAttributes.position) targets = o.geometry.morphAttributes.position.length;
  });
  document.getElementById('out').textContent = 'targets=' + targets + ' meshes=' + meshes + ' animations=' +
      g.animations.length + ' duration=' + g.animations[0].duration.toFixed(4);
}, function (e) { document.getElementById('out').textContent = 'error ' + e; });
</script></body></html>""")
dom = subprocess.run(["chromium", "--headless=new", "--no-sandbox", "--virtual-time-budget=10000", "--dump-dom",
                      "file://" + os.path.abspath(page)], capture_output=True, text=True).stdout
m = re.search(r'<div id="out">([^<]*)</div>', dom)
said = m.group(1) if m else dom[-300:]
print("three.js:", said)
check(said == f"targets=6 meshes=3 animations=1 duration={times[-1]:.4f}", f"three.js's GLTFLoader says: {said}")

r = subprocess.run([malha, "export", out, "--out", glb], capture_output=True, text=True)
check(r.returncode == 2 and "exists" in r.stderr, f"export over a file: {r.returncode} {r.stderr}")
r = subprocess.run([malha, "export", os.path.join(work, "nothing"), "--out", os.path.join(work, "x.glb")], capture_output=True, text=True)
check(r.returncode == 2 and "not a malha run directory" in r.stderr, f"export of no run: {r.returncode} {r.stderr}")

for f in failures:
    print("FAIL", f)
print(f"gltf_export: {len(failures)} failures")
sys.exit(1 if failures else 0)

#!/usr/bin/python3
"""Sweeps, on real runs of the program.

    sweep.py MALHA SCENES WORK

- a small sweep of Figure 1's sheet writes results.csv with a row per entry, and the charts
  (PNG and SVG); every point the charts plot (read back from the figures into plotted.json) is
  a row of the CSV, and every measured row of the CSV is plotted;
- stability where methods fail: the explicit and the paper's scheme diverge past their limits
  and the sweep records the step; the implicit methods stay finite and bounded everywhere;
- the manifest run entry by entry by GNU parallel, then collected, and by --jobs 2 give the
  same results as the sweep run in one process (every column but the wall time);
- --tolerance picks a configuration from that front whose error, measured on another scene
  (heavier, stiffer, held elsewhere) against that scene's own reference, is within it;
- `simulate` of a divergent explicit or paper run exits 3 naming the method and the step, with
  every frame written so far whole.
"""
import csv
import json
import os
import shutil
import subprocess
import sys

malha, scenes, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fig1 = os.path.join(scenes, "figure1_two_fixed_points.json")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def run(args, code=0):
    r = subprocess.run([malha] + args, capture_output=True, text=True)
    check(r.returncode == code, f"{' '.join(args)} exited {r.returncode}, not {code}: {r.stderr[-2000:]}")
    return r


def rows_of(d):
    with open(os.path.join(d, "results.csv"), newline="") as f:
        return list(csv.DictReader(f))


choices = ["--integrators", "explicit,paper,quasi_newton:bdf2,implicit", "--dt", "0.004,0.008,0.016", "--duration", "0.64",
           "--samples", "2"]
one = os.path.join(work, "one")
r = run(["sweep", fig1, "--out", one] + choices)
rows = rows_of(one)
check(len(rows) == 4 * 3 + 2, f"expected 14 rows (12 runs, 2 reference runs), got {len(rows)}")
for ext in ("png", "svg"):
    for chart in ("error_vs_wall", "error_vs_dt", "stability"):
        p = os.path.join(one, "charts", chart + "." + ext)
        check(os.path.isfile(p) and os.path.getsize(p) > 1000, f"{p} missing or empty")
check("sweep [14/14]" in r.stderr, f"no progress line for the last entry: {r.stderr[-500:]}")

# The charts plot exactly the CSV's rows.
plotted = json.load(open(os.path.join(one, "charts", "plotted.json")))
runs = [x for x in rows if x["role"] == "run"]
measured = [x for x in runs if x["finite"] == "true" and x["bounded"] == "true" and x["error_rms"]]
for m in {x["method"] for x in runs}:
    want = sorted((float(x["wall_seconds"]), float(x["error_rms"])) for x in measured if x["method"] == m)
    got = [tuple(p) for p in plotted["error_vs_wall"].get(m, [])]
    check(got == want, f"error_vs_wall {m}: plotted {got}, CSV {want}")
    want = sorted((float(x["dt"]), float(x["error_rms"])) for x in measured if x["method"] == m)
    got = [tuple(p) for p in plotted["error_vs_dt"].get(m, [])]
    check(got == want, f"error_vs_dt {m}: plotted {got}, CSV {want}")
    failed = sorted((float(x["dimensionless_dt"]), float(x["eta"])) for x in runs
                    if x["method"] == m and not (x["finite"] == "true" and x["bounded"] == "true"))
    got = sorted(tuple(p) for p in plotted["stability"][m]["failed"])
    check(got == failed, f"stability {m}: plotted failures {got}, CSV {failed}")
    # Runs that diverged have no error: drawn on the top edge at their wall time and dt.
    gone = [x for x in runs if x["method"] == m and not (x["finite"] == "true" and x["bounded"] == "true")]
    got = sorted(plotted["error_vs_wall"].get("diverged", {}).get(m, []))
    check(got == sorted(float(x["wall_seconds"]) for x in gone), f"error_vs_wall {m}: diverged drawn at {got}")
    got = sorted(plotted["error_vs_dt"].get("diverged", {}).get(m, []))
    check(got == sorted(float(x["dt"]) for x in gone), f"error_vs_dt {m}: diverged drawn at {got}")
report_text = open(os.path.join(one, "charts", "report.txt")).read()
for x in runs:
    if not (x["finite"] == "true" and x["bounded"] == "true"):
        check(f"failed at step {x['failed_step']}" in report_text, f"report.txt does not say where {x['method']} at dt {x['dt']} failed")
front = [tuple(p) for p in plotted["error_vs_wall"]["pareto"]]
check(len(front) >= 1 and all(b[0] >= a[0] and b[1] < a[1] for a, b in zip(front, front[1:])),
      f"the Pareto front is not cheaper-and-worse to dearer-and-better: {front}")
for w, e in front:  # nothing measured is both cheaper and better than a front point
    check(not any(float(x["wall_seconds"]) < w and float(x["error_rms"]) < e for x in measured), f"front point {(w, e)} dominated")

# Where methods fail (dimensionless dt 0.19, 0.37, 0.74; the explicit limit is 0.33).
def status(method, dt):
    x = next(x for x in runs if x["method"] == method and float(x["dt"]) == dt)
    return x["finite"] == "true" and x["bounded"] == "true", x
for dt in (0.008, 0.016):
    ok, x = status("explicit", dt)
    check(not ok and x["failed_step"] != "" and "step" in x["message"], f"explicit at dt {dt} did not diverge cleanly: {x}")
ok, x = status("paper", 0.016)
check(not ok and x["failed_step"] != "", f"the paper's scheme at dt 0.016 did not diverge: {x}")
for m in ("quasi_newton:bdf2", "implicit"):
    for dt in (0.004, 0.008, 0.016):
        ok, x = status(m, dt)
        check(ok, f"{m} at dt {dt} not finite and bounded: {x}")
ref = next(x for x in rows if x["role"] == "reference_check")
best = min(float(x["error_rms"]) for x in measured)
check(float(ref["reference_uncertainty"]) < 0.5 * best,
      f"the reference's uncertainty {ref['reference_uncertainty']} is not well below the least error {best}")

# The manifest through GNU parallel, then collect: the same results.
par = os.path.join(work, "parallel")
run(["sweep", fig1, "--out", par, "--plan-only"] + choices)
manifest = json.load(open(os.path.join(par, "manifest.json")))
n = len(manifest["entries"])
p = subprocess.run(["parallel", "--halt", "now,fail=1", "-j", "2", malha, "sweep", "--run", par, "--index", "{}", "--quiet",
                    ":::"] + [str(k) for k in range(n)], capture_output=True, text=True)
check(p.returncode == 0, f"GNU parallel exited {p.returncode}: {p.stderr[-1000:]}")
run(["collect", par, "--no-charts"])
prows = rows_of(par)
for a, b in zip(rows, prows):
    a2 = {k: v for k, v in a.items() if k != "wall_seconds"}
    b2 = {k: v for k, v in b.items() if k != "wall_seconds"}
    check(a2 == b2, f"entry {a['index']} differs between one process and GNU parallel: {a2} / {b2}")
check(len(prows) == len(rows), "GNU parallel's results have another number of rows")

# The same manifest run by the program's own --jobs 2 (each entry its own process).
jobs = os.path.join(work, "jobs")
run(["sweep", fig1, "--out", jobs, "--plan-only"] + choices)
r = run(["sweep", "--run", jobs, "--jobs", "2", "--no-charts"])
check(f"sweep [{n}/{n}]" in r.stderr, f"--jobs 2: no progress line for the last entry: {r.stderr[-500:]}")
for a, b in zip(rows, rows_of(jobs)):
    a2 = {k: v for k, v in a.items() if k != "wall_seconds"}
    b2 = {k: v for k, v in b.items() if k != "wall_seconds"}
    check(a2 == b2, f"entry {a['index']} differs between one process and --jobs 2: {a2} / {b2}")

# --tolerance on the front, then the choice measured on a scene not used to build it.
tol = 0.005
r = run(["collect", one, "--no-charts", "--tolerance", str(tol)])
line = [l for l in r.stdout.splitlines() if l.startswith("cheapest within")]
check(len(line) == 1, f"no choice printed: {r.stdout}")
if line:
    method = line[0].split(": ")[1].split(",")[0]
    dt = line[0].split("dt ")[1].split(" ")[0].rstrip(",")
    want = min((x for x in measured if float(x["error_rms"]) <= tol), key=lambda x: float(x["wall_seconds"]))
    check(method == want["method"] and float(dt) == float(want["dt"]), f"choice {line[0]} is not the cheapest within {tol}")
    other = json.load(open(fig1))
    other["material"].update({"density": 0.025, "eta": 0.35})
    other["fixed"] = [{"node": [12, 0]}, {"node": [12, 6]}, {"node": [12, 12]}]
    scene2 = os.path.join(work, "other_scene.json")
    json.dump(other, open(scene2, "w"))
    two = os.path.join(work, "two")
    run(["sweep", scene2, "--out", two, "--integrators", method, "--dt", dt, "--duration", "0.64", "--samples", "2",
         "--reference-dt", "0.001", "--no-charts"])
    x = next(x for x in rows_of(two) if x["role"] == "run")
    check(x["error_rms"] != "" and float(x["error_rms"]) <= tol,
          f"the chosen {method} dt {dt} has error {x['error_rms']} on the other scene, above {tol}")
    # The same choice made by the run itself: "integrator": "auto".
    other.update({"integrator": "auto", "tolerance": tol, "front": os.path.join(one, "results.csv"), "steps": 64})
    json.dump(other, open(scene2, "w"))
    run(["simulate", scene2, "--out", os.path.join(work, "auto"), "--quiet"])
    summary = json.load(open(os.path.join(work, "auto", "summary.json")))
    a = summary["auto_integrator"]
    check(a is not None and a["method"] == method and float(a["dt"]) == float(dt) and summary["dt"] == float(dt),
          f"auto chose {a}, not {method} dt {dt}")
    check(abs(summary["simulated_seconds"] - 64 * 0.005) < 1e-9, f"auto changed the simulated time: {summary['simulated_seconds']}")
    check(any(x.startswith("bending") for x in summary["left_out"]), f"left_out: {summary['left_out']}")
run(["collect", one, "--no-charts", "--tolerance", "1e-9"], code=2)

# Grid refinement: errors at the nodes each grid shares with the finest (the reference's),
# fixed nodes moved to the same parameter point; refined grids get closer (measured 45.5,
# 18.8 and 1.2 mm for 7, 13 and 25 nodes per side).
grids = os.path.join(work, "grids")
run(["sweep", fig1, "--out", grids, "--integrators", "quasi_newton:bdf2", "--dt", "0.004", "--grid", "7,13,25",
     "--duration", "0.64", "--samples", "2", "--no-charts", "--quiet"])
g = {int(x["grid"]): x for x in rows_of(grids) if x["role"] == "run"}
ref = next(x for x in rows_of(grids) if x["role"] == "reference")
check(ref["grid"] == "25", f"the reference is not on the finest grid: {ref['grid']}")
e = [float(g[n]["error_rms"]) for n in (7, 13, 25)]
check(e[0] > 2 * e[1] > 0 and e[1] > 5 * e[2] > 0, f"errors do not fall with refinement: {e}")
check(abs(e[0] - 0.0455) < 0.005 and abs(e[1] - 0.0188) < 0.002, f"grid errors moved from 45.5 and 18.8 mm: {e}")
middle = json.load(open(fig1))
middle["fixed"] = [{"node": [12, 0]}, {"node": [6, 6]}]
scene3 = os.path.join(work, "middle.json")
json.dump(middle, open(scene3, "w"))
r = run(["sweep", scene3, "--out", os.path.join(work, "badgrid"), "--grid", "8", "--duration", "0.64"], code=2)
check("fixed[1] row index 6" in r.stderr and "no node of the new one" in r.stderr, f"grid 8 for node [6, 6]: {r.stderr}")

# Divergence in `simulate`: exit 3, method and step named, frames whole.
for method, dt in (("explicit", "0.016"), ("paper", "0.03")):
    out = os.path.join(work, "diverge_" + method)
    scene = json.load(open(fig1))
    scene["integrator"] = method
    path = os.path.join(work, method + ".json")
    json.dump(scene, open(path, "w"))
    r = run(["simulate", path, "--out", out, "--dt", dt, "--steps", "400", "--every", "2", "--quiet"], code=3)
    check(f"{method} integrator: step " in r.stderr, f"{method}: the message names no method and step: {r.stderr}")
    summary = json.load(open(os.path.join(out, "summary.json")))
    check(summary["finite"] is False and summary["complete"] is True, f"{method}: summary {summary['finite']}")
    frames = sorted(f for f in os.listdir(out) if f.startswith("frame_") and f.endswith(".obj"))
    check(len(frames) == summary["frames"] and len(frames) >= 2, f"{method}: {len(frames)} frames, summary says {summary['frames']}")
    for f in frames:
        lines = open(os.path.join(out, f)).read().splitlines()
        v = [l for l in lines if l.startswith("v ")]
        check(len(v) == 169 and all(len(l.split()) == 4 and all(abs(float(c)) < 1e6 for c in l.split()[1:]) for l in v),
              f"{method}: frame {f} is not whole and finite")

if failures:
    print("\n".join(failures))
    sys.exit(1)
print("sweep: all checks passed")

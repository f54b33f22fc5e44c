#!/usr/bin/python3
"""Files malha wrote and reads back are checked, not trusted.

    read_back.py MALHA SCENES WORK

A short run's summary.json and checkpoint.json and a small sweep's result.json, each edited as
a hostile user would: nested 100,000 levels deep, sizes out of range, wrong types, a solver
name that would forge a row of results.csv. Every edit must end in exit 2 with a message that
names the file and the key, never a crash (a signal), an internal error (exit 1) or exit 0. And
a scene named with "<!--<script>" reaches the viewer's page escaped.
"""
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


def run(args):
    return subprocess.run([malha] + args, capture_output=True, text=True)


def expect_refused(args, needle, what):
    r = run(args)
    if r.returncode != 2 or needle not in r.stderr:
        failures.append(f"{what}: exit {r.returncode}, stderr {r.stderr[-600:]!r} (wanted exit 2 and {needle!r})")


def edited(src, dst, change):
    shutil.copytree(src, dst)
    return change


run_dir = os.path.join(work, "run")
r = run(["simulate", fig1, "--out", run_dir, "--steps", "20", "--every", "10", "--checkpoint-every", "10", "--quiet"])
assert r.returncode == 0, r.stderr
summary = json.load(open(os.path.join(run_dir, "summary.json")))


def with_summary(name, text):
    d = os.path.join(work, name)
    shutil.copytree(run_dir, d)
    with open(os.path.join(d, "summary.json"), "w") as f:
        f.write(text)
    return d


deep = "[" * 100000 + "]" * 100000
expect_refused(["view", with_summary("deep", deep)], "summary.json: JSON nested more than 64 levels deep", "view: deep summary")
for key, value, needle in [("frames", 10 ** 12, "frames: outside 0..100000000"),
                           ("frames", 50, "frame_00049.obj is missing"),
                           ("frames", "3", "frames: expected an integer"),
                           ("dt", "fast", "dt: expected a finite number"),
                           ("frame_formats", {"obj": 1}, "frame_formats: expected an array"),
                           ("output_every", -1, "output_every: outside 1..")]:
    s = dict(summary)
    s[key] = value
    expect_refused(["view", with_summary(f"summary_{key}_{value}".replace(" ", ""), json.dumps(s))], needle, f"view: {key} = {value!r}")
s = dict(summary)
del s["frames"]
expect_refused(["view", with_summary("summary_no_frames", json.dumps(s))], "frames: missing", "view: no frames")

# The checkpoint, nested too deep: the resume refuses it by name.
d = os.path.join(work, "deep_checkpoint")
shutil.copytree(run_dir, d)
with open(os.path.join(d, "checkpoint.json"), "w") as f:
    f.write(deep)
expect_refused(["simulate", "--resume", d, "--steps", "30", "--quiet"], "checkpoint.json: JSON nested more than 64", "resume: deep checkpoint")

# A sweep of two entries without a reference; then each result edited.
sweep = os.path.join(work, "sweep")
r = run(["sweep", fig1, "--out", sweep, "--integrators", "paper", "--dt", "0.03", "0.015", "--duration", "0.24",
         "--no-reference", "--grid", "5"])
assert r.returncode == 0, r.stderr
result = os.path.join(sweep, "runs", "0000", "result.json")
assert os.path.exists(result), os.listdir(sweep)
original = open(result).read()
for name, change, needle in [("negative rows", lambda j: j.update(node_rows=-5, node_cols=-5), "node_rows: outside 2.."),
                             ("forged solver", lambda j: j.update(solver="cholmod_simplicial,\n99,forged"), "solver: not a solver malha has"),
                             ("rows and nodes", lambda j: j.update(nodes=j["nodes"] + 1), "nodes: is not node_rows x node_cols"),
                             ("times", lambda j: j.update(sample_times="soon"), "sample_times: expected an array")]:
    j = json.loads(original)
    change(j)
    with open(result, "w") as f:
        json.dump(j, f)
    expect_refused(["collect", sweep], needle, f"collect: {name}")
with open(result, "w") as f:
    f.write(deep)
expect_refused(["collect", sweep], "result.json: JSON nested more than 64", "collect: deep result")
with open(result, "w") as f:
    f.write(original)
r = run(["collect", sweep])
if r.returncode != 0:
    failures.append(f"collect on the restored result: exit {r.returncode}: {r.stderr[-600:]}")

# A scene whose name holds "<!--<script>": the viewer's page carries it escaped, so the
# page's data script is not read as a comment (the page used to come out blank).
odd = os.path.join(work, "y<!--<script>.json")
shutil.copy(fig1, odd)
odd_run = os.path.join(work, "odd_run")
r = run(["simulate", odd, "--out", odd_run, "--steps", "10", "--quiet"])
if r.returncode != 0:
    failures.append(f"simulate of an oddly named scene: exit {r.returncode}: {r.stderr[-600:]}")
else:
    r = run(["view", odd_run])
    page = open(os.path.join(odd_run, "index.html"), encoding="utf-8").read()
    if r.returncode != 0 or "y\\u003c!--\\u003cscript\\u003e.json" not in page or "y<!--<script>" in page:
        failures.append(f"view of an oddly named scene: exit {r.returncode}, the name not escaped in the page")

if failures:
    print("\n".join(failures))
    sys.exit(1)
print("every edited file refused by name")

#!/usr/bin/python3
"""Progress and the partial summary, on real runs of the program.

    progress.py MALHA SCENES WORK

- with --progress and standard error not a terminal: one plain line per frame, naming it;
- with --quiet (even with --progress): nothing on standard error or output;
- on a terminal, a step that takes long shows its substep and iterations as it goes;
- summary.json read again and again while a run goes on: every read is valid JSON, some say
  "complete": false with steps that never decrease, and the last says "complete": true.
"""
import json
import os
import pty
import signal
import shutil
import subprocess
import sys
import time

malha, scenes, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
fig1 = os.path.join(scenes, "figure1_two_fixed_points.json")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


r = subprocess.run([malha, "simulate", fig1, "--out", os.path.join(work, "p"), "--overwrite", "--steps", "60", "--every", "6",
                    "--progress"], capture_output=True, text=True)
lines = [l for l in r.stderr.splitlines() if l.startswith("frame ")]
check(r.returncode == 0, f"--progress run exited {r.returncode}: {r.stderr}")
check(len(lines) == 10, f"expected 10 progress lines (frames 1..10), got {len(lines)}: {r.stderr!r}")
check(all(f"frame {i + 1}: step {6 * (i + 1)}/60" in l for i, l in enumerate(lines)), f"progress lines: {lines}")

r = subprocess.run([malha, "simulate", fig1, "--out", os.path.join(work, "q"), "--overwrite", "--steps", "60", "--progress",
                    "--quiet"], capture_output=True, text=True)
check(r.returncode == 0 and r.stderr == "" and r.stdout == "", f"--quiet printed: {r.stdout!r} {r.stderr!r}")

def on_terminal(args, seconds):
    """Runs malha ARGS with standard error on a pseudo-terminal, SIGTERM after `seconds`; returns
    the exit status and everything it drew there."""
    main_fd, tty_fd = pty.openpty()
    proc = subprocess.Popen([malha] + args, stdout=subprocess.DEVNULL, stderr=tty_fd)
    os.close(tty_fd)
    time.sleep(seconds)
    proc.send_signal(signal.SIGTERM)
    shown = b""
    while True:  # until the program's end closes the terminal
        try:
            chunk = os.read(main_fd, 65536)
        except OSError:
            break
        if not chunk:
            break
        shown += chunk
    proc.wait()
    os.close(main_fd)
    return proc.returncode, shown.decode(errors="replace")


# On a terminal: a sheet thrown at 2 km/s onto a plate, whose first step takes 80,000 substeps.
thrown = {"surface": {"kind": "plane", "rows": 48, "cols": 48}, "material": {"density": 0.02, "damping": 0.04},
          "dt": 0.1, "steps": 2, "initial": {"velocity": [0, -2000, 0]}, "integrator": "quasi_newton",
          "max_substeps": 1000000, "max_step_iterations": 10000000,
          "obstacles": [{"kind": "plane", "point": [0, -0.05, 0], "normal": [0, 1, 0], "size": 3}]}
path = os.path.join(work, "thrown.json")
json.dump(thrown, open(path, "w"))
code, shown = on_terminal(["simulate", path, "--out", os.path.join(work, "thrown"), "--overwrite", "--progress"], 3)
draws = [d.strip() for d in shown.split("\r") if "substep" in d]
check(code == 143, f"the thrown sheet exited {code}")
check(len(draws) >= 3, f"expected the step's line redrawn as it goes, got {draws}")
check(all(d.startswith("step 1/2") for d in draws), f"in-step lines: {draws}")
works = [int(d.split(" iterations")[0].split()[-1]) for d in draws]
check(works == sorted(works) and works[-1] > works[0], f"iterations do not grow: {works}")

# On a terminal, a run of many short steps, stopped after 2.5 s: the per-step line is redrawn as
# it goes (every 0.2 s), not held back by the in-step line's clock.
code2, shown = on_terminal(["simulate", fig1, "--out", os.path.join(work, "short_steps"), "--overwrite", "--steps", "10000000",
                           "--every", "10000000", "--progress", "--no-fsync"], 2.5)
steps_drawn = {d.split()[1] for d in shown.split("\r") if d.startswith("step ") and "ms/step" in d}
check(code2 == 143, f"the short-step run exited {code2}")
check(len(steps_drawn) >= 5, f"the per-step line was drawn at {len(steps_drawn)} steps only: {sorted(steps_drawn)}")

# A run of a few seconds: the 25 x 36 sphere of Figure 4's kind, frames every 10 steps.
scene = json.load(open(os.path.join(scenes, "figure4_sphere_stays_closed.json")))
scene["steps"], scene["output"] = 3000, {"every": 10}
scene.pop("duration", None)
path = os.path.join(work, "long.json")
json.dump(scene, open(path, "w"))
out = os.path.join(work, "long")
shutil.rmtree(out, ignore_errors=True)  # an earlier run's summary is not this one's
proc = subprocess.Popen([malha, "simulate", path, "--out", out, "--overwrite", "--quiet"])
reads, partial, last_steps, last = 0, 0, -1, None
while True:
    running = proc.poll() is None
    try:
        text = open(os.path.join(out, "summary.json")).read()
    except FileNotFoundError:
        text = None
    if text is not None:
        reads += 1
        try:
            j = json.loads(text)
        except ValueError as e:
            failures.append(f"summary.json read {reads} is not JSON: {e}")
            break
        check(j["steps"] >= last_steps, f"steps went back from {last_steps} to {j['steps']}")
        last_steps = j["steps"]
        partial += j["complete"] is False
        last = j
    if not running:
        break
    time.sleep(0.002)
check(proc.returncode == 0, f"the long run exited {proc.returncode}")
check(partial >= 2, f"only {partial} of {reads} reads saw a partial summary")
check(last is not None and last["complete"] is True and last["steps"] == 3000, "the final summary is not complete")

for f in failures:
    print("FAIL", f)
print(f"progress: {len(failures)} failures ({reads} summary reads, {partial} partial)")
sys.exit(1 if failures else 0)

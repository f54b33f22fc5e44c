#!/usr/bin/env bash
# solver_error.sh [MALHA] [SCENE STEPS ...]: what the implicit integrators' default step
# tolerance (1e-7) leaves against what the time step leaves, per integrator and scheme, at a
# run's last frame: the solver's error is the default's distance from a 1e-12 run at the same
# dt, the time discretisation's the 1e-12 run's distance from one at dt/4 (largest node
# distance, and RMS). Default scenes: Figure 5 for 1 s (contact, friction) and Figure 1 for 6 s.
set -euo pipefail
malha=${1:-build/malha}
shift || true
[ $# -gt 0 ] || set -- data/scenes/figure5_plane_onto_sphere.json 200 data/scenes/figure1_two_fixed_points.json 1200
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
# The largest and RMS node distance between two OBJ frames.
distance() {
  $py - "$1" "$2" <<'PY'
import sys
def v(p): return [tuple(map(float, l.split()[1:4])) for l in open(p) if l.startswith("v ")]
a, b = v(sys.argv[1]), v(sys.argv[2])
d = [sum((x - y) ** 2 for x, y in zip(p, q)) ** 0.5 for p, q in zip(a, b)]
print(f"{max(d):.3g} m (RMS {(sum(x * x for x in d) / len(d)) ** 0.5:.3g} m)")
PY
}
printf '%-28s %-13s %-15s %-34s %s\n' scene integrator scheme "solver error (1e-7 vs 1e-12)" "time error (dt vs dt/4)"
while [ $# -ge 2 ]; do
  scene=$1 steps=$2
  shift 2
  for integrator in implicit quasi_newton; do
    for scheme in backward_euler bdf2; do
      for run in "1e-7 1" "1e-12 1" "1e-12 4"; do
        read -r tol q <<<"$run"
        name=$work/$(basename "$scene" .json)-$integrator-$scheme-$tol-$q
        $py - "$scene" "$integrator" "$scheme" "$tol" "$q" > "$name.json" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
s.update(integrator=sys.argv[2], time_scheme=sys.argv[3], step_tolerance=float(sys.argv[4]), dt=s["dt"] / int(sys.argv[5]))
s.pop("duration", None)
for o in s.get("obstacles", []) + [s["surface"]]:  # mesh paths resolve beside the scene
    for k in ("mesh", "file"):
        if k in o:
            o[k] = os.path.join(os.path.dirname(os.path.abspath(sys.argv[1])), o[k])
print(json.dumps(s))
PY
        "$malha" simulate "$name.json" --out "$name" --steps $((steps * q)) --every $((steps * q)) --quiet --no-fsync
      done
      base=$work/$(basename "$scene" .json)-$integrator-$scheme
      printf '%-28s %-13s %-15s %-34s %s\n' "$(basename "$scene" .json)" $integrator $scheme \
        "$(distance "$base-1e-7-1/frame_00001.obj" "$base-1e-12-1/frame_00001.obj")" \
        "$(distance "$base-1e-12-1/frame_00001.obj" "$base-1e-12-4/frame_00001.obj")"
    done
  done
done

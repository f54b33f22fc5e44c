#!/usr/bin/env python3
# Writes self_cylinder_twists.json: a cylinder whose end rings turn in opposite directions
# (three quarters of a turn each) while they come 30 cm closer, until it twists and buckles
# against itself. Fixed points follow keyframed offsets, so the rings' rotation is given as
# 30 keyframes a node (chords of 9 degrees: 0.46 mm inside the circle at their middles).
#   python3 data/scenes/self_cylinder_twists.py > data/scenes/self_cylinder_twists.json
import json, math
rows, cols, r, H = 24, 24, 0.15, 0.8
T, turns, keys = 3.0, 0.75, 30   # each end turns by `turns` of a revolution, the other way
fixed = []
for m, sign in ((0, -1), (rows - 1, 1)):
    y0 = -H / 2 + H * m / (rows - 1)
    for n in range(cols):
        a0 = 2 * math.pi * n / cols
        path = []
        for k in range(keys + 1):
            t = T * k / keys
            a = a0 + sign * 2 * math.pi * turns * t / T
            dy = -sign * 0.15 * t / T  # the ends come 30 cm closer
            path.append([round(t, 6), round(r * math.cos(a) - r * math.cos(a0), 9), round(dy, 9),
                         round(r * math.sin(a) - r * math.sin(a0), 9)])
        fixed.append({"node": [m, n], "path": path})
s = {"surface": {"kind": "cylinder", "rows": rows, "cols": cols, "radius": r, "height": H},
     "material": {"metric": "physical", "eta": 2, "xi": 0.001, "density": 0.1, "damping": 0.2},
     "gravity": [0, 0, 0], "integrator": "quasi_newton", "dt": 0.004, "duration": T + 0.5,
     "fixed": fixed, "self_collision": {"thickness": 0.01, "friction": 0.3}, "output": {"every": 25}}
# One top-level key a line, one fixed point a line, as in the other scenes.
lines = []
for key, value in s.items():
    text = json.dumps(value)
    if key == "fixed":
        text = "[\n    " + ",\n    ".join(json.dumps(f) for f in value) + "\n  ]"
    lines.append('  "%s": %s' % (key, text))
print("{\n" + ",\n".join(lines) + "\n}")

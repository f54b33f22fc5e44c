"""A sweep of the stretch stiffness eta from Python: the same sheet hung from two corners for
each eta, its lowest point over time, one chart. Usage (the README's chart):
    PYTHONPATH=build/python /usr/bin/python3 apps/examples/eta_sweep.py data/charts/python_eta_sweep.png
Prints the final sag per eta and exits 1 if a stiffer sheet does not sag less."""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

import malha

etas = [0.1, 0.3, 1.0, 3.0]
fig, ax = plt.subplots(figsize=(6, 4))
final = []
for eta in etas:
    scene = {"surface": {"kind": "plane", "rows": 13, "cols": 13},
             "material": {"eta": eta, "density": 0.02, "damping": 0.04},
             "fixed": [{"node": [12, 0]}, {"node": [12, 12]}],
             "integrator": "implicit", "dt": 0.005}
    sim = malha.Simulation(malha.Problem(scene))
    t, low = [0.0], [sim.positions[:, 1].min()]

    def record(s):  # after every step; returning False would stop the run
        t.append(s.t)
        low.append(s.positions[:, 1].min())

    sim.run(400, callback=record)
    ax.plot(t, low, label=f"η = {eta:g} N/m")
    final.append(low[-1])
    print(f"eta {eta:g}: lowest point {low[-1]:.4f} m after {t[-1]:g} s")
ax.set_xlabel("t (s)")
ax.set_ylabel("lowest point y (m)")
ax.set_title("A 1 m sheet hung from two corners")
ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "eta_sweep.png", dpi=100)
sys.exit(0 if all(a < b for a, b in zip(final, final[1:])) else 1)

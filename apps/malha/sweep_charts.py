# Charts of a sweep (malha collect DIR): drawn from DIR/results.csv only, with matplotlib.
#   error_vs_wall  RMS error against wall time, one line per method, the Pareto front marked
#   error_vs_dt    RMS error against dt with each method's fitted order
#   stability      eta against the dimensionless dt / (h sqrt(mu / eta)): finite and bounded
#                  runs as dots, failed runs as crosses, one panel per method
# Each as PNG and SVG in DIR/charts/, with plotted.json (the points as drawn, read back from
# the figures) and report.txt (orders, the Pareto front, cost ratios at equal error, the runs
# that diverged and where). Each method has its own colour, marker and line style (lines that
# coincide stay apart); legends sit outside the axes; a run that diverged has no error, and is
# drawn as its method's marker, hollow, on the top edge at its wall time or dt.
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

sweep_dir = sys.argv[1]
title = sys.argv[2] if len(sys.argv) > 2 else os.path.basename(os.path.abspath(sweep_dir))
out = os.path.join(sweep_dir, "charts")
os.makedirs(out, exist_ok=True)
with open(os.path.join(sweep_dir, "results.csv"), newline="") as f:
    rows = [r for r in csv.DictReader(f)]
runs = [r for r in rows if r["role"] == "run" and r["wall_seconds"] != ""]
methods = sorted({r["method"] for r in runs}, key=lambda m: [r["method"] for r in runs].index(m))
colours = {m: plt.cm.tab10(i % 10) for i, m in enumerate(methods)}
MARKERS = "os^Dv<>PX*"
STYLES = ["-", "--", "-.", ":"]
styles = {m: dict(color=colours[m], marker=MARKERS[i % len(MARKERS)], linestyle=STYLES[i % len(STYLES)])
          for i, m in enumerate(methods)}
uncertainty = [float(r["reference_uncertainty"]) for r in rows if r["reference_uncertainty"] != ""]
uncertainty = max(uncertainty) if uncertainty else None


def ok(r):
    return r["finite"] == "true" and r["bounded"] == "true" and r["error_rms"] != ""


def save(fig, name):
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, name + "." + ext), dpi=110, bbox_inches="tight")
    plt.close(fig)


def legend_outside(ax):
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)


def diverged_on_edge(ax, key, plotted_key):
    """Each diverged run as its method's hollow marker on the top edge, at x = its `key`."""
    for m in methods:
        xs = [float(r[key]) for r in diverged if r["method"] == m and r[key] != ""]
        if not xs:
            continue
        (line,) = ax.plot(xs, [1.0] * len(xs), styles[m]["marker"], markersize=9, markerfacecolor="none",
                          markeredgecolor=colours[m], clip_on=False, transform=ax.get_xaxis_transform(),
                          label=m + " diverged (top edge)")
        plotted[plotted_key].setdefault("diverged", {})[m] = [p[0] for p in points(line)]


def points(line):
    return [[float(x), float(y)] for x, y in line.get_xydata()]


plotted = {"error_vs_wall": {}, "error_vs_dt": {}, "stability": {}, "orders": {}}
report = []
diverged = [r for r in runs if not (r["finite"] == "true" and r["bounded"] == "true")]

# --- error against wall time, with the Pareto front ---------------------------------------
good = [r for r in runs if ok(r) and float(r["error_rms"]) > 0]
if good:
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for m in methods:
        pts = sorted((float(r["wall_seconds"]), float(r["error_rms"])) for r in good if r["method"] == m)
        if not pts:
            continue
        (line,) = ax.loglog([p[0] for p in pts], [p[1] for p in pts], label=m, **styles[m])
        plotted["error_vs_wall"][m] = points(line)
    front, best = [], math.inf
    for r in sorted(good, key=lambda r: (float(r["wall_seconds"]), float(r["error_rms"]))):
        e = float(r["error_rms"])
        if e < best:
            best = e
            front.append(r)
    (line,) = ax.loglog([float(r["wall_seconds"]) for r in front], [float(r["error_rms"]) for r in front], "s",
                        markersize=11, markerfacecolor="none", markeredgecolor="black", label="Pareto front")
    ax.step([float(r["wall_seconds"]) for r in front], [float(r["error_rms"]) for r in front], where="post",
            color="black", linewidth=0.8, linestyle="--")
    plotted["error_vs_wall"]["pareto"] = points(line)
    if uncertainty:
        ax.axhline(uncertainty, color="grey", linestyle=":", linewidth=1, label="reference uncertainty")
    diverged_on_edge(ax, "wall_seconds", "error_vs_wall")
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("RMS node error against the reference (m)")
    ax.set_title(title + ": error against cost")
    ax.grid(True, which="both", alpha=0.3)
    legend_outside(ax)
    save(fig, "error_vs_wall")
    report.append("Pareto front (cheapest first):")
    for r in front:
        report.append("  %-18s dt %-9s %8.3g s  error %.3g m" % (r["method"], r["dt"], float(r["wall_seconds"]),
                                                                  float(r["error_rms"])))

# --- error against dt, with each method's order -------------------------------------------
if good:
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for m in methods:
        pts = sorted((float(r["dt"]), float(r["error_rms"])) for r in good if r["method"] == m)
        if not pts:
            continue
        # The order is fitted where the error is well above the reference's own.
        fit = [p for p in pts if uncertainty is None or p[1] > 3 * uncertainty]
        label = m
        if len({p[0] for p in fit}) >= 2:
            xs = [math.log(p[0]) for p in fit]
            ys = [math.log(p[1]) for p in fit]
            n = len(xs)
            mx, my = sum(xs) / n, sum(ys) / n
            order = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
            plotted["orders"][m] = order
            label = "%s (order %.2f)" % (m, order)
        (line,) = ax.loglog([p[0] for p in pts], [p[1] for p in pts], label=label, **styles[m])
        plotted["error_vs_dt"][m] = points(line)
    if uncertainty:
        ax.axhline(uncertainty, color="grey", linestyle=":", linewidth=1, label="reference uncertainty")
    diverged_on_edge(ax, "dt", "error_vs_dt")
    ax.set_xlabel("dt (s)")
    ax.set_ylabel("RMS node error against the reference (m)")
    ax.set_title(title + ": error against time step")
    ax.grid(True, which="both", alpha=0.3)
    legend_outside(ax)
    save(fig, "error_vs_dt")
    report.append("Measured orders in dt:")
    for m, p in plotted["orders"].items():
        report.append("  %-18s %.2f" % (m, p))

# --- cost at equal error --------------------------------------------------------------------
def wall_at(m, e):
    """Wall time method m needs for error e, interpolated in log-log along its runs."""
    pts = sorted(((float(r["error_rms"]), float(r["wall_seconds"])) for r in good if r["method"] == m), reverse=True)
    for (e0, w0), (e1, w1) in zip(pts, pts[1:]):
        if e1 <= e <= e0 and e0 > e1:
            f = (math.log(e) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(w0) + f * (math.log(w1) - math.log(w0)))
    return None


if good:
    # The error level most methods reach (the smaller on a tie), so the ratios compare many.
    best_level, best_costs = None, {}
    for e in sorted({float(r["error_rms"]) for r in good}):
        costs = {m: wall_at(m, e) for m in methods}
        costs = {m: w for m, w in costs.items() if w}
        if len(costs) > len(best_costs):
            best_level, best_costs = e, costs
    if len(best_costs) >= 2:
        cheapest = min(best_costs.values())
        report.append("Wall time at equal error %.3g m (interpolated; relative to the cheapest):" % best_level)
        for m, w in sorted(best_costs.items(), key=lambda x: x[1]):
            report.append("  %-18s %8.3g s  x%.2f" % (m, w, w / cheapest))
    plotted["equal_error"] = {"error": best_level, "wall": best_costs}

# --- stability map ----------------------------------------------------------------------------
stab = [r for r in runs if r["dimensionless_dt"] != ""]
if stab and len({r["dimensionless_dt"] for r in stab}) >= 2:
    cols = min(3, len(methods))
    nrows = (len(methods) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.4 * nrows), squeeze=False, sharex=True, sharey=True)
    report.append("Stability (largest stable and smallest failed dimensionless dt):")
    for i, m in enumerate(methods):
        ax = axes[i // cols][i % cols]
        mine = [r for r in stab if r["method"] == m]
        s = [(float(r["dimensionless_dt"]), float(r["eta"])) for r in mine if r["finite"] == "true" and r["bounded"] == "true"]
        f = [(float(r["dimensionless_dt"]), float(r["eta"])) for r in mine if not (r["finite"] == "true" and r["bounded"] == "true")]
        (ls,) = ax.loglog([p[0] for p in s], [p[1] for p in s], "o", color="tab:green", linestyle="none", label="finite, bounded")
        (lf,) = ax.loglog([p[0] for p in f], [p[1] for p in f], "x", color="tab:red", linestyle="none", markersize=8,
                          label="diverged")
        plotted["stability"][m] = {"stable": points(ls), "failed": points(lf)}
        ax.set_title(m, fontsize=10)
        # Ticks at the swept values: a range inside one decade has no labelled major tick.
        swept = sorted({float(r["dimensionless_dt"]) for r in stab})
        ax.set_xticks(swept)
        ax.set_xticklabels(["%.2g" % x for x in swept])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
        if i % cols == 0:
            ax.set_ylabel("eta (N/m)")
        if i // cols == nrows - 1:
            ax.set_xlabel("dt / (h sqrt(mu/eta))")
        for eta in sorted({p[1] for p in s + f}):
            se = [p[0] for p in s if p[1] == eta]
            fe = [p[0] for p in f if p[1] == eta]
            report.append("  %-18s eta %-8.3g stable up to %s, failed from %s" % (
                m, eta, "%.3g" % max(se) if se else "-", "%.3g" % min(fe) if fe else "-"))
    for j in range(len(methods), nrows * cols):
        axes[j // cols][j % cols].set_visible(False)
        above = axes[j // cols - 1][j % cols]  # the panel above a hidden one gets the x axis
        above.tick_params(labelbottom=True)
        above.set_xlabel("dt / (h sqrt(mu/eta))")
    axes[0][0].legend(fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.12), ncol=2, borderaxespad=0.0)
    fig.suptitle(title + ": where each method stays finite and bounded")
    save(fig, "stability")

if diverged:
    report.append("Diverged (no error; drawn on the charts' top edge):")
    for r in diverged:
        report.append("  %-18s dt %-9s failed at step %s: %s" % (r["method"], r["dt"], r["failed_step"] or "?", r["message"]))

with open(os.path.join(out, "plotted.json"), "w") as f:
    json.dump(plotted, f, indent=1)
with open(os.path.join(out, "report.txt"), "w") as f:
    f.write("\n".join(report) + "\n")
print("\n".join(report))

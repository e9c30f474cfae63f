#!/usr/bin/python3
"""How training cost grows with the map (bench/run_scale_bench.sh, docs/bench_scale.md): reads the results.csv of
the bench/scale.yaml sweep and writes a table (mean, 95 % interval and spread over seeds per map) and a log-log
PNG of episodes, env steps and wall time to 100 % optimal paths against |S|, with the fitted exponents and the
paper's own training budgets (2200 / 12 000 / 56 000 episodes for 15 / 53 / 108 states, Table 4).

usage: scale_report.py --results DIR/results.csv --out docs/bench_scale.md --png docs/results/scale.png
Nothing here is a test: it asserts no timing.
"""
import argparse
import csv
import math
import os
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from lifelong_nav.sweeps.outputs import write_atomic  # noqa: E402
from lifelong_nav.transfer_metrics import mean_ci  # noqa: E402
import machine  # noqa: E402  (bench/machine.py)

PAPER = [(15, 2200), (53, 12000), (108, 56000)]  # |S|, training episodes (Table 4)
METRICS = [("episodes", "episodes"), ("env_steps", "env steps"), ("wall_s", "wall s")]


def solved(row):
    return float(row["optimal_path_rate"]) >= 1.0 and float(row["test_success_rate"]) >= 1.0


def fit(points):
    """Least-squares slope and intercept of log y against log x."""
    xs = [math.log(x) for x, _ in points]
    ys = [math.log(y) for _, y in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return slope, my - slope * mx


def load(path):
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if r.get("status") == "ok"]
    maps = {}
    for r in rows:
        maps.setdefault((int(r["states"]), r["map"], r["stage"]), []).append(r)
    return [(s, m, st, sorted(rs, key=lambda r: int(r["seed"]))) for (s, m, st), rs in sorted(maps.items())]


def fmt(v):
    return "%.0f" % v if abs(v) >= 100 else "%.1f" % v


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--png", required=True)
    a = ap.parse_args()
    groups = load(a.results)
    lines = ["# How training cost grows with the map", "",
             "Written by `bench/scale_report.py` (`bench/run_scale_bench.sh`, part of `make bench`) on %s UTC; %s, "
             "%d logical CPUs; the sweep `bench/scale.yaml` on one worker, so each run had one core and no other run "
             "beside it. Load average at the end %.2f. A run counts at the first evaluation with 100 %% test success "
             "and 100 %% optimal paths (the profile stops there); a seed that did not get there by its episode cap is "
             "listed as not reached and left out of the means and the fits." % (
                 time.strftime("%Y-%m-%d %H:%M", time.gmtime()), machine.cpu_name(), os.cpu_count(),
                 os.getloadavg()[0]), "",
             "| map | \\|S\\| | profile | seeds reached | episodes | env steps | wall s | not reached (seed: optimal at the cap) |",
             "|---|---|---|---|---|---|---|---|"]
    means = {m: [] for m, _ in METRICS}
    per_seed = {m: [] for m, _ in METRICS}
    for states, name, stage, rows in groups:
        ok = [r for r in rows if solved(r)]
        cells = []
        for m, _ in METRICS:
            vals = [float(r[m]) for r in ok]
            if vals:
                ci = mean_ci(vals)
                mean, lo, hi = ci["mean"], ci["lo"], ci["hi"]
                cells.append("%s [%s, %s] (%s–%s)" % (fmt(mean), fmt(lo), fmt(hi), fmt(min(vals)), fmt(max(vals))))
                means[m].append((states, mean))
                per_seed[m] += [(states, v) for v in vals]
            else:
                cells.append("—")
        missed = ", ".join("%s: %.1f %% after %s episodes, %.0f s" % (
            r["seed"], 100 * float(r["optimal_path_rate"]), r["episodes"], float(r["wall_s"]))
            for r in rows if not solved(r)) or "—"
        lines.append("| %s | %d | %s | %d of %d | %s | %s |" % (name, states, stage, len(ok), len(rows),
                                                               " | ".join(cells), missed))
    lines += ["", "Cells: mean [95 % Student-t interval] (min–max) over the seeds that reached 100 % optimal. "
              "Profile `fast` is the shipped profile; on maps of 200 states or more it turns on its large-map options "
              "(docs/dqn.md, \"Scale\"). The paper's points are its training budgets, not episodes to convergence.",
              ""]
    fits = {}
    for m, label in METRICS:
        pts = means[m]
        if len(pts) >= 2:
            fits[m] = fit(pts)
            lines.append("- %s: fitted exponent %.2f over |S| = %s." % (
                label, fits[m][0], ", ".join(str(s) for s, _ in pts)))
    big = dict(means["wall_s"])
    if 108 in big and 1097 in big:
        e = math.log(big[1097] / big[108]) / math.log(1097 / 108)
        lines.append("- Wall time from 108 to 1097 states grows as |S|^%.2f (target: no faster than |S|^2: %s)." % (
            e, "met" if e <= 2.0 else "NOT met"))
    else:
        ran = {st for st, _, _, _ in groups}
        why = ("the 1097-state maze was not solved on any seed" if 1097 in ran else
               "the sweep ran without the %s-state map" % ("1097" if 108 in ran else "108- or 1097"))
        lines.append("- Wall time from 108 to 1097 states: not measured (%s), so the |S|^2 target is not shown." % why)
    lines += ["", "![cost against |S|](results/%s)" % os.path.basename(a.png), ""]
    plot(a.png, per_seed, means, fits)
    write_atomic(a.out, "\n".join(lines) + "\n")


def plot(path, per_seed, means, fits):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for ax, (m, label) in zip(axes, METRICS):
        if per_seed[m]:
            ax.scatter(*zip(*per_seed[m]), s=14, color="tab:blue", alpha=0.5, label="a seed")
            ax.plot(*zip(*means[m]), "o-", color="tab:blue", label="mean over seeds")
        if m in fits:
            k, c = fits[m]
            xs = [min(s for s, _ in means[m]), max(s for s, _ in means[m])]
            ax.plot(xs, [math.exp(c) * x ** k for x in xs], "--", color="tab:gray",
                    label="fit: |S|^%.2f" % k)
        if m == "episodes":
            ax.plot(*zip(*PAPER), "s", color="tab:red", label="paper's training budget")
        ax.set_xscale("log")
        ax.set_yscale("log")
        sizes = sorted({x for x, _ in per_seed[m]} | ({x for x, _ in PAPER} if m == "episodes" else set()))
        ax.set_xticks(sizes)
        ax.set_xticklabels([str(x) for x in sizes], rotation=45, fontsize=8)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("|S| (states)")
        ax.set_ylabel(label + " to 100 % optimal")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("How training cost grows with the map (bench/scale.yaml, one core per run)")
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, path)


if __name__ == "__main__":
    main()

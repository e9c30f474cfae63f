#!/usr/bin/python3
"""Tables (Markdown) and figures (PNG) of the DQN reproduction from the runs of the sweep tools/reproduce/dqn.yaml.

Reads RUNS/<name>.json (the train tool's last stdout line), RUNS/<name>.csv (per-episode log) and
RUNS/<name>_eval.csv (periodic test evaluation), RUNS being the sweep's DIR/runs (docs/sweeps.md); writes
OUT/results.md, OUT/*.png and OUT/summary.csv.
"""
import argparse
import csv
import glob
import io
import json
import os
import re
import sys
from collections import defaultdict, deque

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "src"))
from lifelong_nav.sweeps.outputs import write_atomic  # noqa: E402
from lifelong_nav.transfer_metrics import save_figure  # noqa: E402

PAPER_TEST = {"house": 1.0, "hospital": 0.984, "maze": 0.983}
PAPER_EPISODES = {"house": 2200, "hospital": 12000, "maze": 56000}
PAPER_DECAY = {"house": 0.999, "hospital": 0.9998, "maze": 0.999956}
PAPER_T1 = {("D1", 32, "1-0.1"): 0.816, ("D1", 32, "0.1-0.001"): 0.484, ("D8", 32, "1-0.1"): 0.756,
            ("D8", 32, "0.1-0.001"): 0.43, ("D1", 16, "1-0.1"): 0.655, ("D1", 16, "0.1-0.001"): 0.478,
            ("D8", 16, "1-0.1"): 0.361, ("D8", 16, "0.1-0.001"): 0.31}
PAPER_T3 = {24: 0.533, 48: 0.552, 96: 0.514}


def load_runs(runs):
    out = {}
    for path in glob.glob(os.path.join(runs, "*.json")):
        name = os.path.basename(path)[:-5]
        try:
            with open(path) as f:
                out[name] = json.loads(f.read().strip().splitlines()[-1])
        except (ValueError, IndexError):
            pass
    return out


def load_log(runs, name):
    path = os.path.join(runs, name + ".csv")
    if not os.path.exists(path):
        return None
    ep, eps, rew, suc, steps = [], [], [], [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            ep.append(int(row["episode"]))
            eps.append(float(row["epsilon"]))
            rew.append(float(row["reward"]))
            suc.append(int(row["success"]))
            steps.append(int(row["steps"]))
    return {"episode": np.array(ep), "epsilon": np.array(eps), "reward": np.array(rew),
            "success": np.array(suc, dtype=float), "steps": np.array(steps)}


def load_eval(runs, name):
    path = os.path.join(runs, name + "_eval.csv")
    if not os.path.exists(path):
        return None
    rows = list(csv.DictReader(open(path)))
    if not rows:
        return None
    return (np.array([int(r["episode"]) for r in rows]), np.array([float(r["test_success_rate"]) for r in rows]),
            np.array([float(r["optimal_path_rate"]) for r in rows]))


def moving(x, w=100):
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty(len(x))
    for i in range(len(x)):
        lo = max(0, i + 1 - w)
        out[i] = (c[i + 1] - c[lo]) / (i + 1 - lo)
    return out


def stats(values):
    v = [x for x in values if x is not None]
    if not v:
        return "n/a"
    m = float(np.mean(v))
    if len(v) == 1:
        return "%.1f %%" % (100 * m)
    return "%.1f %% ± %.1f (min %.1f, n=%d)" % (100 * m, 100 * float(np.std(v, ddof=1)), 100 * min(v), len(v))


def mean_sd(values, fmt="%.1f"):
    v = [x for x in values if x is not None]
    if not v:
        return "n/a"
    if len(v) == 1:
        return fmt % v[0]
    return (fmt + " ± " + fmt) % (float(np.mean(v)), float(np.std(v, ddof=1)))


def critical_path(map_file):
    """Longest shortest path (edges) over the test pairs, from the map's parent links."""
    doc = yaml.safe_load(open(map_file))
    nodes = doc["nodes"]
    names = [n["name"] for n in nodes]
    adj = defaultdict(list)
    for n in nodes:
        if "parent" in n:
            adj[n["name"]].append(n["parent"])
            adj[n["parent"]].append(n["name"])
    home = [n["name"] for n in nodes if n["kind"] == "home"][0]
    goals = [n["name"] for n in nodes if n["kind"] == "destination"]
    best = 0
    for s in [home] + goals:
        dist = {s: 0}
        q = deque([s])
        while q:
            u = q.popleft()
            for v in adj[u]:
                if v not in dist:
                    dist[v] = dist[u] + 1
                    q.append(v)
        best = max(best, max(dist[g] for g in goals if g != s))
    return best, len(names)


def seeds_of(runs, prefix):
    return sorted((n for n in runs if re.fullmatch(re.escape(prefix) + r"_s\d+", n)),
                  key=lambda n: int(n.rsplit("_s", 1)[1]))


def band(ax, curves, label, color=None, w=100):
    """Mean and min-max band of moving averages over seeds (curves: list of (x, y))."""
    if not curves:
        return
    n = min(len(c[1]) for c in curves)
    x = curves[0][0][:n]
    ys = np.array([moving(c[1][:n], w) for c in curves])
    m = ys.mean(axis=0)
    line, = ax.plot(x, m, label="%s (mean of %d seeds)" % (label, len(curves)), color=color, lw=1.2)
    if len(curves) > 1:
        ax.fill_between(x, ys.min(axis=0), ys.max(axis=0), color=line.get_color(), alpha=0.2, lw=0)


def finish_success_figure(fig, ax, title, path):
    """Labels of the training-success curve figures (Figs. 6, 9); saved atomically, then closed."""
    ax.set_xlabel("episode")
    ax.set_ylabel("training success rate (100-episode window)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def reward_figure(runs_dir, runs, mapname, map_file, last, fig_name, title, out):
    names = seeds_of(runs, "paper_" + mapname)
    logs = [load_log(runs_dir, n) for n in names]
    logs = [l for l in logs if l is not None]
    if not logs:
        return None
    d, _ = critical_path(map_file)
    threshold = 100 - (d + 1)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.2))
    for ax, lo in ((axes[0], 0), (axes[1], max(0, len(logs[0]["reward"]) - last))):
        l0 = logs[0]
        ax.plot(l0["episode"][lo:], l0["reward"][lo:], ".", ms=1.5 if lo == 0 else 3, alpha=0.35, color="tab:blue",
                label="episodic reward, seed 0")
        band(ax, [(l["episode"][lo:], l["reward"][lo:]) for l in logs], "100-episode mean", color="tab:orange")
        ax.axhline(0, color="k", lw=1, label="zero reward")
        ax.axhline(threshold, color="tab:red", lw=1, ls="--",
                   label="threshold %d = 100 - %d nodes (critical path)" % (threshold, d + 1))
        ax.set_xlabel("episode")
        ax.set_ylabel("episodic reward")
        ax.set_ylim(-260, 110)
        ax.grid(alpha=0.3)
    axes[0].set_title("%s: all %d episodes" % (title, len(logs[0]["reward"])))
    axes[1].set_title("%s: last %d episodes" % (title, last))
    axes[1].legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, fig_name))
    plt.close(fig)
    return threshold


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", required=True)
    ap.add_argument("--maps", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    runs = load_runs(a.runs)
    os.makedirs(a.out, exist_ok=True)
    md = ["# DQN reproduction results", "",
          "Generated by `tools/reproduce/report.py` from the runs of the sweep `tools/reproduce/dqn.yaml` "
          "(`make reproduce`). Discussion: [README.md](README.md). Percentages are mean ± sample standard "
          "deviation over seeds, with the worst seed.", ""]
    summary = []  # (run, its JSON) of the paper and fast profiles, for summary.csv
    md += table4(runs, summary)
    md += safe_exploration_section(runs)
    md += fast_section(runs, summary)
    md += table1(runs)
    md += table3(runs, a.runs, a.out)
    md += ["## Figures", ""]
    md += reward_figures(runs, a.runs, a.maps, a.out)
    md += fig9(runs, a.runs, a.out)
    md += test_curves_figure(runs, a.runs, a.out)
    md += ablation_section(runs)
    write_atomic(os.path.join(a.out, "results.md"), "\n".join(md) + "\n")
    write_summary(os.path.join(a.out, "summary.csv"), summary)


def table4(runs, summary):
    """Table 4 (the paper profile on the three maps) and its per-seed rows; the runs go to `summary`."""
    md = ["## Table 4 — per-map parameters and testing success (profile `paper`)", "",
          "| map | n = \\|S\\|+\\|G\\| | hidden | batch | ε range | ε decay (eq. 5) | paper decay | episodes | "
          "testing success (ours) | optimal paths (ours) | paper testing success | wall s / run | env steps/s |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in ("house", "hospital", "maze"):
        names = seeds_of(runs, "paper_" + m)
        if not names:
            continue
        r0 = runs[names[0]]
        ts = [runs[n]["test_success_rate"] for n in names]
        op = [runs[n]["optimal_path_rate"] for n in names]
        wall = [runs[n]["wall_s"] for n in names]
        sps = [runs[n]["env_steps_per_s"] for n in names]
        md.append("| %s | %d | %d | %d | 1–0.1 | %.6f | %s | %d | %s | %s | %.1f %% | %s | %s |" % (
            m, r0["states"] + r0["goals"], r0["hidden"], r0["batch_size"], r0["epsilon_decay"], PAPER_DECAY[m],
            r0["episodes"], stats(ts), stats(op), 100 * PAPER_TEST[m], mean_sd(wall), mean_sd(sps, "%.0f")))
        for n in names:
            summary.append((n, runs[n]))
    md += ["", "Per seed:", "", "| run | testing success | optimal | updates | wall s |", "|---|---|---|---|---|"]
    for m in ("house", "hospital", "maze"):
        for n in seeds_of(runs, "paper_" + m):
            r = runs[n]
            md.append("| %s | %.2f %% | %.2f %% | %d | %.1f |" % (n, 100 * r["test_success_rate"],
                                                                   100 * r["optimal_path_rate"], r["updates"],
                                                                   r["wall_s"]))
    md.append("")
    return md


def safe_exploration_section(runs):
    """The paper profile plus one exploration change (ours), against the paper profile on the same seeds."""
    safe_maps = [m for m in ("house", "hospital", "maze") if seeds_of(runs, "safe_paper_" + m)]
    if not safe_maps:
        return []
    md = ["## The paper profile with safe exploration (ours, `--explore-safe 1`)", "",
          "Everything as in Table 4 except that an ε-random action skips the moves this run has already seen "
          "end in U. Same seeds as the paper-profile runs above.", "",
          "| map | seeds | at 100 % | ≥ paper's figure | testing success (mean ± sd, min) | paper profile, same seeds: "
          "at 100 % / ≥ paper | wall s / run |", "|---|---|---|---|---|---|---|"]
    for m in safe_maps:
        names = seeds_of(runs, "safe_paper_" + m)
        seeds = [n.rsplit("_s", 1)[1] for n in names]
        base = [runs[b] for b in ("paper_%s_s%s" % (m, k) for k in seeds) if b in runs]
        ts = [runs[n]["test_success_rate"] for n in names]
        full = sum(1 for x in ts if x >= 1.0)
        ge = sum(1 for x in ts if x >= PAPER_TEST[m] - 1e-9)
        bfull = sum(1 for r in base if r["test_success_rate"] >= 1.0)
        bge = sum(1 for r in base if r["test_success_rate"] >= PAPER_TEST[m] - 1e-9)
        md.append("| %s | %s–%s | %d / %d | %d / %d | %s | %d / %d of %d | %s |" % (
            m, seeds[0], seeds[-1], full, len(ts), ge, len(ts), stats(ts), bfull, bge, len(base),
            mean_sd([runs[n]["wall_s"] for n in names])))
    md.append("")
    return md


def fast_section(runs, summary):
    """Our fast profile to 100 % optimal paths; the runs go to `summary`."""
    md = ["## Profile `fast` (ours) — to 100 % testing success and 100 % optimal paths", "",
          "| map | seeds at 100 % optimal | episodes (mean ± sd) | paper episodes | updates | wall s (mean ± sd, max) |",
          "|---|---|---|---|---|---|"]
    for m in ("house", "hospital", "maze"):
        names = seeds_of(runs, "fast_" + m)
        if not names:
            continue
        ok = sum(1 for n in names if runs[n]["optimal_path_rate"] == 1.0)
        wall = [runs[n]["wall_s"] for n in names]
        md.append("| %s | %d / %d | %s | %d | %s | %s (max %.1f) |" % (
            m, ok, len(names), mean_sd([runs[n]["episodes"] for n in names], "%.0f"), PAPER_EPISODES[m],
            mean_sd([runs[n]["updates"] for n in names], "%.0f"), mean_sd(wall), max(wall)))
        for n in names:
            summary.append((n, runs[n]))
    md.append("")
    return md


def table1(runs):
    """Table 1: ε range × batch size, single-goal networks on the house."""
    md = ["## Table 1 — ε range × batch size, single-goal network (n = |S|), house, 500 episodes", "",
          "Training success rate = successful / all 500 training episodes.", "",
          "| batch | goal | ε 1–0.1 (ours) | paper | ε 0.1–0.001 (ours) | paper |", "|---|---|---|---|---|---|"]
    for b in (32, 16):
        for g in ("D1", "D8"):
            cells = []
            for tag, rng in (("e1", "1-0.1"), ("e01", "0.1-0.001")):
                names = seeds_of(runs, "t1_%s_b%d_%s" % (g, b, tag))
                vals = [runs[n]["training_success_rate"] for n in names]
                cells += [stats(vals), "%.1f %%" % (100 * PAPER_T1[(g, b, rng)])]
            md.append("| %d | %s | %s | %s | %s | %s |" % (b, g, *cells))
    md.append("")
    return md


def table3(runs, runs_dir, out):
    """Table 3 (hidden layer sizes on the house) and its training-success figure, Fig. 6."""
    md = ["## Table 3 — hidden layer size, house, 2500 episodes", "",
          "| case | hidden | training success over 2500 episodes (ours) | paper | testing success at 2500 (ours) |",
          "|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(8, 4.2))
    for case, h in ((1, 24), (2, 48), (3, 96)):
        names = seeds_of(runs, "t3_h%d" % h)
        if not names:
            continue
        md.append("| case-%d | 2 × %d | %s | %.1f %% | %s |" % (
            case, h, stats([runs[n]["training_success_rate"] for n in names]), 100 * PAPER_T3[h],
            stats([runs[n]["test_success_rate"] for n in names])))
        logs = [load_log(runs_dir, n) for n in names]
        band(ax, [(l["episode"], l["success"]) for l in logs if l is not None], "case-%d, 2×%d" % (case, h))
    finish_success_figure(fig, ax, "Fig. 6 analogue: DQN hidden sizes, house", os.path.join(out, "fig6_hidden_sizes.png"))
    md += ["", "The paper's case-3 hidden size is unreadable in our copy of Table 3; we use 96 (4 n).", ""]
    return md


def reward_figures(runs, runs_dir, maps, out):
    """Figs. 7, 8 and 12: the episodic reward of the paper profile on each map (a line per figure written)."""
    md = []
    for m, last, fname, title in (("house", 500, "fig7_house_reward.png", "House"),
                                  ("hospital", 2000, "fig8_hospital_reward.png", "Hospital"),
                                  ("maze", 1200, "fig12_maze_reward.png", "Maze")):
        th = reward_figure(runs_dir, runs, m, os.path.join(maps, m + ".yaml"), last, fname, title, out)
        if th is not None:
            md.append("- `%s`: episodic reward, zero and threshold (%d) lines, all and last %d episodes." % (
                fname, th, last))
    return md


def fig9(runs, runs_dir, out):
    """Fig. 9: hospital training success for three ε-decay exponents, and their table."""
    fig, ax = plt.subplots(figsize=(8, 4.2))
    f9 = []
    for e in ("0.9995", "0.9998", "0.9999"):
        names = seeds_of(runs, "f9_e" + e)
        logs = [load_log(runs_dir, n) for n in names]
        band(ax, [(l["episode"], l["success"]) for l in logs if l is not None], "ε decay %s" % e)
        if names:
            f9.append("| %s | %s | %s |" % (e, stats([runs[n]["training_success_rate"] for n in names]),
                                            stats([runs[n]["test_success_rate"] for n in names])))
    finish_success_figure(fig, ax, "Fig. 9 analogue: hospital, ε-decay exponents", os.path.join(out, "fig9_hospital_exponents.png"))
    md = ["- `fig9_hospital_exponents.png`: hospital training success for ε-decay exponents 0.9995, 0.9998 "
          "(eq. 5), 0.9999."]
    md += ["", "| ε decay | training success over 12000 episodes | testing success at 12000 |", "|---|---|---|"] + f9
    return md


def test_curves_figure(runs, runs_dir, out):
    """The optimal-path rate during training of every paper and fast run, one panel per map."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    for ax, m in zip(axes, ("house", "hospital", "maze")):
        for prof, color in (("paper", "tab:blue"), ("fast", "tab:green")):
            for i, n in enumerate(seeds_of(runs, "%s_%s" % (prof, m))):
                ev = load_eval(runs_dir, n)
                if ev is None:
                    continue
                ax.plot(ev[0], ev[2], color=color, alpha=0.7, lw=1, label="%s profile" % prof if i == 0 else None)
        ax.set_xscale("log")
        ax.set_title(m)
        ax.set_xlabel("episode (log)")
        ax.set_ylabel("optimal path rate (test pairs)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "test_curves_paper_vs_fast.png"))
    plt.close(fig)
    return ["", "- `test_curves_paper_vs_fast.png`: optimal-path rate on all test pairs during training, every seed.",
            ""]


def ablation_section(runs):
    """The fast profile with one ingredient changed at a time."""
    md = ["## Ablation of the fast profile", "",
          "One ingredient changed at a time (seeds 0–2); a run stops at its first evaluation with every test pair optimal, "
          "or at the episode cap.", "",
          "| map | variant | seeds at 100 % optimal | episodes | env steps | wall s | final optimal rate |",
          "|---|---|---|---|---|---|---|"]
    variants = (("full", "fast profile (HER, safe exploration, online bootstrap, lazy Adam, "
                         "α 0.002, batch 64)"),
                ("noher", "− hindsight relabelling"),
                ("noexplore", "− safe exploration (plain ε-greedy)"),
                ("target", "+ target network (hard copy every 250 updates)"),
                ("double", "+ target network + double DQN"), ("denseadam", "dense Adam instead of lazy"),
                ("lr001", "α = 0.001 instead of 0.002"), ("b32", "batch 32 instead of 64"))
    for m in ("hospital", "maze"):
        for key, label in variants:
            names = seeds_of(runs, "fast_" + m) if key == "full" else seeds_of(runs, "abl_%s_%s" % (m, key))
            if key == "full":
                names = names[:3]
            if not names:
                continue
            ok = sum(1 for n in names if runs[n]["optimal_path_rate"] == 1.0)
            md.append("| %s | %s | %d / %d | %s | %s | %s | %s |" % (
                m, label, ok, len(names), mean_sd([runs[n]["episodes"] for n in names], "%.0f"),
                mean_sd([runs[n]["env_steps"] for n in names], "%.0f"),
                mean_sd([runs[n]["wall_s"] for n in names]), stats([runs[n]["optimal_path_rate"] for n in names])))
    md.append("")
    return md


def write_summary(path, summary):
    """summary.csv: one row per run of `summary` [(run, its JSON)]."""
    with io.StringIO() as f:
        w = csv.writer(f)
        w.writerow(["run", "map", "profile", "seed", "episodes", "test_success_rate", "optimal_path_rate", "updates",
                    "env_steps", "wall_s", "env_steps_per_s"])
        for n, r in summary:
            w.writerow([n, r["map"], r["profile"], r["seed"], r["episodes"], r["test_success_rate"],
                        r["optimal_path_rate"], r["updates"], r["env_steps"], "%.3f" % r["wall_s"],
                        "%.0f" % r["env_steps_per_s"]])
        write_atomic(path, f.getvalue())


if __name__ == "__main__":
    main()

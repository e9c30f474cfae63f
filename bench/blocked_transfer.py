#!/usr/bin/python3
"""Transfer at scale for a blocked corridor (docs/lifelong.md, "Blocked corridors"; docs/bench_blocked.md).

For each map and seed: train the map from scratch with `fast` (the served model); take out the corridor that the
most test routes use among those whose loss leaves every node joined (the middle of the far routes, the same edge
for every seed); then learn the cut map (a) by the transfer the transfer manager runs for a blocked corridor
(config/transfer_manager.yaml: beta-decay, fast, `options` and `change_options`) from the served model and (b) from scratch, both to the profile's stop (100 % optimal)
or its episode cap. Reports wall times, episodes and optimal rates over the seeds: the mean, its 95 % interval and
the spread, and the ratio transfer / scratch that the target (<= 10 %) is stated in.

  bench/blocked_transfer.py --map maps/house_loop.yaml --map M2.yaml --seeds 0-4 --out build/bench/blocked \\
      [--report docs/bench_blocked.md] [--episodes N]
  bench/blocked_transfer.py --from-results build/bench/blocked/results.json --from-results R2.json \\
      --report docs/bench_blocked.md       # one page from the results of several runs, without running

Needs the devel space sourced (lifelong_nav._core) and the tools built (BUILD_DIR, default ./build).
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "src"))

from lifelong_nav import _core  # noqa: E402
from lifelong_nav.files import write_atomic  # noqa: E402
from lifelong_nav.transfer_metrics import mean_ci  # noqa: E402


def seeds_of(text):
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def manager_options(cut_path):
    """The transfer options the transfer manager runs a blocked corridor of this map with
    (config/transfer_manager.yaml: `options`, then `change_options` where they apply), as flags of `transfer`."""
    import yaml
    from lifelong_nav.map_update import options_for_change
    with open(os.path.join(ROOT, "config", "transfer_manager.yaml")) as f:
        cfg = yaml.safe_load(f)
    flags = {}
    for o in [str(o) for o in cfg.get("options", [])] + options_for_change(
            "blocked", cut_path, cfg.get("change_options", []), int(cfg.get("change_options_min_states", 100))):
        name, _, value = o.partition("=")
        flags[name.lstrip("-")] = value  # a later option of the same name wins, as in the planner's train goal
    return [x for name, value in flags.items() for x in ("--" + name, value)]


def busiest_loop_edge(core):
    """The edge crossed by the most test routes (Home and every destination to every destination) whose loss keeps
    the map connected; ties go to the lower edge id."""
    sp = _core.ShortestPaths(core)
    starts = [core.home] + list(core.goals)
    count = [0] * len(core.edges)
    for s in starts:
        for g in core.goals:
            if s == g:
                continue
            path = sp.path(s, g)
            for a, b in zip(path, path[1:]):
                count[core.edge_between(a, b)] += 1
    for e in sorted(range(len(count)), key=lambda i: (-count[i], i)):
        if not _core.cut_off_without(core, [e]):
            return e, count[e]
    raise SystemExit("blocked_transfer: every edge of %s is a bridge (a tree map): no detour to learn" % core.name)


def run_json(cmd, log):
    t0 = time.time()
    with open(log, "w") as err:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=err, text=True)
    if p.returncode != 0:
        raise SystemExit("blocked_transfer: %s failed (see %s)" % (" ".join(cmd), log))
    d = json.loads(p.stdout.strip().splitlines()[-1])
    d.setdefault("wall_s", time.time() - t0)
    return d


def fmt(values, digits=1):
    """mean [95 % interval] (min–max) of the values that are not None."""
    xs = [v for v in values if v is not None]
    s = mean_ci(xs)
    if s["mean"] is None:
        return "-"
    f = "%%.%df" % digits
    return (f + " [" + f + ", " + f + "] (" + f + "–" + f + ")") % (s["mean"], s["lo"], s["hi"], min(xs), max(xs))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", action="append", default=[])
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--out", help="folder of the runs and their results.json")
    ap.add_argument("--report", help="write this markdown report")
    ap.add_argument("--from-results", action="append", default=[], metavar="RESULTS.json",
                    help="report the rows of earlier runs' results.json (repeatable) instead of running")
    ap.add_argument("--episodes", type=int, default=0, help="episode cap of every run (0: the profile's)")
    ap.add_argument("--build-dir", default=os.environ.get("BUILD_DIR", os.path.join(ROOT, "build")))
    args = ap.parse_args()
    if args.from_results:
        rows = []
        for path in args.from_results:
            with open(path) as f:
                rows += json.load(f)
    elif args.map and args.out:
        rows = run_maps(args)
    else:
        ap.error("give --map MAP ... --out DIR to run, or --from-results RESULTS.json to report earlier runs")
    if args.report:
        write_report(args.report, rows)


def run_maps(args):
    """Per map: the busiest loop edge cut out, then per seed the source, transfer and scratch runs (results.json)."""
    tools = os.path.join(args.build_dir, "devel", "lib", "lifelong_nav")
    cap = ["--episodes", str(args.episodes)] if args.episodes else []
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for map_path in args.map:
        core = _core.TopoMap.load(os.path.abspath(map_path))
        edge, uses = busiest_loop_edge(core)
        e = core.edges[edge]
        label = "%s-%s" % (core.state_name(e.a), core.state_name(e.b))
        folder = os.path.join(args.out, core.name)
        os.makedirs(folder, exist_ok=True)
        cut_path = os.path.join(folder, "%s_without_%s.yaml" % (core.name, label.replace("-", "_")))
        write_atomic([(cut_path, _core.map_yaml_without(core, [edge], "%s without %s (bench/blocked_transfer.py)"
                                                        % (core.name, label)))])
        runs = []
        for seed in seeds_of(args.seeds):
            base = os.path.join(folder, "s%d" % seed)
            source = run_json([os.path.join(tools, "train"), "--map", os.path.abspath(map_path), "--profile", "fast",
                               "--seed", str(seed), "--out", base + ".source.model", "--quiet"] + cap,
                              base + ".source.log")
            transfer = run_json([os.path.join(tools, "transfer"), "--source-map", os.path.abspath(map_path),
                                 "--source-model", base + ".source.model", "--map", cut_path, "--variant",
                                 "beta-decay", "--profile", "fast", "--seed", str(seed),
                                 "--out", base + ".transfer.model", "--quiet"] + manager_options(cut_path) + cap,
                                base + ".transfer.log")
            scratch = run_json([os.path.join(tools, "train"), "--map", cut_path, "--profile", "fast", "--seed",
                                str(seed), "--out", base + ".scratch.model", "--quiet"] + cap, base + ".scratch.log")
            run = {"seed": seed, "source": source, "transfer": transfer, "scratch": scratch,
                   "ratio": transfer["wall_s"] / scratch["wall_s"] if scratch["wall_s"] > 0 else None}
            runs.append(run)
            print("%s seed %d: source %.1f s (%.3f optimal); cut %s: transfer %.1f s / %d episodes (%.3f optimal), "
                  "scratch %.1f s / %d episodes (%.3f optimal); ratio %.3f" % (
                      core.name, seed, source["wall_s"], source["optimal_path_rate"], label, transfer["wall_s"],
                      transfer["episodes"], transfer["optimal_path_rate"], scratch["wall_s"], scratch["episodes"],
                      scratch["optimal_path_rate"], run["ratio"]), flush=True)
        rows.append({"map": map_path, "name": core.name, "states": core.num_states, "cycles": core.num_cycles,
                     "edge": label, "routes_over_edge": uses, "options": " ".join(manager_options(cut_path)),
                     "runs": runs})
        write_atomic([(os.path.join(args.out, "results.json"), json.dumps(rows, indent=1) + "\n")])
    return rows


def write_report(path, rows):
    """The markdown page of `rows` (docs/bench_blocked.md), nothing added by hand."""
    lines = ["# Transfer at scale: one blocked corridor", "",
             "Written by `bench/blocked_transfer.py` (docs/lifelong.md, \"Blocked corridors\"): per map, the "
             "corridor the most test routes use among those with a detour is taken out; the cut map is learned "
             "by the transfer manager's transfer for a blocked corridor (beta-decay, `fast`, the options of "
             "config/transfer_manager.yaml for the map, in the table) from a `fast` model of the whole map, and from scratch, with the same seed. Figures over seeds: mean [95 % interval] "
             "(min–max). Target: transfer wall time ≤ 10 % of scratch, at 100 % optimal.", "",
             "Machine: %s, %d cores; %s." % (platform.platform(), os.cpu_count() or 0,
                                               time.strftime("%Y-%m-%d", time.gmtime())) + (
                 " Wall times vary with the load of the machine; episodes do not." if rows else ""), "",
             "| map | states | cycles | cut | transfer options | seeds | served model optimal | transfer s | "
             "scratch s | transfer / scratch | transfer optimal | scratch optimal |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        t = [x["transfer"] for x in r["runs"]]
        s = [x["scratch"] for x in r["runs"]]
        lines.append("| %s | %d | %d | %s | `%s` | %d | %s | %s | %s | %s | %s | %s |" % (
            r["name"], r["states"], r["cycles"], r["edge"], r["options"], len(r["runs"]),
            fmt([x["source"]["optimal_path_rate"] for x in r["runs"]], 3), fmt([x["wall_s"] for x in t]), fmt([x["wall_s"] for x in s]),
            fmt([x["ratio"] for x in r["runs"]], 3),
            fmt([x["optimal_path_rate"] for x in t], 3),
            fmt([x["optimal_path_rate"] for x in s], 3)))
    lines += ["", "Episodes (mean): " + "; ".join(
        "%s transfer %.0f, scratch %.0f" % (r["name"], sum(x["transfer"]["episodes"] for x in r["runs"]) /
                                           len(r["runs"]),
                                           sum(x["scratch"]["episodes"] for x in r["runs"]) / len(r["runs"]))
        for r in rows), ""]
    write_atomic([(path, "\n".join(lines))])


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Both recipes on graph maps (docs/mdp.md, "Graph maps"; docs/bench_graph_profiles.md).

For each map, profile and seed: `train --map M --profile P --seed S` (P's own episode budget unless --episodes P=N
caps it), and the test success and metric-optimal rates, episodes and wall time of its JSON. Reports each over the
seeds: the mean, its 95 % interval and the spread.

  bench/graph_profiles.py --map maps/house_loop.yaml --map M2.yaml --seeds 0-4 --out build/bench/graph_profiles \\
      [--profiles fast,paper] [--episodes paper=3000] [--report docs/bench_graph_profiles.md] [--also OLD/graph_profiles.json]

--also adds the runs of an earlier invocation (its --out's graph_profiles.json) to the table, e.g. a map run with
one profile only.

Needs the devel space sourced (lifelong_nav._core) and the tools built (BUILD_DIR, default ./build).
"""
import argparse
import json
import os
import platform
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "src"))

from blocked_transfer import fmt, run_json, seeds_of  # noqa: E402
from lifelong_nav import _core  # noqa: E402
from lifelong_nav.files import write_atomic  # noqa: E402


def train_runs(args, tools, caps):
    """{(map name, profile): [train JSON per seed]}, each run logged under --out."""
    runs = {}
    for map_path in args.map:
        core = _core.TopoMap.load(map_path)
        for profile in args.profiles.split(","):
            for seed in seeds_of(args.seeds):
                out = os.path.join(args.out, "%s_%s_s%d" % (core.name, profile, seed))
                cmd = [os.path.join(tools, "train"), "--map", os.path.abspath(map_path), "--profile", profile,
                       "--seed", str(seed), "--out", out + ".model", "--quiet"]
                if profile in caps:
                    cmd += ["--episodes", str(caps[profile])]
                d = run_json(cmd, out + ".log")
                runs.setdefault((core.name, profile), []).append(d)
                print("graph_profiles: %s %s seed %d: optimal %.3f, %d episodes, %.1f s" % (
                    core.name, profile, seed, d["optimal_path_rate"], d["episodes"], d["wall_s"]),
                      file=sys.stderr, flush=True)
    return runs


def report(args, runs, caps, maps):
    lines = ["# Both recipes on graph maps", "",
             "Written by `bench/graph_profiles.py` on %s UTC (seeds %s). Machine: %s, %d cores; one run at a time, "
             "single-threaded. Each cell: mean [95 %% interval] (min–max) over the seeds. A route is optimal when it "
             "is within 1 mm of Dijkstra's over edge lengths (docs/mdp.md, \"Graph maps\")." % (
                 time.strftime("%Y-%m-%d %H:%M", time.gmtime()), args.seeds, platform.platform(),
                 os.cpu_count() or 0), ""]
    if caps:
        lines += ["Episode caps: %s (below the recipe's own budget)." % ", ".join(
            "%s %d" % kv for kv in sorted(caps.items())), ""]
    lines += ["| map | states | cycles | profile | test success | optimal routes | episodes | wall s | "
              "seeds at 100 % optimal |", "|---|---|---|---|---|---|---|---|---|"]
    for (name, profile), ds in runs.items():
        core = maps[name]
        lines.append("| %s | %d | %d | %s | %s | %s | %s | %s | %d / %d |" % (
            name, core.num_states, len(core.edges) - core.num_nodes + 1, profile,
            fmt([d["test_success_rate"] for d in ds], 3), fmt([d["optimal_path_rate"] for d in ds], 3),
            fmt([d["episodes"] for d in ds], 0), fmt([d["wall_s"] for d in ds], 1),
            sum(1 for d in ds if d["optimal_path_rate"] >= 1.0), len(ds)))
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", action="append", default=[])
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--profiles", default="fast,paper")
    ap.add_argument("--episodes", action="append", default=[], help="PROFILE=N: cap that profile's episodes")
    ap.add_argument("--out", required=True)
    ap.add_argument("--report")
    ap.add_argument("--also", action="append", default=[],
                    help="graph_profiles.json of an earlier run (its --out): its runs join the report's table")
    args = ap.parse_args()
    if not args.map and not args.also:
        ap.error("give --map (maps to train) or --also (an earlier run's results), or both")
    caps = {}
    for item in args.episodes:
        profile, _, n = item.partition("=")
        if not n.isdigit() or int(n) < 1:
            ap.error("--episodes takes PROFILE=N with N >= 1, got %r" % item)
        caps[profile] = int(n)
    tools = os.path.join(os.environ.get("BUILD_DIR", os.path.join(ROOT, "build")), "devel", "lib", "lifelong_nav")
    os.makedirs(args.out, exist_ok=True)
    runs = train_runs(args, tools, caps)
    maps = {c.name: c for c in (_core.TopoMap.load(m) for m in args.map)}
    for path in args.also:  # an earlier run's table rows, with the maps its runs name
        with open(path) as f:
            for key, ds in json.load(f).items():
                name, _, profile = key.rpartition("/")
                runs.setdefault((name, profile), ds)
                maps.setdefault(name, _core.TopoMap.load(ds[0]["map_file"]))
    text = report(args, runs, caps, maps)
    outputs = [(os.path.join(args.out, "graph_profiles.json"),
                json.dumps({"%s/%s" % k: v for k, v in runs.items()}, indent=1) + "\n")]
    if args.report:
        outputs.append((args.report, text))
    write_atomic(outputs)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()

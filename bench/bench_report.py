#!/usr/bin/python3
"""docs/bench.md from the outputs of bench/run_bench.sh."""
import argparse
import csv
import glob
import json
import os
import time

import machine  # bench/machine.py

TARGET_PAPER = {"house": 1.0, "hospital": 0.984, "maze": 0.983}


def load(path):
    with open(path) as f:
        return json.loads(f.read().strip().splitlines()[-1])


def first_full(curve_path, wall_total, episodes):
    """(episode, wall s) of the first evaluation with 100 % test success; wall estimated when not logged."""
    if not os.path.exists(curve_path):
        return None, None, False
    for row in csv.DictReader(open(curve_path)):
        if float(row["test_success_rate"]) >= 1.0:
            ep = int(row["episode"])
            if row.get("wall_s"):
                return ep, float(row["wall_s"]), True
            return ep, wall_total * ep / max(episodes, 1), False
    return None, None, False


# The builds of dqn_bench that run_bench.sh makes, in the order of the table, with their targets (updates/s of
# the paper rule, docs/bench.md); the native one must meet its target on an idle machine.
BUILDS = [("baseline", "x86-64 baseline", 800), ("x86-64-v3", "x86-64-v3 (AVX2 + FMA)", 4000),
          ("native", "native", 10000)]
KERNEL_ORDER = ["affine", "weight_grad", "input_grad", "adam"]


def fmt(v, spec="%.0f"):
    return "—" if v is None else spec % v


def cpu_key(key):
    """The CPU-time twin of a dqn_bench key (paper_updates_per_s: paper_updates_per_cpu_s, x_gflops: x_cpu_gflops)."""
    return key.replace("_per_s", "_per_cpu_s") if "_per_s" in key else key.replace("_gflops", "_cpu_gflops")


def both(t, key, spec="%.0f"):
    """'wall (cpu)' of one measurement."""
    wall = fmt(t.get(key), spec)
    return wall + (" (%s)" % fmt(t[cpu_key(key)], spec) if cpu_key(key) in t else "")


def trainer_section(builds):
    """The three-build throughput table, what each kernel earns, the greedy rollout (markdown lines)."""
    cols = [(label, target, builds[name]) for name, label, target in BUILDS if name in builds]
    native = builds.get("native")
    lines = throughput_table(cols, native)
    if native and native["packet_peak_gflops"]:
        lines += ["The machine's FMA peak is the native column's multiply-add peak (%s GFLOP/s with %s, Eigen's "
                  "widest packet on this CPU). On a virtual machine of a shared host this figure moves with the host "
                  "(it has been seen anywhere from ≈ 125 to ≈ 220 GFLOP/s within one day on an AVX-512 host); every "
                  "rate scales with it. The baseline has no FMA instruction: its peak is a 4-lane multiply and add."
                  % (both(native, "packet_peak_gflops"), native.get("eigen_simd", "?")), ""]
    if native and native.get("paper_updates_per_s_without_kernel"):
        lines += kernel_section(native)
    with_rollout = [(label, t) for label, _, t in cols if "rollout" in t]
    if with_rollout:
        lines += rollout_section(with_rollout)
    return lines


def throughput_table(cols, native):
    """The table of update rates, one column per build in `cols` [(label, target, dqn_bench JSON)]."""
    machine_peak = native["packet_peak_gflops"] if native else None
    machine_peak_cpu = native.get("packet_peak_cpu_gflops") if native else None

    def row(title, f):
        return "| %s | %s |" % (title, " | ".join(f(t, target) for _, target, t in cols))

    def met(t, target):
        return "yes" if t["paper_updates_per_s"] >= target else "no"

    return ["## Update throughput in three builds, maze-size network 126-190-190-4, batch 32, one thread", "",
            "Each column is `dqn_bench` from its own build of this package (only the core and DQN areas, "
            "`-O3 -ffp-contract=off -fno-math-errno`, cmake/dqn_build.cmake) for one target: the compiler's "
            "baseline (what a binary package gets), `-march=x86-64-v3` and `-march=native`; they ran one after "
            "the other in this `make bench`. Every rate is the best 0.25-s window of its measurement by the wall "
            "clock — the closest a shared machine gets to an idle core, and the figure the targets are judged on "
            "— and, in parentheses, the best window by the bench thread's CPU time, which leaves out the time "
            "other processes held the core (not the caches they left cold). The load average beside each column "
            "says how shared it was: on an idle machine the two agree.", "",
            "| measurement | %s |" % " | ".join(label for label, _, _ in cols),
            "|---|" + "---|" * len(cols),
            row("Eigen's SIMD", lambda t, _: t["eigen_simd"]),
            row("hand-written kernels", lambda t, _: t["hand_kernels"].replace(",", ", ")),
            row("**`paper` update rule** (online-net bootstrap, dense Adam), updates/s",
                lambda t, _: "**%s**" % both(t, "paper_updates_per_s")),
            row("target, updates/s (wall clock)", lambda t, target: "≥ %d" % target),
            row("met", met),
            row("`paper` rule on the Eigen twins alone (no kernel), updates/s",
                lambda t, _: both(t, "paper_updates_per_s_eigen_only")),
            row("`fast` rule at batch 32 (lazy Adam for W1), updates/s",
                lambda t, _: both(t, "fast_rule_batch32_updates_per_s")),
            row("`fast` rule at its batch %d, updates/s" % cols[0][2]["fast_batch"],
                lambda t, _: both(t, "fast_updates_per_s")),
            row("naive dense Eigen update (dense one-hot input, separate s / s' passes), updates/s",
                lambda t, _: both(t, "dense_reference_updates_per_s")),
            row("Eigen SGEMM on the update's products (W2·H1 of 64 columns, D2·H1ᵀ, W2ᵀ·D2), GFLOP/s",
                lambda t, _: both(t, "sgemm_update_shapes_gflops", "%.1f")),
            row("Eigen SGEMM 190×190 · 190×32, GFLOP/s", lambda t, _: both(t, "sgemm_190x190x32_gflops", "%.1f")),
            row("`paper` update, effective GFLOP/s (4 products of 190×190×32)",
                lambda t, _: both(t, "paper_update_gflops", "%.1f")),
            row("Eigen-SGEMM bound (those products at Eigen's rate, nothing else), updates/s",
                lambda t, _: fmt(t["sgemm_update_shapes_gflops"] * 1e9 / (8.0 * 190 * 190 * 32))),
            row("this build's multiply-add peak (Eigen's widest packet, 12 chains), GFLOP/s",
                lambda t, _: both(t, "packet_peak_gflops")),
            row("`paper` update as a fraction of the machine's FMA peak",
                lambda t, _: (fmt(100.0 * t["paper_update_gflops"] / machine_peak, "%.0f %%") +
                              (" (%.0f %%)" % (100.0 * t["paper_update_cpu_gflops"] / machine_peak_cpu)
                               if machine_peak_cpu and "paper_update_cpu_gflops" in t else ""))
                if machine_peak else "—"),
            row("training loop (paper profile, synthetic maze-size map, 3000 episodes), env steps/s (wall clock)",
                lambda t, _: fmt(t["training_loop_env_steps_per_s"])),
            row("greedy rollout on the hospital, µs per rollout",
                lambda t, _: "%.2f (%.2f)" % (t["rollout"]["us_per_rollout"], t["rollout"]["cpu_us_per_rollout"])
                if "rollout" in t else "—"),
            row("load average, start – end of this column", lambda t, _: "%.2f – %.2f" % (
                t["load_average_start"], t["load_average_end"])), ""]


def kernel_section(native):
    """What each hand-written kernel earns in the native build: the update rate without it (markdown lines)."""
    w = native["paper_updates_per_s_without_kernel"]
    wc = native.get("paper_updates_per_cpu_s_without_kernel", {})
    allk, allc = native["paper_updates_per_s"], native.get("paper_updates_per_cpu_s")
    lines = ["## What each hand-written kernel earns (native build)", "",
             "A kernel stays only where it beats its Eigen twin in the same build (docs/dqn.md, \"Kernels\"). "
             "The `paper` update rate with every kernel (%s updates/s), with all but one, and with none, "
             "measured in interleaved rounds of the same run; the margin is the rate with every kernel over "
             "the rate without that one, by the wall clock and (in parentheses) by CPU time." % both(
                 native, "paper_updates_per_s"), "",
             "| kernel | function | without it, updates/s | margin |", "|---|---|---|---|"]
    what = {"affine": "batch forward `Y = b·1ᵀ + W·X`", "weight_grad": "`dW = D·Xᵀ`",
            "input_grad": "`dX = Wᵀ·D`", "adam": "the Adam sweep"}

    def margin(a, b, ac, bc):
        out = "%+.0f %%" % (100.0 * (a / b - 1))
        return out + (" (%+.0f %%)" % (100.0 * (ac / bc - 1)) if ac and bc else "")
    for k in KERNEL_ORDER + [k for k in w if k not in KERNEL_ORDER]:
        if k in w:
            lines.append("| %s | %s | %.0f%s | %s |" % (
                k, what.get(k, ""), w[k], " (%.0f)" % wc[k] if k in wc else "",
                margin(allk, w[k], allc, wc.get(k))))
    lines.append("| all of them | | %s, Eigen twins alone | %s |" % (
        both(native, "paper_updates_per_s_eigen_only"),
        margin(allk, native["paper_updates_per_s_eigen_only"], allc,
               native.get("paper_updates_per_cpu_s_eigen_only"))))
    r = native.get("rollout")
    if r and "us_per_rollout_eigen" in r:
        lines.append("| predict | single-sample forward, `Mlp::predict` | %.2f (%.2f) µs per hospital rollout "
                     "| %s |" % (r["us_per_rollout_eigen"], r["cpu_us_per_rollout_eigen"],
                                 margin(r["us_per_rollout_eigen"], r["us_per_rollout"],
                                        r["cpu_us_per_rollout_eigen"], r["cpu_us_per_rollout"])))
    lines.append("")
    return lines


def rollout_section(with_rollout):
    """The greedy rollout of each build [(label, dqn_bench JSON with a rollout)] (markdown lines)."""
    r0 = with_rollout[0][1]["rollout"]
    lines = ["## Planner inference: greedy rollout on the hospital", "",
             "What `plan_route`, `evaluate` and the planner node do per route: `Episode` stepping with "
             "`DqnAgent::greedy`, one `Mlp::predict` per step, over all %d (start, goal) pairs of the hospital "
             "with one model (`train --map maps/hospital.yaml --profile fast --seed 0`, h = %d; %d of %d pairs "
             "reach their goal, %.2f steps per rollout on average). Best 0.25-s window by the wall clock (by "
             "CPU time)." % (r0["pairs"], r0["hidden"], r0["successes"], r0["pairs"], r0["steps_per_rollout"]),
             "", "| build | µs per rollout | µs per step | µs per rollout, Eigen twin (no kernel) |",
             "|---|---|---|---|"]
    for label, t in with_rollout:
        r = t["rollout"]
        eig = "—"
        if "us_per_rollout_eigen" in r:
            eig = "%.2f (%.2f)" % (r["us_per_rollout_eigen"], r["cpu_us_per_rollout_eigen"])
        lines.append("| %s | %.2f (%.2f) | %.2f | %s |" % (label, r["us_per_rollout"], r["cpu_us_per_rollout"],
                                                           r["us_per_step"], eig))
    lines.append("")
    return lines


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    builds = {name: load(os.path.join(a.dir, "throughput_%s.json" % name)) for name, _, _ in BUILDS
              if os.path.exists(os.path.join(a.dir, "throughput_%s.json" % name))}
    if not builds:
        raise SystemExit("bench_report: no throughput_*.json in %s" % a.dir)
    md = header_section()
    md += trainer_section(builds)
    cli_lines, cli_rates = cli_section(a.dir)
    md += cli_lines
    wall_lines, rows = wall_time_section(a.dir)
    md += wall_lines
    md += targets_section(builds, cli_rates, rows)
    md += ["", "How training cost grows with the map is in [bench_scale.md](bench_scale.md); the simulator's "
           "real-time factor in [bench_sim.md](bench_sim.md); the planner stack's response times "
           "in [bench_planner.md](bench_planner.md) and its soak in [bench_soak.md](bench_soak.md); the experiment "
           "runner's overhead and speed-up in [bench_sweep.md](bench_sweep.md); the loaders' fuzzing in "
           "[bench_fuzz.md](bench_fuzz.md).", ""]
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(tmp, a.out)


def header_section():
    """The title and the machine the bench ran on (markdown lines)."""
    cpu = machine.cpu_name()
    load_avg = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return ["# DQN trainer benchmark", "",
            "Written by `bench/run_bench.sh` (`make bench`) on %s; %s, %d logical CPUs, load average %.2f at the end "
            "of the run (the bench itself keeps one core busy: a load well above 1 means other work shared the "
            "machine, and the timings below are then lower bounds on an idle core). Every run is single-threaded; "
            "wall times to 100 %% come from this bench's own runs (`bench/dqn.yaml`, one at a time; taken from its "
            "run cache when the build has not changed since they ran)."
            % (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), cpu, os.cpu_count() or 0, load_avg), ""]


def cli_section(bench_dir):
    """The train CLI's throughput on the maze: (markdown lines, sorted env steps/s of its runs)."""
    md = ["## Throughput of the train CLI, paper profile, shipped maze", "",
          "`train --map maps/maze.yaml --profile paper --episodes 14000 --seed S` of the current build (`make "
          "build`: `-march=native`), one at a time; env steps/s is `env_steps / wall_s` from its JSON (one DQN "
          "update per env step once the replay holds a batch).", "",
          "| seed | env steps | wall s | env steps/s | updates/s |", "|---|---|---|---|---|"]
    cli = [load(p) for p in sorted(glob.glob(os.path.join(bench_dir, "cli_paper_maze_s*.json")))]
    for r in cli:
        md.append("| %d | %d | %.2f | **%.0f** | %.0f |"
                  % (r["seed"], r["env_steps"], r["wall_s"], r["env_steps"] / r["wall_s"], r["updates"] / r["wall_s"]))
    cli_rates = sorted(r["env_steps"] / r["wall_s"] for r in cli)
    md += ["", "Where a native update's time goes (perf on a paper-profile maze run, kernels as now): the products "
           "≈ 60 % (the 32 × 8 AVX-512 tiles), dense Adam ≈ 18 % (61 k parameters, seven 244 KB streams: bounded "
           "by L2 bandwidth), transposes, ReLU masks, bias sums and the W1 scatter ≈ 12 %, action selection "
           "(`predict`) ≈ 3 %.", ""]
    return md, cli_rates


def wall_time_section(bench_dir):
    """The table of wall time to 100 % test success: (markdown lines, [(map, profile, run JSON)])."""
    md = ["## Wall time to 100 % test success", "",
          "| map | profile | seed | episodes run | first 100 % test eval (episode) | wall s to 100 % | "
          "final test success | final optimal | total wall s | env steps/s |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    rows = []
    for prof in ("fast", "paper"):
        for m in ("house", "hospital", "maze"):
            for path in sorted(glob.glob(os.path.join(bench_dir, "%s_%s_s*.json" % (prof, m)))):
                name = os.path.basename(path)[:-5]
                r = load(path)
                if prof == "fast":
                    ep, w, exact = (r["episodes"] if r["optimal_path_rate"] == 1.0 else None), r["wall_s"], True
                else:
                    ep, w, exact = first_full(os.path.join(bench_dir, name + "_eval.csv"), r["wall_s"], r["episodes"])
                rows.append((m, prof, r))
                md.append("| %s | %s | %d | %d | %s | %s | %.2f %% | %.2f %% | %.1f | %.0f |" % (
                    m, prof, r["seed"], r["episodes"], ep if ep else "never", ("%.1f" % w + ("" if exact else " (≈)"))
                    if ep else "—", 100 * r["test_success_rate"], 100 * r["optimal_path_rate"], r["wall_s"],
                    r["env_steps_per_s"]))
    return md, rows


def targets_section(builds, cli_rates, rows):
    """The targets and whether each was met (markdown lines)."""
    md = ["", "(≈): the evaluation log of that run has no time column; time prorated by episodes.", "",
          "## Targets", "", "| target | measured | met |", "|---|---|---|"]
    for name, label, target in BUILDS:
        if name in builds:
            b = builds[name]
            md.append("| %s build: ≥ %d updates/s, 126→190→190→4, batch 32, one core (paper rule, best window by "
                      "the wall clock%s) | %.0f (by CPU time %.0f) | %s |" % (
                          label, target, ", idle machine" if name == "native" else "", b["paper_updates_per_s"],
                          b.get("paper_updates_per_cpu_s", float("nan")),
                          "yes" if b["paper_updates_per_s"] >= target else "no"))
    if cli_rates:
        cli_median = cli_rates[len(cli_rates) // 2]
        verdict = "yes" if cli_median >= 8000 else "no"
        md.append("| ≥ 8000 env steps/s of a paper-profile `train` run on the maze (median of %d; min, max) "
                  "| %.0f (%.0f, %.0f) | %s |" % (len(cli_rates), cli_median, cli_rates[0], cli_rates[-1], verdict))
    for m, limit in (("maze", 60.0), ("hospital", 20.0)):
        fr = [r for mm, p, r in rows if mm == m and p == "fast"]
        if fr:
            ok = all(r["optimal_path_rate"] == 1.0 and r["wall_s"] <= limit for r in fr)
            md.append("| fast: %s 100 %% optimal ≤ %.0f s wall (seeds %s) | max %.1f s, %d/%d optimal | %s |" % (
                m, limit, ",".join(str(r["seed"]) for r in fr), max(r["wall_s"] for r in fr),
                sum(r["optimal_path_rate"] == 1.0 for r in fr), len(fr), "yes" if ok else "no"))
    for m in ("house", "hospital", "maze"):
        pr = [r for mm, p, r in rows if mm == m and p == "paper"]
        if pr:
            ok = all(r["test_success_rate"] >= TARGET_PAPER[m] - 1e-9 for r in pr)
            md.append("| paper: %s ≥ %.1f %% after %d episodes (seeds %s) | %s | %s |" % (
                m, 100 * TARGET_PAPER[m], pr[0]["episodes"], ",".join(str(r["seed"]) for r in pr),
                ", ".join("%.2f %%" % (100 * r["test_success_rate"]) for r in pr), "yes" if ok else "no"))
    return md


if __name__ == "__main__":
    main()

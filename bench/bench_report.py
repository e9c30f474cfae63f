#!/usr/bin/python3
"""docs/bench.md from the outputs of bench/run_bench.sh."""
import argparse
import csv
import glob
import json
import os
import subprocess
import time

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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    t = load(os.path.join(a.dir, "throughput.json"))
    cpu = "unknown CPU"
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name:"):
                cpu = line.split(":", 1)[1].strip()
    except OSError:
        pass
    load_avg = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    md = ["# DQN trainer benchmark", "",
          "Written by `bench/run_bench.sh` (`make bench`) on %s; %s, %d logical CPUs, load average %.2f at the end "
          "of the run (the bench itself keeps one core busy: a load well above 1 means other work shared the "
          "machine, and the timings below are then lower bounds on an idle core). Every run is single-threaded; "
          "wall times to 100 %% come from this bench's own runs (`bench/dqn.yaml`, one at a time; taken from its "
          "run cache when the build has not changed since they ran)."
          % (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), cpu, os.cpu_count() or 0, load_avg),
          "", "Build: the DQN library and the bench are compiled with `-O3 -march=native -ffp-contract=off "
          "-fno-math-errno` (cmake/dqn.cmake, `LN_DQN_NATIVE=ON`), float32; the network's products and Adam use "
          "AVX-512 kernels where the CPU has them (docs/dqn.md); Eigen %s only for the dense reference below."
          % "3.4", "",
          "This machine's AVX-512 FMA rate during the run: **%s** (12 independent FMA chains, best window). It is "
          "a virtual machine on a shared host and this figure has been seen anywhere from ≈ 125 to ≈ 220 GFLOP/s "
          "within one day; every rate below scales with it." % (
              "%.0f GFLOP/s" % t["fma_peak_gflops"] if t.get("fma_peak_gflops", -1) > 0 else "n/a (no AVX-512)"), "",
          "## Throughput of the train CLI, paper profile, shipped maze (the issue's check)", "",
          "`train --map maps/maze.yaml --profile paper --episodes 14000 --seed S`, one at a time; env steps/s is "
          "`env_steps / wall_s` from its JSON (one DQN update per env step once the replay holds a batch).", "",
          "| seed | env steps | wall s | env steps/s | updates/s |", "|---|---|---|---|---|"]
    cli = [load(p) for p in sorted(glob.glob(os.path.join(a.dir, "cli_paper_maze_s*.json")))]
    for r in cli:
        md.append("| %d | %d | %.2f | **%.0f** | %.0f |"
                  % (r["seed"], r["env_steps"], r["wall_s"], r["env_steps"] / r["wall_s"], r["updates"] / r["wall_s"]))
    cli_rates = sorted(r["env_steps"] / r["wall_s"] for r in cli)
    cli_median = cli_rates[len(cli_rates) // 2] if cli_rates else float("nan")
    md += ["", "## Update throughput, maze-size network %s, batch %d, one thread" % (t["network"], t["batch"]), "",
           "| measurement | value |", "|---|---|",
           "| `paper` update rule (online-net bootstrap, dense Adam), updates/s | **%.0f** |" %
           t["paper_updates_per_s"],
           "| `fast` update rule at batch 32 (online bootstrap, lazy Adam for W1), updates/s | %.0f |" %
           t["fast_rule_batch32_updates_per_s"],
           "| `fast` update rule at its batch %d, updates/s | %.0f |" % (t["fast_batch"], t["fast_updates_per_s"]),
           "| naive dense Eigen update (dense one-hot input, separate s / s' passes), same flags, updates/s "
           "| %.0f |" % t["dense_reference_updates_per_s"],
           "| Eigen SGEMM 190×190 · 190×32, GFLOP/s (reference) | %.1f |" % t["sgemm_190x190x32_gflops"],
           "| `paper` update, effective GFLOP/s (4 products of 190×190×32 per update) | %.1f |" %
           t["paper_update_gflops"],
           "| Eigen-SGEMM bound (4 such products per update at the SGEMM rate), updates/s | %.0f |" %
           (t["sgemm_190x190x32_gflops"] * 1e9 / (8.0 * 190 * 190 * 32)),
           "| training loop (paper profile, synthetic maze-size map, 3000 episodes), env steps/s | %.0f |" %
           t["training_loop_env_steps_per_s"],
           "| training loop, updates/s | %.0f |" % t["training_loop_updates_per_s"], "",
           "Target: ≥ 8000 updates/s. For scale: PyTorch ≈ 700–900/s, naive dense Eigen ≈ 1800/s on this "
           "machine. Each rate is the best 0.25-s window of its measurement, the closest a shared machine gets to an "
           "idle core. %s" % (
               "The update beats the Eigen-SGEMM bound: its products run faster than Eigen's SGEMM at these sizes "
               "(no packing, docs/dqn.md)." if t["paper_update_gflops"] > t["sgemm_190x190x32_gflops"] else
               "The update stays below the Eigen-SGEMM bound: Adam and the rest take the difference."), "",
           "Where an update's time goes (perf on a paper-profile maze run): the products ≈ 60 % (the 32 × 8 "
           "AVX-512 tiles), dense Adam ≈ 18 % (61 k parameters, seven 244 KB streams: bounded by L2 bandwidth), "
           "transposes, ReLU masks, bias sums and the W1 scatter ≈ 12 %, action selection (`predict`) ≈ 3 %. The "
           "history: Eigen GEMM + IEEE-sqrt/div Adam ≈ 7300–7600 updates/s at the best moments of an earlier day; "
           "before flushing denormals Adam alone was half the update and the rate was ≈ 2000/s.", ""]

    md += ["## Wall time to 100 % test success", "",
           "| map | profile | seed | episodes run | first 100 % test eval (episode) | wall s to 100 % | "
           "final test success | final optimal | total wall s | env steps/s |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    rows = []
    for prof in ("fast", "paper"):
        for m in ("house", "hospital", "maze"):
            for path in sorted(glob.glob(os.path.join(a.dir, "%s_%s_s*.json" % (prof, m)))):
                name = os.path.basename(path)[:-5]
                r = load(path)
                if prof == "fast":
                    ep, w, exact = (r["episodes"] if r["optimal_path_rate"] == 1.0 else None), r["wall_s"], True
                else:
                    ep, w, exact = first_full(os.path.join(a.dir, name + "_eval.csv"), r["wall_s"], r["episodes"])
                rows.append((m, prof, r))
                md.append("| %s | %s | %d | %d | %s | %s | %.2f %% | %.2f %% | %.1f | %.0f |" % (
                    m, prof, r["seed"], r["episodes"], ep if ep else "never", ("%.1f" % w + ("" if exact else " (≈)"))
                    if ep else "—", 100 * r["test_success_rate"], 100 * r["optimal_path_rate"], r["wall_s"],
                    r["env_steps_per_s"]))
    md += ["", "(≈): the evaluation log of that run has no time column; time prorated by episodes.", "",
           "## Targets", "", "| target | measured | met |", "|---|---|---|"]
    md.append("| ≥ 8000 updates/s, 126→190→190→4, batch 32, one core (update rule, best window) | %.0f | %s |" % (
        t["paper_updates_per_s"], "yes" if t["paper_updates_per_s"] >= 8000 else "no"))
    if cli_rates:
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
    md += ["", "The simulator's real-time factor is in [bench_sim.md](bench_sim.md).", ""]
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(tmp, a.out)


if __name__ == "__main__":
    main()

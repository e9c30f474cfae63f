#!/usr/bin/python3
"""The experiment runner's own benchmark (docs/sweeps.md, issue targets in bench/README.md): writes
docs/bench_sweep.md and the raw JSON.

overhead  N one-episode train runs on the tiny fixture map, one after another as plain processes, then as a sweep
          on one worker: a local cluster, and a dask-scheduler + dask-worker started here on 127.0.0.1.
          Overhead per run = (sweep wall after the cluster is up - the same runs one after another) / N.
speedup   the runs of a sweep file (default tools/reproduce/dqn.yaml; --only as for the sweep CLI) one after
          another as plain processes, then as a sweep on the local default with --workers workers (fresh cache,
          cluster start-up included). Also checks that both give the same model bytes for every run.

usage: sweep_bench.py [--build-dir build] [--overhead-runs 200] [--skip-overhead] [--skip-speedup]
                      [--sweep FILE] [--only KEY=V1,V2 ...] [--workers 2] [--json FILE] [--out docs/bench_sweep.md]
Nothing here is a test: it asserts no timing.
"""
import argparse
import contextlib
import hashlib
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from lifelong_nav.sweeps import SweepError  # noqa: E402
from lifelong_nav.sweeps.outputs import load_results, write_atomic  # noqa: E402
from lifelong_nav.sweeps.runner import dask_client, run_sweep  # noqa: E402
from lifelong_nav.sweeps.spec import OUTPUTS, load_sweep, select  # noqa: E402
from lifelong_nav.sweeps.tools import tool_command  # noqa: E402
from lifelong_nav.sweeps.worker import OUTPUT_FILES  # noqa: E402
import machine  # noqa: E402  (bench/machine.py)

TINY = os.path.join(ROOT, "test", "fixtures", "dqn", "tiny.yaml")
TARGET_OVERHEAD_MS = 50.0
TARGET_RATIO = 0.55


def load():
    return list(os.getloadavg())


def cpu_self_and_children():
    """CPU seconds of this process and of every descendant it has reaped (the tools, a closed local cluster)."""
    t = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        r = resource.getrusage(who)
        t += r.ru_utime + r.ru_stime
    return t


def cpu_of_processes(processes):
    """CPU seconds of these psutil processes and of what each has reaped; those already gone count nothing."""
    import psutil
    t = 0.0
    for q in processes:
        try:
            c = q.cpu_times()
            t += c.user + c.system + c.children_user + c.children_system
        except psutil.NoSuchProcess:
            pass
    return t


def cpu_of_trees(procs):
    """CPU seconds of these processes, their live descendants and what they reaped (read before killing them)."""
    import psutil
    t = 0.0
    for p in procs:
        try:
            tree = [psutil.Process(p.pid)]
            tree += tree[0].children(recursive=True)
        except psutil.NoSuchProcess:
            continue
        t += cpu_of_processes(tree)
    return t


def autogroup():
    try:
        with open("/proc/sys/kernel/sched_autogroup_enabled") as f:
            return f.read().strip() == "1"
    except OSError:
        return None


def one_by_one(runs, sweep, work):
    """Every run as a plain process, one after another, in sweep order; (wall s, CPU s, {run name: model sha256})."""
    models = {}
    c0 = cpu_self_and_children()
    t0 = time.time()
    for r in runs:
        info = sweep.tools[r.stage.tool]
        d = os.path.join(work, r.name)
        os.makedirs(d)
        inputs = {role: f["path"] for role, f in r.inputs.items()}
        for role, up in r.deps.items():
            inputs[role] = os.path.join(work, up.name, OUTPUT_FILES["out"])
        outputs = {role: os.path.join(d, OUTPUT_FILES[role]) for role in OUTPUTS[info.name]}
        cmd = tool_command(info.path, sorted(r.options.items()), inputs, outputs, "quiet" in info.options)
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if p.returncode != 0:
            raise SystemExit("%s failed: %s" % (" ".join(cmd), p.stderr.decode()[-500:]))
        if "out" in outputs:
            with open(outputs["out"], "rb") as f:
                models[r.name] = hashlib.sha256(f.read()).hexdigest()
    return time.time() - t0, cpu_self_and_children() - c0, models


def swept_models(out_dir):
    models = {}
    for r in load_results(out_dir):
        if r["files"].get("out"):
            with open(r["files"]["out"], "rb") as f:
                models[r["run"]] = hashlib.sha256(f.read()).hexdigest()
    return models


class LoopbackCluster(object):
    """dask-scheduler and one dask-worker on 127.0.0.1 (free ports), killed with their process groups on exit."""

    def __init__(self, work):
        self.work, self.procs = work, []

    def __enter__(self):
        os.makedirs(self.work, exist_ok=True)
        sched = os.path.join(self.work, "scheduler.json")
        self.procs.append(self._start(["/usr/bin/dask-scheduler", "--host", "127.0.0.1", "--port", "0",
                                       "--no-dashboard", "--dashboard-address", "127.0.0.1:0", "--scheduler-file",
                                       sched], "scheduler.log"))
        t0 = time.time()
        while time.time() - t0 < 60:
            try:
                with open(sched) as f:
                    self.address = json.load(f)["address"]
                break
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        else:
            raise SystemExit("dask-scheduler did not start (see %s)" % self.work)
        self.procs.append(self._start(["/usr/bin/dask-worker", self.address, "--nthreads", "1", "--nworkers", "1",
                                       "--host", "127.0.0.1", "--no-dashboard", "--dashboard-address", "127.0.0.1:0",
                                       "--death-timeout", "60", "--local-directory", os.path.join(self.work, "w")],
                                      "worker.log"))
        return self

    def _start(self, cmd, log):
        # In this session, like the local cluster's workers: with autogroup scheduling, a new session would get
        # its own share of a busy machine and make the comparison unfair.
        return subprocess.Popen(cmd, stdout=open(os.path.join(self.work, log), "w"), stderr=subprocess.STDOUT)

    def cpu(self):
        return cpu_of_trees(self.procs)

    def __exit__(self, *exc):
        import psutil
        for p in reversed(self.procs):
            try:
                tree = psutil.Process(p.pid).children(recursive=True)
            except psutil.NoSuchProcess:
                tree = []
            for q in [p] + tree:
                with contextlib.suppress(ProcessLookupError, psutil.NoSuchProcess):
                    q.kill()
            p.wait()
            psutil.wait_procs(tree, timeout=10)


def cpu_now():
    """CPU seconds so far of this process, of the descendants it reaped and of its live descendants (with what
    they reaped): a local cluster's workers, a loopback cluster started here, the tools."""
    import psutil
    return cpu_self_and_children() + cpu_of_processes(psutil.Process().children(recursive=True))


def _sweep_file(work, name, seeds):
    path = os.path.join(work, name + ".yaml")
    with open(path, "w") as f:
        f.write("tool: train\ngrid: {seed: %s}\nfixed: {map: %s, episodes: 1}\n" % (list(seeds), TINY))
    return path


def measure_overhead(n, build_dir, work):
    """On a running cluster with one worker, after a warm-up sweep (imports, first connections): n runs."""
    import distributed
    os.makedirs(work)
    sweep = load_sweep(_sweep_file(work, "overhead", range(n)), build_dir)
    warm = load_sweep(_sweep_file(work, "warmup", range(n, n + 5)), build_dir, sweep.tools)
    out = {"runs": n, "command": "train --map test/fixtures/dqn/tiny.yaml --episodes 1 --seed S (S = 0..%d)" % (n - 1)}
    seq, seq_cpu, _ = one_by_one(sweep.runs, sweep, os.path.join(work, "seq"))
    out["one_by_one_s"], out["one_by_one_cpu_s"] = seq, seq_cpu
    for label in ("local", "loopback"):
        load0 = load()
        with contextlib.ExitStack() as stack:
            if label == "local":
                client = stack.enter_context(dask_client(None, 1))
            else:
                c = stack.enter_context(LoopbackCluster(os.path.join(work, "cluster_dir")))
                client = stack.enter_context(distributed.Client(c.address, timeout="60s"))
                client.wait_for_workers(1)
            run_sweep(warm, os.path.join(work, label + "_warmup"), client=client, progress=False,
                      cache_dir=os.path.join(work, label + "_cache"))
            c0 = cpu_now()
            s = run_sweep(sweep, os.path.join(work, label), client=client, progress=False,
                          cache_dir=os.path.join(work, label + "_cache"))
            cpu = cpu_now() - c0
        busy = s["loop_s"]
        out[label] = {"sweep_s": busy, "wall_s": s["wall_s"], "tool_s": s["tool_s"], "tool_cpu_s": s["tool_cpu_s"],
                      "cpu_s": cpu, "failed": s["failed"], "fresh_runs": s["fresh_runs"],
                      "overhead_ms_per_run": 1000.0 * (busy - seq) / n,
                      "overhead_vs_tool_time_ms_per_run": 1000.0 * (busy - s["tool_s"]) / n,
                      "runner_cpu_ms_per_run": 1000.0 * (cpu - s["tool_cpu_s"]) / n,
                      "load_before": load0, "load_after": load()}
    return out


def measure_speedup(sweep_file, only, workers, build_dir, work):
    os.makedirs(work)
    sweep = load_sweep(sweep_file, build_dir)
    runs = select(sweep, only)
    out = {"sweep": os.path.relpath(sweep_file, ROOT), "only": only or [], "runs": len(runs), "workers": workers}
    out["load_before_sequential"] = load()
    seq, seq_cpu, seq_models = one_by_one(runs, sweep, os.path.join(work, "seq"))
    out["one_by_one_s"], out["one_by_one_cpu_s"] = seq, seq_cpu
    out["load_before_sweep"] = load()
    c0 = cpu_self_and_children()
    t0 = time.time()
    s = run_sweep(sweep, os.path.join(work, "sweep"), runs, cache_dir=os.path.join(work, "cache"),
                  workers=workers, progress=False)
    out["sweep_s"] = time.time() - t0
    out["sweep_cpu_s"] = cpu_self_and_children() - c0
    out["sweep_tool_cpu_s"] = s["tool_cpu_s"]
    out["load_after"] = load()
    out["startup_s"] = s["startup_s"]
    out["failed"] = s["failed"]
    out["ratio"] = out["sweep_s"] / seq
    got = swept_models(os.path.join(work, "sweep"))
    out["models_identical"] = sum(1 for k, v in seq_models.items() if got.get(k) == v)
    out["models_compared"] = len(seq_models)
    return out


def _loads(v):
    return "/".join("%.2f" % x for x in v)


def markdown(res):
    cpu = machine.cpu_name()
    L = ["# Experiment runner benchmark", "",
         "Written by `bench/sweep_bench.py` (`make bench`) on %s; %s, %d logical CPUs. Load averages (1, 5, 15 min) "
         "are given beside every figure: above about 2 on this 2-core machine other work shared it, and wall times "
         "are then those of a busy machine, not of an idle one.%s CPU seconds (user + system, of every process "
         "involved) do not depend on the load and are given beside the wall times. Nothing here is asserted by "
         "`make test`." % (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), cpu, os.cpu_count() or 0,
                           " The kernel's autogroup scheduling is on: every session gets an equal share of a busy "
                           "machine, however many processes it runs, so on a shared machine two workers get no more "
                           "CPU than one run alone." if res.get("autogroup") else ""), ""]
    o = res.get("overhead")
    if o:
        L += ["## Runner overhead per run (target ≤ %.0f ms on loopback)" % TARGET_OVERHEAD_MS, "",
              "%d runs of `%s`: one after another as plain processes (%.2f s wall, %.2f s CPU), then as a sweep on one "
              "single-threaded worker of a cluster already up (after a 5-run warm-up sweep on it). Overhead per run = "
              "(sweep wall, first run to last result stored − the plain processes' wall) / %d; the next figure "
              "subtracts the tools' own wall time on the worker instead; runner CPU = (CPU of the caller, scheduler, "
              "worker and tools during the sweep, results and plots included − the tools' CPU) / %d."
              % (o["runs"], o["command"], o["one_by_one_s"], o["one_by_one_cpu_s"], o["runs"], o["runs"]), "",
              "| cluster | sweep s | overhead ms/run | vs. tool wall ms/run | runner CPU ms/run | target "
              "| load before → after |", "|---|---|---|---|---|---|---|"]
        for label, what in (("local", "LocalCluster (the default), 1 worker"),
                            ("loopback", "dask-scheduler + 1 dask-worker on 127.0.0.1")):
            x = o[label]
            L.append("| %s | %.2f | **%.1f** | %.1f | %.1f | %s | %s → %s |" % (
                what, x["sweep_s"], x["overhead_ms_per_run"], x["overhead_vs_tool_time_ms_per_run"],
                x["runner_cpu_ms_per_run"], "met" if x["overhead_ms_per_run"] <= TARGET_OVERHEAD_MS else "**missed**",
                _loads(x["load_before"]), _loads(x["load_after"])))
        L.append("")
    s = res.get("speedup")
    if s:
        L += ["## Speed-up of the local default (target: the DQN part of `make reproduce` in ≤ %.2f× the sequential "
              "wall time)" % TARGET_RATIO, "",
              "`%s`%s: %d runs, one after another as plain processes, then as one sweep on the local default with %d "
              "workers (fresh cache; the cluster's start-up, %.1f s, is included). Cores used = CPU s / wall s."
              % (s["sweep"], (" with `%s`" % " ".join("--only " + x for x in s["only"])) if s["only"] else "",
                 s["runs"], s["workers"], s["startup_s"]), "",
              "| | wall s | CPU s | cores used | load before → after |", "|---|---|---|---|---|",
              "| one after another | %.1f | %.1f | %.2f | %s → %s |" % (
                  s["one_by_one_s"], s["one_by_one_cpu_s"], s["one_by_one_cpu_s"] / s["one_by_one_s"],
                  _loads(s["load_before_sequential"]), _loads(s["load_before_sweep"])),
              "| sweep, %d workers | %.1f | %.1f (tools %.1f) | %.2f | %s → %s |" % (
                  s["workers"], s["sweep_s"], s["sweep_cpu_s"], s["sweep_tool_cpu_s"], s["sweep_cpu_s"] / s["sweep_s"],
                  _loads(s["load_before_sweep"]), _loads(s["load_after"])), "",
              "Ratio sweep / one after another: **%.3f** (target ≤ %.2f: %s). The sweep's models are byte-identical "
              "to the plain runs' for %d of %d runs." % (
                  s["ratio"], TARGET_RATIO, "met" if s["ratio"] <= TARGET_RATIO else "**missed**",
                  s["models_identical"], s["models_compared"]), ""]
        if s["only"]:
            L += ["This is a subset of the DQN part of `make reproduce`, not the whole of it.", ""]
    return "\n".join(L) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build-dir", default=os.environ.get("BUILD_DIR", os.path.join(ROOT, "build")))
    ap.add_argument("--overhead-runs", type=int, default=200)
    ap.add_argument("--skip-overhead", action="store_true")
    ap.add_argument("--skip-speedup", action="store_true")
    ap.add_argument("--sweep", default=os.path.join(ROOT, "tools", "reproduce", "dqn.yaml"))
    ap.add_argument("--only", action="append")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", help="also write the raw figures here")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "bench_sweep.md"))
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="sweep_bench_")
    res = {"autogroup": autogroup()}
    try:
        if not a.skip_overhead:
            sys.stderr.write("sweep_bench: overhead, %d runs\n" % a.overhead_runs)
            res["overhead"] = measure_overhead(a.overhead_runs, a.build_dir, os.path.join(work, "overhead"))
        if not a.skip_speedup:
            sys.stderr.write("sweep_bench: speed-up, %s %s\n" % (a.sweep, " ".join(a.only or [])))
            res["speedup"] = measure_speedup(a.sweep, a.only, a.workers, a.build_dir, os.path.join(work, "speedup"))
    except SweepError as e:
        raise SystemExit("sweep_bench: %s" % e)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if a.json:
        write_atomic(a.json, json.dumps(res, indent=1, sort_keys=True))
    write_atomic(a.out, markdown(res))
    print(json.dumps(res))


if __name__ == "__main__":
    main()

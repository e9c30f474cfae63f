"""A sweep on a Dask scheduler and two dask-worker processes started here on loopback (127.0.0.1, free ports);
one worker is killed while it runs a tool, and the sweep still ends with every result, identical to the tools run
one by one (docs/sweeps.md). The workers are plain dask-worker processes: they get the run code from the caller."""
import json
import os
import signal
import sys

import psutil
import pytest

from lifelong_nav.sweeps.spec import MAPS
from sweep_testing import (assert_same_as_tool, copy_map, private_tmp, results_by_run, run_tool,  # noqa: F401
                                start, stop, wait_for, write, SWEEP)


def _loopback_only(pids):
    """Every listening socket of these processes is on 127.0.0.1."""
    bad = []
    for pid in pids:
        try:
            conns = psutil.Process(pid).connections(kind="inet")
        except psutil.NoSuchProcess:
            continue
        bad += [c.laddr for c in conns if c.status == psutil.CONN_LISTEN and c.laddr.ip != "127.0.0.1"]
    return bad


def _tree(proc):
    try:
        p = psutil.Process(proc.pid)
        return [p] + p.children(recursive=True)
    except psutil.NoSuchProcess:
        return []


@pytest.fixture
def cluster(tmp_path, private_tmp):
    """dask-scheduler and two dask-workers on loopback; all killed (process groups) whatever the test does."""
    procs = []
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)  # the workers must not need this package
    try:
        sched_file = str(tmp_path / "scheduler.json")
        procs.append(start(["/usr/bin/dask-scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                            "--dashboard-address", "127.0.0.1:0", "--scheduler-file", sched_file],
                           tmp_path / "scheduler.log", env))

        def address():
            try:
                with open(sched_file) as f:
                    return json.load(f)["address"]
            except (OSError, ValueError, KeyError):
                return None
        addr = wait_for(address, 60, "the scheduler file")
        assert addr.startswith("tcp://127.0.0.1:")
        workers = []
        for name in ("a", "b"):
            workers.append(start(["/usr/bin/dask-worker", addr, "--name", name, "--nthreads", "1", "--nworkers", "1",
                                  "--host", "127.0.0.1", "--no-dashboard", "--dashboard-address", "127.0.0.1:0",
                                  "--death-timeout", "60", "--local-directory", str(tmp_path / ("w_" + name))],
                                 tmp_path / ("worker_%s.log" % name), env))
        procs += workers
        yield {"address": addr, "scheduler": procs[0], "workers": workers}
    finally:
        for p in reversed(procs):
            stop(p)


def test_loopback_cluster_with_a_worker_killed_mid_run(tmp_path, cluster, tool):
    house = copy_map(os.path.join(MAPS, "house.yaml"), tmp_path, "villa.yaml")
    seeds = list(range(8))
    sweep = write(tmp_path / "s.yaml", "tool: train\nname: \"villa_s{seed}\"\ngrid: {seed: %s}\n"
                  "fixed: {map: %s, profile: paper, episodes: 2200}\n" % (seeds, house))
    out = tmp_path / "out"
    proc = start([sys.executable, SWEEP, sweep, "--out", str(out), "--scheduler", cluster["address"], "--workers",
                  "2", "--no-progress"], tmp_path / "sweep.log")
    try:
        victim = cluster["workers"][0]
        running = wait_for(lambda: [p for p in _tree(victim) if p.name() == "train"], 120,
                           "worker a to run a tool")
        assert _loopback_only([p.pid for c in [cluster["scheduler"]] + cluster["workers"] + [proc]
                               for p in _tree(c)]) == []
        os.killpg(victim.pid, signal.SIGKILL)
        victim.wait()
        # Its tools die with it (the kernel delivers the parent-death signal a moment after the worker is gone).

        def alive(p):
            try:
                return p.is_running() and p.status() != psutil.STATUS_ZOMBIE
            except psutil.NoSuchProcess:
                return False
        wait_for(lambda: not any(alive(p) for p in running), 10, "the killed worker's tools to end")
        proc.wait(timeout=240)
    finally:
        stop(proc)
    with open(str(tmp_path / "sweep.log")) as f:
        log = f.read()
    assert proc.returncode == 0, log
    summary = json.loads(log.strip().splitlines()[-1])
    assert summary["runs"] == 8 and summary["failed"] == 0 and summary["fresh_runs"] == 8
    recs = results_by_run(out)
    assert {r["worker"] for r in recs.values()} - {None}   # the workers said who they are
    for s in seeds:
        stem = str(tmp_path / ("one_%d" % s))
        js = run_tool([tool("train"), "--map", house, "--profile", "paper", "--episodes", 2200, "--seed", s, "--out",
                       stem + ".model", "--log", stem + ".csv", "--curve", stem + "_eval.csv", "--quiet"])
        assert_same_as_tool(recs["villa_s%d" % s], js, stem + ".model", stem + ".csv", stem + "_eval.csv")

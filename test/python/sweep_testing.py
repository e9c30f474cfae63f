"""Helpers of the sweep tests (no test here): run the sweep CLI, run the tools one by one, compare their outputs."""
import csv
import io
import json
import os
import signal
import subprocess
import sys
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SWEEP = os.path.join(ROOT, "scripts", "sweep")
FIXTURES = os.path.join(ROOT, "test", "fixtures", "dqn")
# JSON fields that are timings or paths: they differ between any two runs of the same tool.
VOLATILE = {"wall_s", "env_steps_per_s", "updates_per_s", "map_file", "source_map_file", "source_model", "model",
            "log", "curve_file"}


@pytest.fixture(autouse=True)
def private_tmp(tmp_path, monkeypatch):
    """The sweeps' processes keep their temporary files (a killed worker's run, a killed cluster's scratch) in the
    test's own directory. Imported by the sweep test modules, it applies to each of their tests."""
    d = tmp_path / "tmp"
    d.mkdir()
    monkeypatch.setenv("TMPDIR", str(d))
    return d


def copy_map(src, dst_dir, name):
    """A map that is not in the repository: the fixture under another file name."""
    dst = os.path.join(str(dst_dir), name)
    with open(src) as f, open(dst, "w") as g:
        g.write(f.read())
    return dst


def write(path, text):
    with open(str(path), "w") as f:
        f.write(text)
    return str(path)


def start(cmd, log_path, env=None):
    """A process in its own session (its group is killed, with everything it started, by stop())."""
    log = open(str(log_path), "w")
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True, env=env, cwd=ROOT)


def stop(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def run_sweep(args, timeout=240):
    """(exit status, last stdout line as JSON or None, stderr) of the sweep CLI; its process group is always
    killed afterwards, so no scheduler or worker it started survives a failing test."""
    proc = subprocess.Popen([sys.executable, SWEEP] + [str(a) for a in args] + ["--no-progress"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True,
                            start_new_session=True, cwd=ROOT)
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        stop(proc)
    lines = out.strip().splitlines()
    try:
        summary = json.loads(lines[-1]) if lines else None
    except ValueError:
        summary = None
    return proc.returncode, summary, err


def run_tool(cmd, timeout=120):
    p = subprocess.run([str(c) for c in cmd], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       universal_newlines=True, timeout=timeout)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def stable_json(js):
    """The tool's JSON without timings and paths."""
    return {k: v for k, v in js.items() if k not in VOLATILE and not (k == "curve" and isinstance(v, str))}


def csv_without_wall(path):
    """A CSV's rows without its wall_s column (evaluation logs time themselves)."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def results_by_run(out_dir):
    with open(os.path.join(str(out_dir), "results.json")) as f:
        return {r["run"]: r for r in json.load(f)["runs"]}


def results_csv(out_dir):
    with open(os.path.join(str(out_dir), "results.csv")) as f:
        return list(csv.DictReader(io.StringIO(f.read())))


def assert_same_as_tool(record, json_line, model=None, log=None, curve=None):
    """A sweep run's outputs are bit-identical to the tool's (timings aside)."""
    assert record["status"] == "ok", record["error"]
    with open(os.path.join(os.path.dirname(record["stderr_file"]), record["run"] + ".json")) as f:
        swept = json.load(f)
    assert stable_json(swept) == stable_json(json_line)
    if model:
        assert read_bytes(record["files"]["out"]) == read_bytes(model)
    if log:
        assert read_bytes(record["files"]["log"]) == read_bytes(log)
    if curve:
        assert csv_without_wall(record["files"]["curve"]) == csv_without_wall(curve)


def wait_for(predicate, timeout, what):
    t0 = time.time()
    while time.time() - t0 < timeout:
        v = predicate()
        if v:
            return v
        time.sleep(0.005)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))

"""The experiment runner (lifelong_nav.sweeps, scripts/sweep; docs/sweeps.md) on a local Dask cluster:
same results as the tools run one by one, failures recorded, the cache keyed by build, options and inputs."""
import json
import os
import shutil
import signal
import sys

import pytest

from lifelong_nav.sweeps import SweepError
from lifelong_nav.sweeps.cache import run_key
from lifelong_nav.sweeps.spec import MAPS, load_sweep, select
from lifelong_nav.sweeps.tools import ROOT, ToolInfo, build_id, project_libraries
from lifelong_nav.sweeps.worker import execute_run
from sweep_testing import (FIXTURES, assert_same_as_tool, copy_map, private_tmp, read_bytes,  # noqa: F401
                                results_by_run, results_csv, run_sweep, run_tool, start, stop, wait_for, write)


@pytest.fixture
def maps(tmp_path):
    """Two maps that are not in the repository (the DQN fixtures under other names) and one that shares nodes
    with the first (for transfer)."""
    d = tmp_path / "maps"
    d.mkdir()
    a = copy_map(os.path.join(FIXTURES, "tiny.yaml"), d, "alpha.yaml")
    b = copy_map(os.path.join(FIXTURES, "other.yaml"), d, "beta.yaml")
    with open(a) as f:
        text = f.read()
    c = write(d / "alpha_more.yaml", text.replace("name: tiny", "name: tiny_more") +
              "  - {name: D4, kind: destination, x: 1.0, y: -2.0, parent: V3, branch: forward}\n")
    return {"alpha": a, "beta": b, "alpha_more": c}


def test_two_local_workers_give_the_tools_own_results(tmp_path, maps, tool):
    sweep = write(tmp_path / "s.yaml", """
stages:
  src:
    tool: train
    grid:
      map: [%(alpha)s, %(beta)s]
      profile: [fast, paper]
      seed: [0, 1]
    fixed: {episodes: 150}
  tl:
    tool: transfer
    name: "{variant}_s{seed}"
    grid:
      variant: [none, beta-decay]
      seed: [0, 1]
    fixed: {source-map: %(alpha)s, source-model: {from: src}, map: %(alpha_more)s, episodes: 120,
            warm-start: true, eval-every: 40}
  ev:
    tool: evaluate
    fixed: {map: %(alpha_more)s, model: {from: tl}}
""" % maps)
    # tl matches src on seed only: src has two maps and two profiles per seed, so this must be refused ...
    rc, _, err = run_sweep([sweep, "--out", tmp_path / "bad"])
    assert rc == 2 and "4 runs of stage 'src' match" in err and "tl" in err
    # ... until the source runs are the alpha/fast ones.
    text = open(sweep).read().replace("source-model: {from: src}", "source-model: {from: alpha_fast}")
    text = text.replace("  tl:\n", "  alpha_fast:\n    tool: train\n    grid: {seed: [0, 1]}\n"
                        "    fixed: {map: %s, profile: fast, episodes: 150}\n  tl:\n" % maps["alpha"])
    write(sweep, text)
    out = tmp_path / "out"
    rc, summary, err = run_sweep([sweep, "--out", out, "--workers", "2"])
    assert rc == 0, err
    assert summary["runs"] == 8 + 2 + 4 + 4 and summary["failed"] == 0
    assert summary["results"] == str(out / "results.csv") and os.path.exists(str(out / "summary.csv"))
    assert any(p.endswith(".png") for p in summary["plots"])
    recs = results_by_run(out)
    # alpha_fast runs are the same runs as src's alpha/fast ones: one key, one execution.
    assert recs["alpha_fast_seed-0"]["key"] == recs["src_map-alpha_profile-fast_seed-0"]["key"]

    one = tmp_path / "one_by_one"
    one.mkdir()
    for m in ("alpha", "beta"):
        for profile in ("fast", "paper"):
            for seed in (0, 1):
                stem = str(one / ("%s_%s_%d" % (m, profile, seed)))
                js = run_tool([tool("train"), "--map", maps[m], "--profile", profile, "--seed", seed, "--episodes",
                               150, "--out", stem + ".model", "--log", stem + ".csv", "--curve", stem + "_eval.csv",
                               "--quiet"])
                rec = recs["src_map-%s_profile-%s_seed-%d" % (m, profile, seed)]
                assert_same_as_tool(rec, js, stem + ".model", stem + ".csv", stem + "_eval.csv")
    for variant in ("none", "beta-decay"):
        for seed in (0, 1):
            stem = str(one / ("%s_%d" % (variant, seed)))
            js = run_tool([tool("transfer"), "--source-map", maps["alpha"], "--source-model",
                           str(one / ("alpha_fast_%d.model" % seed)), "--map", maps["alpha_more"], "--variant",
                           variant, "--seed", seed, "--episodes", 120, "--warm-start", 1, "--eval-every", 40,
                           "--out", stem + ".model", "--log", stem + ".csv", "--curve", stem + "_eval.csv", "--quiet"])
            assert_same_as_tool(recs["%s_s%d" % (variant, seed)], js, stem + ".model", stem + ".csv",
                                stem + "_eval.csv")
            ev = run_tool([tool("evaluate"), "--map", maps["alpha_more"], "--model", stem + ".model"])
            rec = recs["ev_variant-%s_seed-%d" % (variant, seed)]
            assert rec["grid"] == {"variant": variant, "seed": seed}
            assert_same_as_tool(rec, ev)

    rows = results_csv(out)
    header = list(rows[0])
    assert header[:3] == ["map", "profile", "seed"] and header[3:9] == [
        "variant", "test_success_rate", "optimal_path_rate", "episodes", "env_steps", "wall_s"]
    row = [r for r in rows if r["run"] == "src_map-beta_profile-paper_seed-1"][0]
    assert (row["map"], row["profile"], row["seed"], row["status"]) == (maps["beta"], "paper", "1", "ok")
    assert float(row["test_success_rate"]) == recs[row["run"]]["json"]["test_success_rate"]
    assert row["json.map"] == "other" and row["map_file"] == maps["beta"]

    # A second run reuses every result; nothing is executed.
    rc, again, err = run_sweep([sweep, "--out", out, "--workers", "1"])
    assert rc == 0 and again["cached"] == again["runs"] == summary["runs"] and again["fresh_runs"] == 0, err
    assert results_by_run(out)["none_s1"]["json"] == recs["none_s1"]["json"]


def test_failures_are_recorded_and_the_cache_follows_inputs_and_options(tmp_path, maps):
    sweep = write(tmp_path / "s.yaml", """
tool: train
name: "{map}_{fixed-goal}_s{seed}"
grid:
  map: [alpha]
  fixed-goal: [D1, NOPE]
  seed: [0, 1]
fixed: {episodes: 60}
""".replace("alpha", maps["alpha"]))
    text = open(sweep).read()
    write(sweep, text.replace('"{map}_', '"a_'))
    out = tmp_path / "out"
    rc, summary, err = run_sweep([sweep, "--out", out, "--workers", "1"])
    assert rc == 1 and summary["runs"] == 4 and summary["failed"] == 2
    assert "2 of 4 runs failed" in err
    recs = results_by_run(out)
    bad = recs["a_NOPE_s0"]
    assert bad["status"] == "failed" and bad["error"].startswith("exit 2:") and "NOPE" in bad["error"]
    with open(bad["stderr_file"]) as f:
        stderr = f.read()
    assert "NOPE" in stderr and "lifelong_nav_run_" not in stderr      # the worker's temporary paths are gone
    assert recs["a_D1_s1"]["status"] == "ok"
    row = [r for r in results_csv(out) if r["run"] == "a_NOPE_s1"][0]
    assert row["status"] == "failed" and "NOPE" in row["error"] and row["test_success_rate"] == ""

    # Finished runs are reused, failed ones are tried again.
    rc, again, _ = run_sweep([sweep, "--out", out, "--workers", "1"])
    assert rc == 1 and again["cached"] == 2 and again["fresh_runs"] == 0 and again["failed"] == 2

    # A changed input (a node moved: same fingerprint, other bytes) reruns; its result is the fresh one.
    with open(maps["alpha"]) as f:
        text = f.read()
    write(maps["alpha"], text.replace("x: 3.0, y: 0.0", "x: 3.5, y: 0.0"))
    rc, changed, _ = run_sweep([sweep, "--out", out, "--workers", "1", "--only", "fixed-goal=D1"])
    assert rc == 0 and changed["runs"] == 2 and changed["cached"] == 0 and changed["fresh_runs"] == 2
    assert results_by_run(out)["a_D1_s0"]["key"] != recs["a_D1_s0"]["key"]
    # Another option value is another run.
    write(sweep, open(sweep).read().replace("episodes: 60", "episodes: 61"))
    rc, changed, _ = run_sweep([sweep, "--out", out, "--workers", "1", "--only", "fixed-goal=D1", "--only", "seed=0"])
    assert rc == 0 and changed["runs"] == 1 and changed["cached"] == 0
    assert results_by_run(out)["a_D1_s0"]["json"]["episodes"] == 61


def test_an_interrupted_sweep_resumes_where_it_stopped(tmp_path):
    house = copy_map(os.path.join(MAPS, "house.yaml"), tmp_path, "flat.yaml")
    sweep = write(tmp_path / "s.yaml", "tool: train\ngrid: {seed: [0, 1, 2, 3, 4, 5, 6, 7]}\n"
                  "fixed: {map: %s, profile: paper}\n" % house)
    out = tmp_path / "out"
    cache = tmp_path / "cache"
    proc = start([sys.executable, os.path.join(ROOT, "scripts", "sweep"), sweep, "--out", str(out), "--cache",
                  str(cache), "--workers", "1", "--no-progress"], tmp_path / "first.log")
    try:
        def finished():
            return [p for p, _, files in os.walk(str(cache)) if "record.json" in files]
        done_before = wait_for(lambda: len(finished()) >= 2 and finished(), 120, "two finished runs")
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        stop(proc)
    assert proc.returncode != 0
    kept = len(finished())
    assert 2 <= len(done_before) <= kept < 8
    rc, summary, err = run_sweep([sweep, "--out", out, "--cache", cache, "--workers", "1"])
    assert rc == 0, err
    assert summary["runs"] == 8 and summary["cached"] == kept and summary["fresh_runs"] == 8 - kept
    assert all(r["status"] == "ok" for r in results_by_run(out).values())


BAD = {
    "unknown map": ("tool: train\ngrid: {map: [house, no_such_map]}\n", "unknown map 'no_such_map'"),
    "unknown option": ("tool: train\ngrid: {seed: [0]}\nfixed: {map: house, epsilon-speed: 3}\n",
                       "unknown option 'epsilon-speed'"),
    "empty grid": ("tool: train\ngrid: {}\nfixed: {map: house}\n", "empty grid"),
    "empty grid list": ("tool: train\ngrid: {seed: []}\nfixed: {map: house}\n", "grid key 'seed'"),
    "no grid": ("tool: train\nfixed: {map: house}\n", "empty grid"),
    "unknown tool": ("tool: trian\ngrid: {seed: [0]}\n", "tool must be one of"),
    "runner option": ("tool: train\ngrid: {seed: [0]}\nfixed: {map: house, out: /tmp/x.model}\n",
                      "option 'out' is set by the runner"),
    "option twice": ("tool: train\ngrid: {seed: [0]}\nfixed: {map: house, seed: 1}\n",
                     "option 'seed' is set by both grid and fixed"),
    "not a map": ("tool: train\ngrid: {map: [house_world]}\n", "map 'house_world' is not a valid map"),
    "unknown stage": ("stages:\n  a: {tool: evaluate, grid: {map: [house]}, fixed: {model: {from: b}}}\n",
                      "give {from: STAGE}"),
    "not yaml": ("tool: [train\n", "cannot read the sweep file"),
    "map from a stage": ("stages:\n  a: {tool: train, grid: {seed: [0]}, fixed: {map: house}}\n"
                         "  b: {tool: evaluate, fixed: {map: {from: a}, model: x.model}}\n",
                         "only source-model or model can come {from: STAGE}"),
    "no match": ("stages:\n  a: {tool: train, grid: {seed: [0]}, fixed: {map: house}}\n"
                 "  b: {tool: evaluate, grid: {seed: [{name: 1}]}, fixed: {map: house, model: {from: a}}}\n",
                 "0 runs of stage 'a' match {'seed': '1'}"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_sweep_file_exits_2_naming_the_fault(tmp_path, case):
    text, message = BAD[case]
    path = write(tmp_path / "bad.yaml", text)
    rc, summary, err = run_sweep([path, "--out", tmp_path / "out"], timeout=60)
    assert rc == 2 and summary is None
    assert err.startswith("sweep: %s" % path) and message in err, err
    assert not os.path.exists(str(tmp_path / "out"))


def test_only_selects_runs_and_the_upstream_runs_they_need(tmp_path):
    path = write(tmp_path / "s.yaml", """
stages:
  src: {tool: train, grid: {seed: [0, 1, 2]}, fixed: {map: house, profile: fast}}
  tl:
    tool: transfer
    grid:
      config: [{name: plain, variant: none}, {name: warm, variant: beta-decay, warm-start: true}]
      seed: [0, 1, 2]
    fixed: {source-map: house, source-model: {from: src}, map: house_obstacle}
""")
    sweep = load_sweep(path)
    assert [r.name for r in sweep.runs][:4] == ["src_seed-0", "src_seed-1", "src_seed-2", "tl_config-plain_seed-0"]
    warm1 = [r for r in sweep.runs if r.name == "tl_config-warm_seed-1"][0]
    assert warm1.options["variant"] == "beta-decay" and warm1.options["warm-start"] == "1"  # flags are 0|1
    assert warm1.deps["source-model"].name == "src_seed-1" and warm1.depth == 2
    assert warm1.inputs["map"]["path"] == os.path.join(MAPS, "house_obstacle.yaml")
    chosen = select(sweep, ["stage=tl", "config=warm", "seed=1,2"])
    assert sorted(r.name for r in chosen) == ["src_seed-1", "src_seed-2", "tl_config-warm_seed-1",
                                              "tl_config-warm_seed-2"]
    with pytest.raises(SweepError, match="'variant' is not a grid key"):
        select(sweep, ["variant=none"])


def test_the_key_follows_build_options_and_input_contents(tmp_path, tool):
    train = tool("train")
    bid = build_id(train)
    libs = [os.path.basename(p) for p in project_libraries(train)]
    assert "liblifelong_nav_dqn.so" in libs and "liblifelong_nav_core.so" in libs
    key = run_key("train", bid, {"seed": "0", "map": {"input": "map"}}, {"map": "aa"})
    assert key == run_key("train", bid, {"map": {"input": "map"}, "seed": "0"}, {"map": "aa"})
    assert key != run_key("train", bid, {"seed": "1", "map": {"input": "map"}}, {"map": "aa"})
    assert key != run_key("train", bid, {"seed": "0", "map": {"input": "map"}}, {"map": "ab"})
    assert key != run_key("transfer", bid, {"seed": "0", "map": {"input": "map"}}, {"map": "aa"})
    # A rebuilt library is another build, even with the same tool binary.
    devel = tmp_path / "devel" / "lib"
    (devel / "lifelong_nav").mkdir(parents=True)
    shutil.copy(train, str(devel / "lifelong_nav" / "train"))
    for lib in project_libraries(train):
        shutil.copy(lib, str(devel))
    copy = str(devel / "lifelong_nav" / "train")
    assert build_id(copy) == bid
    with open(str(devel / "liblifelong_nav_core.so"), "ab") as f:
        f.write(b"\0")
    assert build_id(copy) != bid
    assert read_bytes(copy) == read_bytes(train)


def test_a_worker_with_another_build_refuses_the_run(tmp_path, tool):
    payload = {"tool": "train", "tool_path": tool("train"), "build_id": "0" * 64, "key": "k", "topic": None,
               "options": [], "inputs": {}, "outputs": [], "nice": 0, "quiet": True}
    out = execute_run(payload)
    assert out["status"] == "failed" and "another build" in out["error"]
    out = execute_run(dict(payload, tool="no_such_tool", tool_path=str(tmp_path / "no_such_tool")))
    assert out["status"] == "failed" and "no 'no_such_tool' tool" in out["error"]


def test_results_json_and_csv_name_every_grid_key(tmp_path, maps):
    path = write(tmp_path / "s.yaml", "tool: train\ngrid:\n  map: [%s]\n  seed: [3]\n  "
                 "knobs: [{name: small, hidden: 8, batch: 16}]\nfixed: {episodes: 30}\n" % maps["alpha"])
    rc, summary, err = run_sweep([path, "--out", tmp_path / "out", "--workers", "1"])
    assert rc == 0, err
    row = results_csv(tmp_path / "out")[0]
    got = (row["map"], row["seed"], row["knobs"], row["hidden"], row["batch_size"])
    assert got == (maps["alpha"], "3", "small", "8", "16")
    with open(str(tmp_path / "out" / "summary.csv")) as f:
        lines = f.read().splitlines()
    assert lines[0].startswith("stage,map,knobs,runs,failed,test_success_rate_mean,test_success_rate_lo")
    assert lines[1].startswith("train,%s,small,1,0," % maps["alpha"])
    js = json.load(open(str(tmp_path / "out" / "runs" / (row["run"] + ".json"))))
    assert js["map_file"] == maps["alpha"] and js["model"] == row["model_file"]


def test_option_names_and_flags_come_from_the_tools_help(build_dir):
    train = ToolInfo("train", build_dir)
    transfer = ToolInfo("transfer", build_dir)
    assert {"map", "seed", "episodes", "explore-safe", "fixed-goal", "double-dqn"} <= train.options
    assert "double-dqn" not in train.flags and "quiet" in train.flags
    assert "quiet" in transfer.flags  # the 0|1 options take a value (true/false in a sweep become 1/0)
    assert {"warm-start", "epsilon-from-beta", "match-position"} <= transfer.options - transfer.flags
    assert {"source-map", "source-model", "variant", "beta0-from"} <= transfer.options - transfer.flags

"""bench/bench_report.py turns the bench's JSON into docs/bench.md: the target rows must follow the figures."""
import json
import os
import subprocess
import sys

import pytest

THROUGHPUT = {"network": "126-190-190-4", "states": 108, "goals": 18, "batch": 32, "paper_updates_per_s": 9000.0,
              "fast_rule_batch32_updates_per_s": 9500.0, "fast_updates_per_s": 5000.0, "fast_batch": 64,
              "dense_reference_updates_per_s": 4000.0, "sgemm_190x190x32_gflops": 100.0, "fma_peak_gflops": 200.0,
              "paper_update_gflops": 80.0, "training_loop_env_steps_per_s": 8500.0,
              "training_loop_updates_per_s": 8490.0, "seconds_per_measurement": 1, "rate_statistic": "best"}


def run_json(m, profile, seed, success, episodes, wall, steps):
    return {"test_success_rate": success, "optimal_path_rate": success, "pairs": 10, "episodes": episodes,
            "env_steps": steps, "updates": steps, "wall_s": wall, "env_steps_per_s": steps / wall,
            "profile": profile, "seed": seed, "map": m}


def write(path, obj):
    with open(path, "w") as f:
        f.write("progress lines are ignored\n" + json.dumps(obj) + "\n")


@pytest.fixture
def report(tmp_path, repo_root):
    def make(cli_rates, update_rate=9000.0, maze_paper=(1.0, 1.0, 0.95)):
        d = tmp_path / "bench"
        d.mkdir(exist_ok=True)
        t = dict(THROUGHPUT, paper_updates_per_s=update_rate)
        write(str(d / "throughput.json"), t)
        for s, rate in enumerate(cli_rates):
            write(str(d / ("cli_paper_maze_s%d.json" % s)), run_json("maze", "paper", s, 0.9, 14000, 10.0, 10.0 * rate))
        for s in range(5):
            write(str(d / ("fast_maze_s%d.json" % s)), run_json("maze", "fast", s, 1.0, 2000, 5.0 + s, 20000))
        for s, success in enumerate(maze_paper):
            write(str(d / ("paper_maze_s%d.json" % s)), run_json("maze", "paper", s, success, 56000, 60.0, 380000))
            with open(str(d / ("paper_maze_s%d_eval.csv" % s)), "w") as f:
                f.write("episode,test_success_rate,optimal_path_rate,wall_s\n2000,0.5,0.5,2.0\n56000,%g,%g,60.0\n"
                        % (success, success))
        out = tmp_path / "bench.md"
        subprocess.run([sys.executable, os.path.join(repo_root, "bench", "bench_report.py"), "--dir", str(d),
                        "--out", str(out)], check=True)
        return out.read_text()
    return make


def target_row(md, prefix):
    rows = [line for line in md.splitlines() if line.startswith("| " + prefix)]
    assert len(rows) == 1, rows
    return rows[0]


def test_cli_throughput_target_uses_the_median_of_the_runs(report):
    md = report([7000.0, 8100.0, 9000.0])
    row = target_row(md, "≥ 8000 env steps/s")
    assert "8100 (7000, 9000)" in row and row.endswith("| yes |")
    assert "| 0 | 70000 | 10.00 | **7000** |" in md
    row = target_row(report([7000.0, 7900.0, 9000.0]), "≥ 8000 env steps/s")
    assert "7900" in row and row.endswith("| no |")


def test_update_rate_and_paper_targets_follow_the_figures(report):
    md = report([8500.0] * 3, update_rate=7999.0, maze_paper=(1.0, 0.99, 0.983))
    assert target_row(md, "≥ 8000 updates/s").endswith("| 7999 | no |")
    assert target_row(md, "paper: maze").endswith("| yes |")
    md = report([8500.0] * 3, update_rate=8000.0, maze_paper=(1.0, 0.98, 1.0))
    assert target_row(md, "≥ 8000 updates/s").endswith("| 8000 | yes |")
    assert target_row(md, "paper: maze").endswith("| no |")
    assert "200 GFLOP/s" in md

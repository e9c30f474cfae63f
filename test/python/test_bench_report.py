"""bench/bench_report.py turns the bench's JSON into docs/bench.md: the target rows must follow the figures."""
import json
import os
import subprocess
import sys

import pytest

# One dqn_bench JSON (a build with kernels); the report reads one per build (throughput_<build>.json).
THROUGHPUT = {"build": "-march=native; Eigen 3.4.0, SIMD AVX512 AVX2 FMA; hand kernels: affine,adam",
              "hand_kernels": "affine,adam", "eigen_simd": "AVX512 AVX2 FMA", "network": "126-190-190-4",
              "states": 108, "goals": 18, "batch": 32, "paper_updates_per_s": 9000.0,
              "paper_updates_per_cpu_s": 9100.0, "paper_updates_per_s_eigen_only": 7000.0,
              "paper_updates_per_cpu_s_eigen_only": 7100.0,
              "paper_updates_per_s_without_kernel": {"affine": 8000.0, "adam": 8500.0},
              "paper_updates_per_cpu_s_without_kernel": {"affine": 8100.0, "adam": 8600.0},
              "fast_rule_batch32_updates_per_s": 9500.0, "fast_rule_batch32_updates_per_cpu_s": 9600.0,
              "fast_updates_per_s": 5000.0, "fast_updates_per_cpu_s": 5100.0, "fast_batch": 64,
              "dense_reference_updates_per_s": 4000.0, "dense_reference_updates_per_cpu_s": 4100.0,
              "sgemm_update_shapes_gflops": 90.0, "sgemm_update_shapes_cpu_gflops": 91.0,
              "sgemm_190x190x32_gflops": 100.0, "sgemm_190x190x32_cpu_gflops": 101.0, "packet_peak_gflops": 200.0,
              "packet_peak_cpu_gflops": 201.0, "paper_update_gflops": 80.0, "paper_update_cpu_gflops": 81.0,
              "training_loop_env_steps_per_s": 8500.0, "training_loop_updates_per_s": 8490.0,
              "load_average_start": 1.0, "load_average_end": 1.1, "seconds_per_measurement": 1,
              "rate_statistic": "best",
              "rollout": {"map": "hospital", "model": "m", "hidden": 128, "pairs": 784, "successes": 784,
                          "steps_per_rollout": 6.5, "us_per_rollout": 4.0, "us_per_step": 0.6,
                          "cpu_us_per_rollout": 3.9, "us_per_rollout_eigen": 7.0, "us_per_step_eigen": 1.1,
                          "cpu_us_per_rollout_eigen": 6.9}}


def run_json(m, profile, seed, success, episodes, wall, steps):
    return {"test_success_rate": success, "optimal_path_rate": success, "pairs": 10, "episodes": episodes,
            "env_steps": steps, "updates": steps, "wall_s": wall, "env_steps_per_s": steps / wall,
            "profile": profile, "seed": seed, "map": m}


def write(path, obj):
    with open(path, "w") as f:
        f.write("progress lines are ignored\n" + json.dumps(obj) + "\n")


@pytest.fixture
def report(tmp_path, repo_root):
    def make(cli_rates, update_rate=9000.0, maze_paper=(1.0, 1.0, 0.95), baseline_rate=900.0):
        d = tmp_path / "bench"
        d.mkdir(exist_ok=True)
        write(str(d / "throughput_native.json"), dict(THROUGHPUT, paper_updates_per_s=update_rate))
        write(str(d / "throughput_baseline.json"), dict(
            THROUGHPUT, paper_updates_per_s=baseline_rate, hand_kernels="none", eigen_simd="SSE2",
            paper_updates_per_s_without_kernel={}, paper_updates_per_cpu_s_without_kernel={}))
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
    md = report([8500.0] * 3, update_rate=9999.0, maze_paper=(1.0, 0.99, 0.983), baseline_rate=799.0)
    assert target_row(md, "native build: ≥ 10000 updates/s").endswith("| 9999 (by CPU time 9100) | no |")
    assert target_row(md, "x86-64 baseline build: ≥ 800 updates/s").endswith("| 799 (by CPU time 9100) | no |")
    assert target_row(md, "paper: maze").endswith("| yes |")
    md = report([8500.0] * 3, update_rate=10000.0, maze_paper=(1.0, 0.98, 1.0), baseline_rate=800.0)
    assert target_row(md, "native build: ≥ 10000 updates/s").endswith("| 10000 (by CPU time 9100) | yes |")
    assert target_row(md, "x86-64 baseline build: ≥ 800 updates/s").endswith("| yes |")
    assert target_row(md, "paper: maze").endswith("| no |")
    assert "x86-64-v3" not in target_row(md, "native build")  # no v3 JSON: no v3 column or row
    assert "(200 (201) GFLOP/s with AVX512 AVX2 FMA, Eigen's widest packet" in md  # the native JSON's eigen_simd


def test_kernel_margins_and_rollout_follow_the_figures(report):
    md = report([8500.0] * 3, update_rate=9000.0)
    # 9000 with every kernel, 8000 without affine: +12 %; 7000 on the Eigen twins alone: +29 %.
    assert target_row(md, "affine").endswith("| 8000 (8100) | +12 % (+12 %) |")
    assert "| all of them | | 7000 (7100), Eigen twins alone | +29 % (+28 %) |" in md
    assert target_row(md, "predict").endswith("| +75 % (+77 %) |")
    assert "| native | 4.00 (3.90) | 0.60 | 7.00 (6.90) |" in md

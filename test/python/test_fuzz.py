"""libFuzzer targets of the map, world and model loaders (test/fuzz/, cmake/fuzz.cmake): every kept regression input
runs clean, and each target fuzzes for a few seconds from the seed corpora. `make bench` runs them far longer
(bench/run_fuzz.sh). A finding fails the test with the artifact's path; keep it in test/fuzz/regressions/<target>/."""
import os
import shutil
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SECONDS = 8  # per target in make test
# Mutating inputs of at most 4 KiB runs ~60x more executions per second than the 80 KiB of the largest seeds; the
# large classes (deep nesting, long names) stay covered: seeds are cut to this length, and the corpus test runs
# them whole.
MAX_LEN = 4096
SEEDS = {
    "map": ["test/hostile/maps", "test/fixtures/maps", "test/fixtures/dqn", "maps", "maps/lifelong"],
    "world": ["test/hostile/worlds", "test/fixtures/worlds", "test/fixtures/worlds/invalid", "maps"],
    "model": ["test/hostile/models", "test/fuzz/seeds/model"],
}


def binary(build_dir, target):
    path = os.path.join(build_dir, "fuzz", "fuzz_" + target)
    assert os.access(path, os.X_OK), "%s is not built (clang-14 and libclang-rt-14-dev, then make build)" % path
    return path


def regressions(target):
    d = os.path.join(ROOT, "test", "fuzz", "regressions", target)
    return sorted(os.path.join(d, f) for f in os.listdir(d)) if os.path.isdir(d) else []


def run(cmd, cwd, timeout):
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace", timeout=timeout)
    return p.returncode, p.stderr


@pytest.mark.parametrize("target", sorted(SEEDS))
def test_fuzz_regression_inputs_run_clean(build_dir, tmp_path, target):
    files = regressions(target)
    if not files:
        pytest.skip("no regression input kept for %s" % target)
    rc, log = run([binary(build_dir, target), "-rss_limit_mb=2048", "-timeout=20"] + files, str(tmp_path), 300)
    assert rc == 0, log[-3000:]


@pytest.mark.parametrize("target", sorted(SEEDS))
def test_fuzz_target_finds_nothing_in_a_short_run(build_dir, tmp_path, target):
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    seeds = [os.path.join(ROOT, s) for s in SEEDS[target]]
    cmd = [binary(build_dir, target), "-max_total_time=%d" % SECONDS, "-max_len=%d" % MAX_LEN, "-rss_limit_mb=2048",
           "-timeout=20",
           "-artifact_prefix=%s/" % tmp_path, "-print_final_stats=1", str(corpus)] + seeds
    rc, log = run(cmd, str(tmp_path), SECONDS + 240)
    found = [f for f in os.listdir(str(tmp_path)) if f.startswith(("crash-", "leak-", "timeout-", "oom-"))]
    if rc != 0 or found:
        keep = os.path.join(os.environ.get("LN_BUILD_DIR", "/tmp"), "fuzz_findings", target)
        os.makedirs(keep, exist_ok=True)
        for f in found:
            shutil.copy(str(tmp_path / f), keep)
        pytest.fail("fuzz_%s found %s (copied to %s; keep it in test/fuzz/regressions/%s/):\n%s"
                    % (target, found, keep, target, log[-3000:]))
    assert "stat::number_of_executed_units" in log, log[-2000:]

"""Unit tests of lifelong_nav.transfer_metrics on small synthetic maps and CSVs (values worked out by hand)."""

import json
import math
import os
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "src"))

from lifelong_nav import _core  # noqa: E402
from lifelong_nav import transfer_metrics as tm  # noqa: E402
from lifelong_nav.topomap import MapError, from_yaml  # noqa: E402

SOURCE_MAP = """name: small
nodes:
  - {name: Home, kind: home, x: 0.0, y: 0.0}
  - {name: V1, kind: waypoint, x: 1.0, y: 0.0, parent: Home, branch: forward}
  - {name: D1, kind: destination, x: 1.0, y: 1.0, parent: V1, branch: left}
  - {name: D2, kind: destination, x: 2.0, y: 0.0, parent: V1, branch: forward}
"""

# V1 renamed to W1 (same place), D2 moved under a new detour node X1, new destination D3.
TARGET_MAP = """name: small_changed
nodes:
  - {name: Home, kind: home, x: 0.0, y: 0.0}
  - {name: W1, kind: waypoint, x: 1.01, y: 0.0, parent: Home, branch: forward}
  - {name: D1, kind: destination, x: 1.0, y: 1.0, parent: W1, branch: left}
  - {name: X1, kind: waypoint, x: 1.0, y: -1.0, parent: W1, branch: right}
  - {name: D2, kind: destination, x: 2.0, y: -1.0, parent: X1, branch: left}
  - {name: D3, kind: destination, x: 5.0, y: 5.0, parent: X1, branch: forward}
"""


@pytest.fixture
def maps(tmp_path):
    s = tmp_path / "source.yaml"
    t = tmp_path / "target.yaml"
    s.write_text(SOURCE_MAP)
    t.write_text(TARGET_MAP)
    return str(s), str(t)


# The trainer's CSV headers (docs/transfer.md), for the synthetic runs below.
TRAINING_COLUMNS = ("episode", "epsilon", "beta", "reward", "success", "steps",
                    "choice_experience", "choice_explore", "choice_exploit")
EVALUATION_COLUMNS = ("episode", "test_success_rate", "optimal_path_rate")


def write_csv(path, header, rows):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(str(v) for v in r) + "\n")
    return str(path)


def test_metrics_are_the_cores_with_its_defaults():
    """One implementation: the Python names are the binding's functions and the transfer run's defaults."""
    assert (tm.DEFAULT_THRESHOLD, tm.DEFAULT_WINDOW, tm.DEFAULT_POSITION_TOLERANCE) == (0.425, 100, 0.05)
    s = [0] + [1] * 42 + [0] * 57 + [1]
    assert tm.time_to_threshold(s) == _core.time_to_threshold(s) == 101
    assert tm.jumpstart(s) == _core.jumpstart(s)


def test_beta0_by_name_counts_u(maps):
    # target states: Home W1 D1 X1 D2 D3 U (7); shared by name: Home D1 D2 U (4)
    assert tm.beta0(*maps) == pytest.approx(4.0 / 7.0)
    assert tm.match_states(*maps) == {"Home": "Home", "D1": "D1", "D2": "D2", "U": "U"}


def test_beta0_by_position_matches_renamed_node(maps):
    # W1 is 0.01 m from V1 -> matched; X1 and D3 are far from every unmatched source node.
    mapping = tm.match_states(maps[0], maps[1], by_position=True)
    assert mapping["W1"] == "V1"
    assert tm.beta0(maps[0], maps[1], by_position=True) == pytest.approx(5.0 / 7.0)
    # Outside the tolerance, nothing more is matched.
    assert tm.beta0(maps[0], maps[1], by_position=True, tolerance=0.001) == pytest.approx(4.0 / 7.0)


def test_beta0_identical_maps_is_one(maps):
    assert tm.beta0(maps[0], maps[0]) == 1.0


def test_beta0_accepts_loaded_maps():
    assert tm.beta0(from_yaml(SOURCE_MAP, "src"), from_yaml(TARGET_MAP, "tgt")) == pytest.approx(4.0 / 7.0)


def test_beta0_house_obstacle_if_shipped():
    house = os.path.join(ROOT, "maps", "house.yaml")
    obstacle = os.path.join(ROOT, "maps", "house_obstacle.yaml")
    if not (os.path.exists(house) and os.path.exists(obstacle)):
        pytest.skip("maps/house.yaml or maps/house_obstacle.yaml not shipped yet")
    assert tm.beta0(house, obstacle) == pytest.approx(15.0 / 19.0)


def test_bad_map_files_are_refused_with_the_file_name(tmp_path, maps):
    bad = tmp_path / "bad.yaml"
    bad.write_text("nodes: [\n")
    with pytest.raises(MapError, match="bad.yaml"):
        tm.beta0(maps[0], str(bad))
    dup = tmp_path / "dup.yaml"
    dup.write_text("nodes:\n  - {name: A, kind: home, x: 0, y: 0}\n  - {name: A, kind: destination, x: 1, y: 0}\n")
    with pytest.raises(MapError, match="node 'A': duplicate name"):
        tm.beta0(str(dup), maps[1])
    with pytest.raises(MapError, match="missing.yaml: cannot open map file"):
        tm.match_states(maps[0], str(tmp_path / "missing.yaml"))


def test_moving_success_partial_then_full_window():
    assert tm.moving_success([1, 0, 1, 1], window=2) == [1.0, 0.5, 0.5, 1.0]
    assert tm.moving_success([0, 1, 1], window=5) == [0.0, 0.5, pytest.approx(2.0 / 3.0)]
    assert tm.moving_success([1.0, 0.0], window=1) == [1.0, 0.0]  # the CSV reader's floats
    with pytest.raises(tm.TransferMetricsError, match="episode 2 must be 0 or 1"):
        tm.moving_success([1, 0.5])


def test_jumpstart_is_mean_of_first_window():
    s = [1] * 30 + [0] * 70 + [1] * 100
    assert tm.jumpstart(s) == pytest.approx(0.30)
    assert tm.jumpstart([1, 0, 0, 0], window=100) == pytest.approx(0.25)
    assert tm.jumpstart([]) is None


def test_time_to_threshold_needs_a_full_window():
    # window 4, threshold 0.5: windows ending at episode 4: [1,1,0,0] = 0.5 -> episode 4
    assert tm.time_to_threshold([1, 1, 0, 0, 0, 0], threshold=0.5, window=4) == 4
    # the lucky first episode alone does not count: windows [1,0,0,0]=.25, [0,0,0,1]=.25, [0,0,1,1]=.5 at ep 6
    assert tm.time_to_threshold([1, 0, 0, 0, 1, 1], threshold=0.5, window=4) == 6
    assert tm.time_to_threshold([0, 0, 0, 0, 0], threshold=0.5, window=4) is None
    assert tm.time_to_threshold([1, 1], threshold=0.5, window=4) is None


def test_time_to_threshold_default_window_and_paper_threshold():
    # 100-episode windows: episodes 1..100 have 42 successes (0.42 < 0.425); episode 101 is a success and
    # episode 1 (a failure) leaves the window -> 43/100 = 0.43 >= 0.425 at episode 101.
    s = [0] + [1] * 42 + [0] * 57 + [1]
    assert len(s) == 101
    assert tm.time_to_threshold(s) == 101


def test_time_to_converge():
    assert tm.time_to_converge([0, 100, 200, 300], [0.1, 0.9, 1.0, 0.95]) == 200
    assert tm.time_to_converge([100, 200], [0.5, 0.99]) is None


def test_run_metrics_from_csvs(tmp_path):
    rows = []
    success = [1, 1, 0, 0, 1, 1, 1, 1]
    for k, s in enumerate(success, start=1):
        rows.append((k, 0.9, 0.5, 90 if s else -100, s, 3, 1, 1, 1))
    train = write_csv(tmp_path / "train.csv", TRAINING_COLUMNS, rows)
    ev = write_csv(tmp_path / "eval.csv", EVALUATION_COLUMNS, [(0, 0.0, 0.0), (4, 0.5, 0.25), (8, 1.0, 1.0)])
    m = tm.run_metrics(train, ev, threshold=0.75, window=4)
    # jumpstart over first 4: 2/4; windows of 4: ep4 .5, ep5 .5, ep6 .5, ep7 .75 -> 7; converge at 8
    assert m == {"episodes": 8, "jumpstart": 0.5, "time_to_threshold": 7, "time_to_converge": 8,
                 "final_test_success_rate": 1.0}


def test_csv_with_extra_columns_and_missing_required(tmp_path):
    ok = write_csv(tmp_path / "a.csv", ["episode", "success", "loss"], [(1, 1, 0.5), (2, 0, 0.25)])
    cols = tm.read_training_csv(ok)
    assert cols["episode"] == [1, 2] and cols["success"] == [1.0, 0.0]
    bad = write_csv(tmp_path / "b.csv", ["episode", "reward"], [(1, 3)])
    with pytest.raises(tm.TransferMetricsError, match="missing column.*success"):
        tm.read_training_csv(bad)
    nan = write_csv(tmp_path / "c.csv", ["episode", "success"], [(1, "x")])
    with pytest.raises(tm.TransferMetricsError, match="c.csv:2"):
        tm.read_training_csv(nan)
    huge = write_csv(tmp_path / "d.csv", ["episode", "success"], [(1, 1), (1e300, 0)])
    with pytest.raises(tm.TransferMetricsError, match="d.csv:3: 'episode' is not an episode number"):
        tm.read_training_csv(huge)
    os.mkfifo(str(tmp_path / "e.csv"))
    with pytest.raises(tm.TransferMetricsError, match="e.csv: cannot read CSV file: a FIFO"):
        tm.read_training_csv(str(tmp_path / "e.csv"))


def test_mean_ci_by_hand():
    # values 1,2,3: mean 2, s = 1, t_{0.975,2} = 4.302652730, half width = 4.30265273 / sqrt(3)
    s = tm.mean_ci([1, 2, 3])
    h = 4.302652730 / math.sqrt(3.0)
    assert s["mean"] == pytest.approx(2.0)
    assert s["half_width"] == pytest.approx(h)
    assert (s["lo"], s["hi"]) == (pytest.approx(2.0 - h), pytest.approx(2.0 + h))
    assert s["n"] == 3 and s["n_missing"] == 0


def test_mean_ci_ignores_none_and_counts_it():
    s = tm.mean_ci([4.0, None, 4.0])
    assert s["mean"] == 4.0 and s["half_width"] == 0.0 and s["n"] == 2 and s["n_missing"] == 1
    assert tm.mean_ci([None])["mean"] is None
    assert tm.mean_ci([7])["lo"] == 7.0


def test_t_quantile_table_and_expansion():
    assert tm.t_quantile_975(9) == pytest.approx(2.262157163)
    # df = 40: 2.021075390; df = 120: 1.979930405 (standard tables)
    assert tm.t_quantile_975(40) == pytest.approx(2.021075390, abs=2e-5)
    assert tm.t_quantile_975(120) == pytest.approx(1.979930405, abs=2e-6)


def test_aggregate_runs_and_ratio(tmp_path):
    runs = []
    for i, success in enumerate(([1, 1, 1, 1], [1, 0, 1, 1])):
        rows = [(k, 1, 1, 0, s, 1, 0, 0, 0) for k, s in enumerate(success, start=1)]
        t = write_csv(tmp_path / ("t%d.csv" % i), TRAINING_COLUMNS, rows)
        runs.append((t, None))
    agg = tm.aggregate_runs(runs, threshold=0.75, window=4)
    assert agg["jumpstart"]["mean"] == pytest.approx(0.875)
    assert agg["time_to_threshold"]["mean"] == 4
    assert agg["time_to_converge"]["n_missing"] == 2
    assert tm.ratio(6, 3) == 2.0 and tm.ratio(None, 3) is None and tm.ratio(1, 0) is None


def test_curve_band_truncates_to_shortest():
    mean, lo, hi = tm.curve_band([[0, 1, 1], [1, 1]])
    assert mean == [0.5, 1.0] and hi[1] == 1.0 and lo[1] == 1.0


def test_plots_write_png(tmp_path):
    a = str(tmp_path / "train.png")
    b = str(tmp_path / "sub" / "test.png")
    tm.plot_training_success({"TL": [[1, 0, 1, 1] * 50, [1, 1, 0, 1] * 50], "non-TL": [[0, 0, 0, 1] * 50]}, a)
    tm.plot_testing_success({"TL": [([0, 100, 200], [0.2, 0.8, 1.0]), ([0, 100, 200], [0.1, 0.9, 1.0])]}, b)
    for p in (a, b):
        with open(p, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert not [n for n in os.listdir(str(tmp_path)) if n.startswith(".tmp_")]


def test_command_line_prints_json(maps, capsys):
    assert tm.main(["beta0", maps[0], maps[1]]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["matched"] == 4 and out["target_states"] == 7 and out["beta0"] == pytest.approx(4.0 / 7.0)
    assert tm.main(["beta0", maps[0], maps[1] + ".nope"]) == 2

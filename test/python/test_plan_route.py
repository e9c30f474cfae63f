"""plan_route: the oracle's route is the BFS route, its poses follow the corridors' via corners from the
start's pose to the goal's; a trained model's route reaches the goal; bad names and foreign models exit 2."""
import json
import os
import subprocess

import pytest

from lifelong_nav.topomap import load_map


def run(tool, *args):
    p = subprocess.run([tool("plan_route")] + [str(a) for a in args], capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


def result(tool, *args):
    rc, out, err = run(tool, *args)
    assert rc == 0, err
    return json.loads(out.strip().splitlines()[-1])


def expected_poses(topo, route):
    """Poses along a node route, computed independently: each edge's polyline, reversed when going up."""
    pts = [topo.by_name[route[0]].pose]
    for a, b in zip(route, route[1:]):
        if topo.by_name[b].parent == a:
            seg = topo.edge_polyline(b)
        else:
            assert topo.by_name[a].parent == b
            seg = list(reversed(topo.edge_polyline(a)))
        assert seg[0] == pts[-1]
        pts.extend(seg[1:])
    return [list(p) for p in pts]


@pytest.fixture(scope="module")
def house(repo_root):
    return os.path.join(repo_root, "maps", "house.yaml")


def test_oracle_home_to_d5_on_house_is_the_bfs_route(tool, house):
    topo = load_map(house)
    r = result(tool, "--map", house, "--oracle", "--start", "Home", "--goal", "D5")
    assert r["node_path"] == topo.path("Home", "D5") == ["Home", "V1", "V2", "V3", "D5"]
    assert r["success"] is True and r["optimal"] is True
    assert r["steps"] == r["shortest_steps"] == 4
    assert r["poses"][0] == list(topo.by_name["Home"].pose)
    assert r["poses"][-1] == list(topo.by_name["D5"].pose)
    assert r["poses"] == expected_poses(topo, r["node_path"])
    assert r["frame_id"] == "map"
    assert r["length_m"] == pytest.approx(3.0 + 5.0 + 3.5 + 2.15)


def test_oracle_detours_around_the_obstacle(tool, repo_root):
    path = os.path.join(repo_root, "maps", "house_obstacle.yaml")
    r = result(tool, "--map", path, "--oracle", "--start", "Home", "--goal", "D4")
    assert r["node_path"] == ["Home", "V1", "X1", "X2", "X3", "X4", "V2", "V3", "D4"]
    assert r["poses"] == expected_poses(load_map(path), r["node_path"])


def test_poses_follow_via_corners_up_and_down_the_maze(tool, repo_root):
    """Routes between maze destinations climb towards Home and descend again through corridors with corners."""
    path = os.path.join(repo_root, "maps", "maze.yaml")
    topo = load_map(path)
    goals = [g.name for g in topo.goals]
    with_via = 0
    for goal in goals[1:8]:
        r = result(tool, "--map", path, "--oracle", "--start", goals[0], "--goal", goal)
        assert r["node_path"] == topo.path(goals[0], goal)
        assert r["poses"] == expected_poses(topo, r["node_path"])
        with_via += len(r["poses"]) > len(r["node_path"])
    assert with_via > 0, "no route crossed a corridor with via corners"


def test_oracle_all_pairs_is_perfect_on_every_map(tool, repo_root):
    for name, pairs in (("house", 64), ("house_obstacle", 64), ("hospital", 28 * 28), ("maze", 18 * 18)):
        r = result(tool, "--map", os.path.join(repo_root, "maps", name + ".yaml"), "--oracle", "--all-pairs")
        assert (r["pairs"], r["test_success_rate"], r["optimal_path_rate"]) == (pairs, 1, 1), name


def test_unknown_node_exits_2_naming_it(tool, house):
    for option in ("--start", "--goal"):
        args = {"--start": "Home", "--goal": "D5"}
        args[option] = "Kitchen9"
        rc, out, err = run(tool, "--map", house, "--oracle", "--start", args["--start"], "--goal", args["--goal"])
        assert rc == 2
        assert "Kitchen9" in err and option in err
        assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("args, words", [
    ((), "--map"),
    (("--oracle", "--start", "Home"), "--goal"),
    (("--oracle", "--start", "Home", "--goal", "V2"), "not a destination"),
    (("--oracle", "--start", "D5", "--goal", "D5"), "same node"),
    (("--start", "Home", "--goal", "D5"), "--model"),
    (("--oracle", "--start", "U", "--goal", "D5"), "'U'"),
    (("--oracle", "--sart", "Home"), "--sart"),
])
def test_bad_arguments_exit_2(tool, house, args, words):
    rc, out, err = run(tool, *((("--map", house) if args else ()) + args))
    assert rc == 2
    assert words in err


def test_missing_map_exits_2(tool, tmp_path):
    rc, out, err = run(tool, "--map", tmp_path / "nope.yaml", "--oracle", "--start", "Home", "--goal", "D5")
    assert rc == 2
    assert "nope.yaml" in err


@pytest.fixture(scope="module")
def house_model(tool, house, tmp_path_factory):
    out = tmp_path_factory.mktemp("model") / "house.model"
    p = subprocess.run([tool("train"), "--map", house, "--profile", "fast", "--seed", "0", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout.strip().splitlines()[-1])["test_success_rate"] == 1
    return out


def test_trained_model_drives_home_to_d5_and_d4(tool, house, house_model):
    topo = load_map(house)
    for goal in ("D5", "D4"):
        r = result(tool, "--map", house, "--model", house_model, "--start", "Home", "--goal", goal)
        assert r["policy"] == "model" and r["profile"] == "fast"
        assert r["success"] is True and r["optimal"] is True
        assert r["node_path"] == topo.path("Home", goal)
        assert r["poses"][-1] == list(topo.by_name[goal].pose)


def test_model_for_another_map_exits_2(tool, repo_root, house_model):
    other = os.path.join(repo_root, "maps", "house_obstacle.yaml")
    rc, out, err = run(tool, "--map", other, "--model", house_model, "--start", "Home", "--goal", "D5")
    assert rc == 2
    assert "house" in err and "house_obstacle" in err
    assert len(err.strip().splitlines()) == 1

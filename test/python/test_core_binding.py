"""lifelong_nav._core, the binding of the C++ core: the error classes, and the same answers as the C++ tools on the same
files (oracle and model rollouts, evaluation, routes and poses, β₀ from the source's success, model headers)."""

import json
import os
import subprocess
import sys

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "src"))

from lifelong_nav import _core, topomap, world  # noqa: E402

MAPS = os.path.join(REPO, "maps")
SHIPPED = ["house", "house_obstacle", "hospital", "maze"]


def house():
    return _core.TopoMap.load(os.path.join(MAPS, "house.yaml"))


def last_json(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def house_model(tool, tmp_path_factory):
    """A fast-profile house model trained by the train tool (well under a second), with its JSON."""
    out = str(tmp_path_factory.mktemp("model") / "house.model")
    j = last_json([tool("train"), "--map", os.path.join(MAPS, "house.yaml"), "--profile", "fast", "--seed", "0",
                   "--out", out, "--quiet"])
    return out, j


def test_every_core_error_is_its_own_value_error_with_the_core_message(tmp_path):
    for cls in (_core.MapError, _core.WorldError, _core.ModelError, _core.ArgumentError):
        assert issubclass(cls, _core.LifelongNavError) and issubclass(cls, ValueError)
    assert topomap.MapError is _core.MapError and world.WorldError is _core.WorldError
    with pytest.raises(_core.MapError, match=r"^m\.yaml: no home node"):
        _core.TopoMap.from_yaml("nodes:\n  - {name: D1, kind: destination, x: 0, y: 0, parent: A, branch: left}\n",
                                "m.yaml")
    with pytest.raises(_core.WorldError, match=r"^w\.yaml: unknown key 'room'"):
        _core.parse_world_yaml("room: 1\n", "w.yaml")
    bad = tmp_path / "bad.model"
    bad.write_bytes(b"not a model\n")
    with pytest.raises(_core.ModelError, match="bad.model"):
        _core.load_model_info(str(bad))
    m = house()
    with pytest.raises(_core.ArgumentError, match="no way home from U"):
        _core.path_to_home(m, m.unknown_state)
    with pytest.raises(_core.ArgumentError, match="no edge between Home and D1"):
        _core.route_poses(m, [m.find("Home"), m.find("D1")])
    with pytest.raises(_core.ArgumentError, match="'sideways'"):
        _core.rollout(_core.NavMdp(m), m.home, m.goals[0], _core.Policy(lambda s, g: "sideways"))


@pytest.mark.parametrize("name", SHIPPED)
def test_the_oracle_solves_every_shipped_map_on_its_shortest_paths(name):
    m = _core.TopoMap.load(os.path.join(MAPS, name + ".yaml"))
    mdp, tree = _core.NavMdp(m), _core.ShortestPaths(m)
    oracle = _core.oracle_policy(tree)
    res = _core.evaluate(mdp, tree, oracle)
    g = m.num_goals
    assert res.pairs == (g + 1) * g - g and res.test_success_rate == res.optimal_path_rate == 1.0
    for r in res.results[:50]:
        assert r.path == tree.path(r.start, r.goal) and r.end == "goal" and r.steps == r.shortest_steps


def test_a_python_policy_runs_in_the_core_rollout():
    m = house()
    mdp = _core.NavMdp(m)
    r = _core.rollout(mdp, m.home, m.goals[0], _core.Policy(lambda s, g: "backward"))
    assert (r.path, r.end, r.success) == ([m.home, m.unknown_state], "unknown", False)
    assert mdp.transition(m.home, "backward") == m.unknown_state


def test_a_model_plans_and_evaluates_as_the_tools_do(tool, house_model):
    path, train_json = house_model
    m = house()
    planner = _core.RoutePlanner.load(m, path)
    info = planner.info
    assert (info.map_name, info.profile, info.seed, info.fingerprint) == ("house", "fast", 0, m.fingerprint())
    assert info.episodes == train_json["episodes"] and info.shape[0] == m.num_states + m.num_goals
    ev = last_json([tool("evaluate"), "--map", os.path.join(MAPS, "house.yaml"), "--model", path])
    res = planner.evaluate()
    assert (res.pairs, res.successes, res.optimal) == (ev["pairs"], ev["successes"], ev["optimal"])
    for goal in ("D5", "D8"):
        pr = last_json([tool("plan_route"), "--map", os.path.join(MAPS, "house.yaml"), "--model", path,
                        "--start", "Home", "--goal", goal])
        route = planner.route(m.home, m.find(goal))
        assert _core.state_names(m, route.path) == pr["node_path"]
        poses = _core.route_poses(m, route.path)
        assert [list(p) for p in poses] == pr["poses"]
        assert _core.path_length(poses) == pytest.approx(pr["length_m"], abs=1e-6)


def test_a_model_is_refused_for_another_map(house_model):
    obstacle = _core.TopoMap.load(os.path.join(MAPS, "house_obstacle.yaml"))
    with pytest.raises(_core.ModelError, match="house"):
        _core.RoutePlanner.load(obstacle, house_model[0])


def test_beta0_from_the_sources_success_is_the_transfer_tools(tool, house_model, tmp_path):
    src, tgt = house(), _core.TopoMap.load(os.path.join(MAPS, "house_obstacle.yaml"))
    matching = _core.StateMatching(src, tgt)
    planner = _core.RoutePlanner.load(src, house_model[0])
    mine = _core.source_success_on_target(tgt, matching, planner.policy())
    j = last_json([tool("transfer"), "--source-map", os.path.join(MAPS, "house.yaml"), "--source-model",
                   house_model[0], "--map", os.path.join(MAPS, "house_obstacle.yaml"), "--variant", "beta-decay",
                   "--beta0-from", "source-success", "--episodes", "2", "--profile", "fast", "--seed", "0",
                   "--out", str(tmp_path / "t.model"), "--quiet"])
    assert j["beta0"] == pytest.approx(mine, abs=1e-9) and 0.0 < mine < 1.0
    assert j["beta0_names"] == pytest.approx(matching.beta0, abs=1e-9) == pytest.approx(15.0 / 19.0)
    _core.require_shared_states(matching, src, tgt)  # they share nodes: no error


def test_path_to_home_and_the_view_agree():
    view = topomap.load_map(os.path.join(MAPS, "house.yaml"))
    m = view.core
    for n in view.nodes:
        assert _core.state_names(m, _core.path_to_home(m, n.index)) == view.path(n.name, "Home")


def test_a_corridor_cut_out_by_the_core_loads_back_without_it():
    loop = _core.TopoMap.load(os.path.join(MAPS, "house_loop.yaml"))
    e = _core.edge_named(loop, "X4", "X1")
    assert _core.cut_off_without(loop, [e]) == []
    cut = topomap.from_yaml(_core.map_yaml_without(loop, [e], "without X1-X4"), "cut")
    assert cut.num_edges == loop.edges.__len__() - 1 and cut.num_cycles == 0
    assert ("X1", "X4") not in cut.edges() and ("X4", "X1") not in cut.edges()
    bridge = _core.edge_named(loop, "V2", "D3")
    assert [loop.state_name(s) for s in _core.cut_off_without(loop, [bridge])] == ["D3"]
    with pytest.raises(ValueError, match="D3"):
        _core.map_yaml_without(loop, [bridge])
    with pytest.raises(ValueError, match="no edge X1-D8"):
        _core.edge_named(loop, "X1", "D8")

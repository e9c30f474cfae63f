"""Graph maps in Python and the tools (docs/map_format.md and docs/mdp.md, "Graph maps"): the name view of a graph
map, the YAML writer's links, validate_map's edge and cycle counts, plan_route's metric-shortest oracle route with
shortest_m, and render_map drawing a graph."""
import json
import math
import os
import subprocess

from lifelong_nav.topomap import Node, dump_map, from_yaml, load_map


def tool_json(tool, name, *args):
    p = subprocess.run([tool(name)] + [str(a) for a in args], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_graph_map_view_has_edges_lengths_and_shortest_paths(repo_root):
    m = load_map(os.path.join(repo_root, "test", "fixtures", "maps", "graph_ring.yaml"))
    assert m.is_graph and (m.num_edges, m.num_cycles) == (8, 1)
    assert ("W1", "D2") in m.edges() and ("D3", "Home") in m.edges()  # a parent edge, a link as written
    lines = dict(zip(m.edges(), m.edge_polylines()))
    assert lines[("D3", "Home")] == [(-2.0, 0.0), (-1.0, 0.5), (0.0, 0.0)]
    assert m.path("Home", "D1") == ["Home", "P1", "P2", "P3", "D1"]  # 10 m by four edges, not 15.6 m by two
    assert abs(m.length("Home", "D1") - 10.0) < 1e-12
    assert m.distance("Home", "D1") == 4


def test_dump_map_writes_links_that_load_back():
    nodes = [Node("Home", "home", 0, 0), Node("A", "waypoint", 2, 0), Node("D1", "destination", 2, 2),
             Node("D2", "destination", 0, 2, parent="Home")]
    text = dump_map("g", nodes, links=[("Home", "A", []), ("A", "D1", [(2.5, 1.0)]), ("D1", "D2", [])])
    assert "branch" not in text and "links:" in text
    m = from_yaml(text, "g.yaml")
    assert m.is_graph and sorted(m.edges()) == sorted([("Home", "D2"), ("Home", "A"), ("A", "D1"), ("D1", "D2")])
    assert m.num_cycles == 1
    assert abs(m.length("A", "D1") - 2 * math.hypot(0.5, 1.0)) < 1e-9


def test_validate_map_counts_edges_and_cycles(tool, repo_root):
    out = tool_json(tool, "validate_map", os.path.join(repo_root, "maps", "house_loop.yaml"))
    assert (out["graph"], out["edges"], out["cycles"], out["actions"]) == (True, 18, 1, 4)
    tree = tool_json(tool, "validate_map", os.path.join(repo_root, "maps", "house.yaml"))
    assert (tree["graph"], tree["edges"], tree["cycles"], tree["actions"]) == (False, 13, 0, 4)


def test_plan_route_oracle_takes_the_metric_shortest_route(tool, repo_root):
    ring = os.path.join(repo_root, "test", "fixtures", "maps", "graph_ring.yaml")
    r = tool_json(tool, "plan_route", "--map", ring, "--oracle", "--start", "Home", "--goal", "D1")
    assert r["node_path"] == ["Home", "P1", "P2", "P3", "D1"] == r["shortest_path"]
    assert r["optimal"] and r["steps"] == r["shortest_steps"] == 4
    assert abs(r["length_m"] - 10.0) < 1e-9 and abs(r["shortest_m"] - 10.0) < 1e-9
    allp = tool_json(tool, "plan_route", "--map", ring, "--oracle", "--all-pairs")
    assert allp["optimal_path_rate"] == 1.0


def test_render_map_draws_a_graph(tmp_path, repo_root):
    tool = os.path.join(repo_root, "scripts", "render_map")
    p = subprocess.run(["/usr/bin/python3", tool, os.path.join(repo_root, "maps", "house_loop.yaml"), "--out-dir",
                        str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert (out["edges"], out["cycles"]) == (18, 1)
    for f in ("house_loop_tree.png", "house_loop_plan.png"):
        assert (tmp_path / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_shipped_willow_loads_with_its_places(repo_root):
    """maps/willow.yaml (grid_to_topomap of the Willow Garage SLAM map) is a graph map the core loads, with every
    named place of maps/willow_places.yaml, Home the Lobby, and loops round the ring of corridors."""
    import yaml
    m = load_map(os.path.join(repo_root, "maps", "willow.yaml"))
    places = yaml.safe_load(open(os.path.join(repo_root, "maps", "willow_places.yaml")))["places"]
    assert m.is_graph and m.num_cycles >= 10
    for p in places:
        n = m.by_name[p["name"]]
        assert math.hypot(n.x - p["x"], n.y - p["y"]) <= 0.05, p["name"]
        assert n.kind == ("home" if p["name"] == "Lobby" else "destination")
    assert m.world.endswith("willow_world.yaml") and os.path.exists(m.world)

"""Shipped maps (maps/*.yaml) and their worlds: docs/maps.md counts, drivable corridors, the obstacle
variant, and the renderer."""

import json
import os
import struct
import subprocess
import sys

import pytest
import yaml

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "src"))

from lifelong_nav.topomap import branch_mismatches, load_map  # noqa: E402
from lifelong_nav.world import Box, load_world, polyline_clearance, segment_box_distance  # noqa: E402

MAPS = os.path.join(REPO, "maps")
# docs/maps.md: nodes (Home included), |S| with U, destinations, waypoints.
COUNTS = {
    "house": (14, 15, 8, 5),
    "house_obstacle": (18, 19, 8, 9),
    "hospital": (52, 53, 28, 23),
    "maze": (107, 108, 18, 88),
    "house_loop": (18, 19, 8, 9),
}
TREES = sorted(n for n in COUNTS if n != "house_loop")
ROBOT_DIAMETER = 0.21
MIN_CLEARANCE = 0.3  # m from an edge to any wall: >= 0.6 m clear width, ~0.2 m margin each side of the robot


def _load(name):
    m = load_map(os.path.join(MAPS, name + ".yaml"))
    return m, load_world(m.world)


@pytest.mark.parametrize("name", sorted(COUNTS))
def test_shipped_map_has_the_spec_counts(name):
    m, _ = _load(name)
    assert (m.num_nodes, m.num_states, m.num_goals, m.num_waypoints) == COUNTS[name]
    assert m.home.name == "Home" and m.state_names()[-1] == "U"
    n_input = m.num_states + m.num_goals
    assert n_input == {"house": 23, "house_obstacle": 27, "hospital": 81, "maze": 126, "house_loop": 27}[name]
    assert (m.num_edges, m.num_cycles) == ((18, 1) if name == "house_loop" else (m.num_nodes - 1, 0))


@pytest.mark.parametrize("name", sorted(COUNTS))
def test_every_edge_is_a_drivable_corridor(name):
    """Every edge segment, via points included, keeps >= 0.3 m from every wall and obstacle box."""
    m, w = _load(name)
    assert w.walls, "world without walls"
    worst = []
    for (p, c), line in zip(m.edges(), m.edge_polylines()):
        d, box = polyline_clearance(line, w.walls + w.obstacles)
        if d < MIN_CLEARANCE:
            worst.append((p, c, round(d, 3), box))
    assert worst == []


@pytest.mark.parametrize("name", sorted(COUNTS))
def test_nodes_stand_in_free_space_and_spawn_is_home_facing_its_child(name):
    m, w = _load(name)
    for n in m.nodes:
        d = min(segment_box_distance(n.pose, n.pose, b) for b in w.walls + w.obstacles)
        assert d >= MIN_CLEARANCE > ROBOT_DIAMETER / 2, n.name
    x, y, yaw = w.robot
    assert (round(x, 3), round(y, 3)) == (round(m.home.x, 3), round(m.home.y, 3))
    import math
    first = m.edges()[[a for a, _ in m.edges()].index("Home")] if m.is_graph else None
    nxt = m.edge_polylines()[m.edges().index(first)][1] if m.is_graph else \
        m.edge_polyline(m.home.children["forward"])[1]
    assert abs(math.atan2(nxt[1] - y, nxt[0] - x) - yaw) < 1e-3


def test_house_loop_is_the_house_with_the_boot_room_loop():
    """The short side of the loop is the hall X1 - X4, the long side the boot room; the house's names are kept."""
    loop, house = load_map(os.path.join(MAPS, "house_loop.yaml")), load_map(os.path.join(MAPS, "house.yaml"))
    assert loop.is_graph and not house.is_graph
    assert set(n.name for n in house.nodes) <= set(n.name for n in loop.nodes)
    assert loop.path("X1", "X4") == ["X1", "X4"]
    assert abs(loop.length("X1", "X4") - 2.1) < 1e-9
    assert abs(loop.length("X2", "X4") - (2.1 + 2.6)) < 1e-9  # round by X3, not back through X1 and the hall
    assert loop.world.endswith("house_loop_world.yaml")
    assert open(loop.world).read().split("\n", 1)[1] == open(house.world).read().split("\n", 1)[1]


@pytest.mark.parametrize("name", sorted(COUNTS))
def test_world_file_has_exactly_the_spec_keys(name):
    m, w = _load(name)
    doc = yaml.safe_load(open(m.world))
    assert set(doc) == {"frame_id", "robot", "walls", "obstacles"}
    assert doc["frame_id"] == m.frame_id == "map"
    assert set(doc["robot"]) == {"x", "y", "yaw"}
    assert all(set(wl) == {"x", "y", "length", "thickness", "yaw"} for wl in doc["walls"])
    assert all(set(o) == {"name", "x", "y", "size_x", "size_y", "yaw"} for o in doc["obstacles"])
    assert bool(doc["obstacles"]) == (name == "house_obstacle")
    assert os.path.dirname(m.world) == MAPS  # world named relative to the map file


@pytest.mark.parametrize("name", TREES)
def test_branch_labels_match_the_geometry(name):
    m, _ = _load(name)
    assert branch_mismatches(m) == []


@pytest.mark.parametrize("name", sorted(COUNTS))
def test_map_file_starts_with_a_comment_saying_what_it_is(name):
    head = open(os.path.join(MAPS, name + ".yaml")).readline()
    assert head.startswith("# ") and len(head) > 20


def test_house_obstacle_keeps_the_house_names_and_adds_four_detour_nodes():
    house, _ = _load("house")
    obst, _ = _load("house_obstacle")
    old, new = set(house.by_name), set(obst.by_name)
    assert old <= new and len(new - old) == 4
    detour = new - old
    assert all(obst.by_name[n].kind == "waypoint" for n in detour)
    # V2 is now reached from V1 through exactly the four detour nodes, not directly.
    path = obst.path("V1", "V2")
    assert set(path[1:-1]) == detour and len(path) == 6
    assert obst.by_name["V2"].parent != "V1"
    # Everything beyond V2 and the other rooms keep their parent and branch.
    for n in house.nodes:
        if n.name != "V2" and n.parent is not None:
            assert (obst.by_name[n.name].parent, obst.by_name[n.name].branch) == (n.parent, n.branch), n.name
        assert obst.by_name[n.name].pose == n.pose
    assert [g.name for g in obst.goals] == [g.name for g in house.goals]


def test_house_obstacle_beta0_is_15_of_19():
    house, _ = _load("house")
    obst, _ = _load("house_obstacle")
    shared = set(house.state_names()) & set(obst.state_names())  # U matches U
    beta0 = len(shared) / float(obst.num_states)
    assert len(shared) == 15 and obst.num_states == 19
    assert 0.75 <= beta0 <= 0.80
    assert abs(beta0 - 0.789) < 0.001


def test_cuboid_blocks_the_old_v1_v2_corridor():
    house, hw = _load("house")
    obst, ow = _load("house_obstacle")
    assert [o.name for o in ow.obstacles] == ["cuboid"]
    cuboid = ow.obstacles[0]
    a, b = house.by_name["V1"].pose, house.by_name["V2"].pose
    assert segment_box_distance(a, b, cuboid) == 0.0  # sits on the old V1-V2 segment
    # ... and fills the hall across: no gap beside it a 0.21 m robot could pass through.
    across = [(cuboid.x, cuboid.y - 3.0), (cuboid.x, cuboid.y + 3.0)]
    hits = [bx for bx in hw.walls if segment_box_distance(across[0], across[1], bx) == 0.0]
    assert hits, "no hall walls either side of the cuboid"
    ys = [cuboid.y - cuboid.sy / 2.0, cuboid.y + cuboid.sy / 2.0]
    below = max(bx.y + _half_extent_y(bx) for bx in hits if bx.y < cuboid.y)
    above = min(bx.y - _half_extent_y(bx) for bx in hits if bx.y > cuboid.y)
    assert ys[0] - below < ROBOT_DIAMETER and above - ys[1] < ROBOT_DIAMETER
    # The walls are the same in both worlds (the obstacle can also be added at run time).
    assert [(bx.x, bx.y, bx.sx, bx.sy) for bx in hw.walls] == [(bx.x, bx.y, bx.sx, bx.sy) for bx in ow.walls]
    # No edge of the obstacle map touches the cuboid.
    assert min(polyline_clearance(obst.edge_polyline(c), [cuboid])[0] for _, c in obst.edges()) >= MIN_CLEARANCE


def _half_extent_y(box):
    import math
    return abs(math.sin(box.yaw)) * box.sx / 2.0 + abs(math.cos(box.yaw)) * box.sy / 2.0


def test_segment_box_distance_geometry():
    box = Box(0.0, 0.0, 2.0, 1.0, 0.0)
    assert segment_box_distance((-5, 2), (5, 2), box) == pytest.approx(1.5)
    assert segment_box_distance((-5, 0), (5, 0), box) == 0.0  # crosses it
    assert segment_box_distance((3, 3), (4, 4), box) == pytest.approx(((3 - 1) ** 2 + (3 - 0.5) ** 2) ** 0.5)
    rot = Box(0.0, 0.0, 2.0, 0.2, 0.7853981633974483)  # a diagonal wall
    assert segment_box_distance((-1, 1), (1, -1), rot) == 0.0
    assert segment_box_distance((1, 0), (2, 0), rot) == pytest.approx(0.7071 - 0.1, abs=1e-3)


def test_hospital_is_wings_of_rooms_off_corridors():
    m, _ = _load("hospital")
    text = open(os.path.join(MAPS, "hospital.yaml")).read()
    for place in ("pharmacy", "theatre 1", "lift 1", "ward A", "intensive care unit", "triage", "MRI"):
        assert "# " + place in text
    # Every destination hangs off a corridor waypoint; no room opens off another room.
    assert all(m.by_name[g.parent].kind == "waypoint" for g in m.goals)
    assert m.depth <= 8  # a real building is shallow


def test_shipped_building_files_are_reproducible(tmp_path):
    tool = os.path.join(REPO, "scripts", "build_maps")
    proc = subprocess.run([sys.executable, tool, "--out-dir", str(tmp_path)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    assert [s["nodes"] for s in summary["maps"]] == [14, 18, 18, 52]
    for name in ("house", "house_obstacle", "house_loop", "hospital"):
        for suffix in (".yaml", "_world.yaml"):
            assert (tmp_path / (name + suffix)).read_text() == open(os.path.join(MAPS, name + suffix)).read()


def test_moving_ai_grids_are_shipped_with_their_licence():
    d = os.path.join(REPO, "data", "movingai")
    for f in ("maze512-32-6.map", "maze512-32-0.map", "maze512-16-0.map", "maze512-8-0.map"):
        with open(os.path.join(d, f)) as fh:
            assert fh.readline().startswith("type ")
    readme = open(os.path.join(d, "README.md")).read()
    assert "Open Data Commons Attribution" in readme and "Sturtevant" in readme


def _png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def test_render_map_writes_tree_and_floor_plan_pngs(tmp_path):
    tool = os.path.join(REPO, "scripts", "render_map")
    proc = subprocess.run([sys.executable, tool, os.path.join(MAPS, "house_obstacle.yaml"), "--out-dir", str(tmp_path)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    assert res["tree"] == str(tmp_path / "house_obstacle_tree.png")
    assert res["plan"] == str(tmp_path / "house_obstacle_plan.png")
    tw, th = _png_size(res["tree"])
    pw, ph = _png_size(res["plan"])
    assert tw >= 600 and th >= 400 and pw >= 600 and ph >= 600
    assert os.path.getsize(res["plan"]) > 20000  # walls, nodes and labels drawn, not a blank canvas
    assert sorted(os.listdir(tmp_path)) == ["house_obstacle_plan.png", "house_obstacle_tree.png"]


def test_render_map_refuses_a_bad_map_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("nodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n")
    tool = os.path.join(REPO, "scripts", "render_map")
    proc = subprocess.run([sys.executable, tool, str(bad), "--out-dir", str(tmp_path)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and "no destination" in proc.stderr and "bad.yaml" in proc.stderr
    assert sorted(os.listdir(tmp_path)) == ["bad.yaml"]


def test_tree_layout_orders_children_left_forward_right():
    from lifelong_nav.render import tree_layout
    m, _ = _load("house")
    pos, leaves = tree_layout(m)
    assert leaves == m.num_goals  # every leaf of the house is a destination
    v1 = m.by_name["V1"]
    xs = [pos[v1.children[b]][0] for b in ("left", "forward", "right")]
    assert xs == sorted(xs)
    assert all(pos[n.name][1] == n.depth for n in m.nodes)


@pytest.mark.parametrize("text,words", [
    ("frame_id: map\nroom: 1\n", "unknown key 'room'"),
    ("walls:\n  - {x: 0, y: 0, length: 1, thickness: 0.1, yaw: 0, colour: red}\n", "walls[0]: unknown key 'colour'"),
    ("walls:\n  - {x: 0, y: .nan, length: 1, thickness: 0.1}\n", "'y' is not finite"),
    ("walls:\n  - {x: 0, y: 0, length: 0, thickness: 0.1}\n", "'length' must be > 0"),
    ("obstacles:\n  - {name: a, x: 0, y: 0, size_x: 1, size_y: 1}\n  - {name: a, x: 1, y: 0, size_x: 1, size_y: 1}\n",
     "duplicate"),
    ("robot: {x: 0, y: 0, yaw: 0, z: 1}\n", "robot: unknown key 'z'"),
    ("", "empty"),
])
def test_world_loader_is_strict(text, words):
    """world.py reads worlds through the simulator's loader (the binding): its messages, naming the file."""
    from lifelong_nav.world import WorldError, world_from_yaml
    with pytest.raises(WorldError) as err:
        world_from_yaml(text, "w.yaml")
    assert str(err.value).startswith("w.yaml: ") and words in str(err.value)

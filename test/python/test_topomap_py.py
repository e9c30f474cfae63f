"""Maps in Python (src/lifelong_nav/topomap.py): the name-based view of the core's loader (the binding) carries
its verdicts and messages, its tree queries, and the YAML writer round-trips through the loader."""

import os
import sys

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "src"))

from lifelong_nav.topomap import MapError, Node, dump_map, from_yaml, load_map  # noqa: E402

GOOD = """\
name: tiny
frame_id: map
nodes:
  - {name: Home, kind: home, x: 0.0, y: 0.0}
  - {name: V1, kind: waypoint, x: 2.0, y: 0.0, parent: Home, branch: forward}
  - {name: D1, kind: destination, x: 2.0, y: 1.5, parent: V1, branch: left}
  - {name: D2, kind: destination, x: 2.0, y: -1.5, parent: V1, branch: right, via: [[2.5, -0.5]]}
"""


def _replace(old, new):
    assert old in GOOD
    return GOOD.replace(old, new)


def test_good_map_counts_and_state_order():
    m = from_yaml(GOOD, "tiny.yaml")
    assert (m.num_nodes, m.num_states, m.num_goals, m.num_waypoints, m.depth) == (4, 5, 2, 1, 2)
    assert m.state_names() == ["Home", "V1", "D1", "D2", "U"]
    assert [g.name for g in m.goals] == ["D1", "D2"]
    assert m.by_name["V1"].children == {"left": "D1", "right": "D2"}
    assert m.edge_polyline("D2") == [(2.0, 0.0), (2.5, -0.5), (2.0, -1.5)]


# One malformed case per docs/map_format.md rule: (text, words the message must contain besides the file name).
MALFORMED = {
    "duplicate name": (_replace("name: D2,", "name: D1,"), ["D1", "duplicate"]),
    "unknown parent": (_replace("parent: V1, branch: left", "parent: V9, branch: left"), ["D1", "V9"]),
    "cycle": (GOOD + "  - {name: V2, kind: waypoint, x: 5, y: 0, parent: V3, branch: left}\n"
              "  - {name: V3, kind: waypoint, x: 6, y: 0, parent: V2, branch: left}\n", ["V2", "cycle"]),
    "self parent": (GOOD + "  - {name: V2, kind: waypoint, x: 5, y: 0, parent: V2, branch: left}\n",
                    ["V2", "own parent"]),
    "two children on a branch": (_replace("branch: right", "branch: left"), ["D2", "left"]),
    "destination with children": (GOOD + "  - {name: D3, kind: destination, x: 3, y: 3, parent: D1, branch: left}\n",
                                  ["D3", "D1", "leaf"]),
    "bad kind": (_replace("kind: waypoint", "kind: room"), ["V1", "kind"]),
    "bad branch": (_replace("branch: left", "branch: up"), ["D1", "branch"]),
    "bad name": (_replace("name: D2,", "name: 'D-2',"), ["D-2", "name"]),
    "reserved U": (_replace("name: D2,", "name: U,"), ["'U'", "reserved"]),
    "non-numeric x": (_replace("x: 2.0, y: 1.5", "x: two, y: 1.5"), ["D1", "'x'"]),
    "non-finite y": (_replace("x: 2.0, y: 1.5", "x: 2.0, y: .inf"), ["D1", "'y'", "finite"]),
    "missing y": (_replace("x: 2.0, y: 1.5,", "x: 2.0,"), ["D1", "missing", "'y'"]),
    "no home": (_replace("{name: Home, kind: home, x: 0.0, y: 0.0}",
                         "{name: Home, kind: waypoint, x: 0.0, y: 0.0, parent: V1, branch: forward}"), ["no home"]),
    "two homes": (GOOD + "  - {name: H2, kind: home, x: 9, y: 9}\n", ["H2", "home"]),
    "no destination": (_replace("kind: destination, x: 2.0, y: 1.5", "kind: waypoint, x: 2.0, y: 1.5")
                       .replace("kind: destination, x: 2.0, y: -1.5", "kind: waypoint, x: 2.0, y: -1.5"),
                       ["no destination"]),
    "not YAML": ("nodes: [ {name: Home\n", ["YAML"]),
    "empty": ("", ["empty"]),
    "not a mapping": ("- 1\n- 2\n", ["mapping"]),
    "unknown key": (_replace("branch: left}", "branch: left, colour: red}"), ["D1", "colour"]),
    "bad via": (_replace("via: [[2.5, -0.5]]", "via: [[2.5]]"), ["D2", "via"]),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_map_is_refused_naming_file_and_node(case):
    text, words = MALFORMED[case]
    with pytest.raises(MapError) as err:
        from_yaml(text, "bad/%s.yaml" % case.replace(" ", "_"))
    msg = str(err.value)
    assert msg.startswith("bad/%s.yaml: " % case.replace(" ", "_")), msg
    for w in words:
        assert w in msg, "%r not in %r" % (w, msg)
    assert "\n" not in msg  # one clear line


def test_each_malformed_case_has_its_own_message():
    msgs = set()
    for case, (text, _) in MALFORMED.items():
        with pytest.raises(MapError) as err:
            from_yaml(text, "m.yaml")
        msgs.add(str(err.value))
    assert len(msgs) == len(MALFORMED)


def test_missing_file_names_the_path(tmp_path):
    missing = str(tmp_path / "nope.yaml")
    with pytest.raises(MapError, match="nope.yaml: cannot open map file"):
        load_map(missing)
    assert not os.path.exists(missing)


def test_world_path_is_resolved_relative_to_the_map_file(tmp_path):
    d = tmp_path / "maps"
    d.mkdir()
    (d / "m.yaml").write_text("world: m_world.yaml\n" + GOOD.replace("name: tiny\n", ""))
    m = load_map(str(d / "m.yaml"))
    assert m.world == str(d / "m_world.yaml")
    assert m.name == "m"  # defaults to the file stem


def test_bfs_distances_and_paths_on_the_house():
    m = load_map(os.path.join(REPO, "maps", "house.yaml"))
    d = m.distances("Home")
    assert d["Home"] == 0 and d["V1"] == 1 and d["D5"] == 4 and d["D8"] == 5
    assert m.path("Home", "D5") == ["Home", "V1", "V2", "V3", "D5"]
    assert m.path("D1", "D7") == ["D1", "V1", "V2", "V4", "V5", "D7"]
    # Symmetric, and equal to the number of edges of the unique path, for every pair.
    for a in m.by_name:
        da = m.distances(a)
        assert len(da) == m.num_nodes
        for b in m.by_name:
            assert da[b] == m.distance(b, a) == len(m.path(a, b)) - 1


def test_dump_map_round_trips_nodes_via_and_comments():
    nodes = [Node("Home", "home", 0, 0), Node("V1", "waypoint", 1.25, -0.5, "Home", "forward"),
             Node("D1", "destination", 3.0, 2.0, "V1", "left", [(1.25, 2.0)])]
    text = dump_map("rt", nodes, "rt_world.yaml", header="a test map", comments={"D1": "kitchen"})
    assert text.startswith("# a test map\n")
    assert "# kitchen" in text
    m = from_yaml(text, "rt.yaml")
    assert m.world == "rt_world.yaml"  # as written: only load_map knows the folder it is relative to
    assert [(n.name, n.kind, n.x, n.y, n.parent, n.branch, n.via) for n in m.nodes] == [
        ("Home", "home", 0.0, 0.0, None, None, []),
        ("V1", "waypoint", 1.25, -0.5, "Home", "forward", []),
        ("D1", "destination", 3.0, 2.0, "V1", "left", [(1.25, 2.0)]),
    ]

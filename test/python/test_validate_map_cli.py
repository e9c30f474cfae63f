"""validate_map: JSON counts on the shipped maps; exit 2 with a message naming the fault on bad files."""
import json
import os
import subprocess

import pytest

SHIPPED = {
    # name: (nodes, states, goals, waypoints or None)
    "house": (14, 15, 8, 5),
    "house_obstacle": (18, 19, 8, None),
    "hospital": (52, 53, 28, 23),
    "maze": (107, 108, 18, 88),
}


def run(tool, *args):
    p = subprocess.run([tool("validate_map")] + list(args), capture_output=True, text=True, timeout=30)
    return p.returncode, p.stdout, p.stderr


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_map_counts(tool, repo_root, name):
    rc, out, err = run(tool, os.path.join(repo_root, "maps", name + ".yaml"))
    assert rc == 0, err
    info = json.loads(out.strip().splitlines()[-1])
    nodes, states, goals, waypoints = SHIPPED[name]
    assert info["valid"] is True
    assert (info["nodes"], info["states"], info["goals"]) == (nodes, states, goals)
    if waypoints is not None:
        assert info["waypoints"] == waypoints
    assert info["depth"] >= 2
    assert len(info["goal_names"]) == goals


BAD = [
    ("duplicate", "  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward}\n"
                  "  - {name: D1, kind: destination, x: 1, y: 1, parent: Home, branch: left}\n", "node 'D1'"),
    ("orphan_branch", "  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: sideways}\n",
     "bad branch 'sideways'"),
    ("nan", "  - {name: Kitchen, kind: destination, x: .nan, y: 0, parent: Home, branch: forward}\n",
     "node 'Kitchen'"),
    ("dest_parent", "  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward}\n"
                    "  - {name: D2, kind: destination, x: 2, y: 0, parent: D1, branch: left}\n",
     "destination must be a leaf"),
]


@pytest.mark.parametrize("label,body,expected", BAD, ids=[b[0] for b in BAD])
def test_malformed_map_exit_2_names_the_fault_and_writes_nothing(tool, tmp_path, label, body, expected):
    path = tmp_path / (label + ".yaml")
    path.write_text("name: t\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n" + body)
    before = sorted(os.listdir(tmp_path))
    rc, out, err = run(tool, str(path))
    assert rc == 2
    assert expected in err and str(path) in err
    assert json.loads(out.strip().splitlines()[-1])["valid"] is False
    assert sorted(os.listdir(tmp_path)) == before


def test_missing_file_and_bad_usage(tool, tmp_path):
    rc, _, err = run(tool, str(tmp_path / "nope.yaml"))
    assert rc == 2 and "cannot open" in err
    rc, _, err = run(tool)
    assert rc == 2 and "usage" in err

"""One verdict per file, whoever reads it: every map and world fixture, the shipped maps and their worlds, and the
probes of the loaders' edge cases go through every entry point that reads them, and all must accept or all refuse.

Maps:   validate_map (C++ tool), lifelong_nav.topomap.load_map (the binding), render_map and
        `transfer_metrics beta0` (the Python tools that read maps).
Worlds: world_file_check (sim::loadWorldFile as tb3_sim_node's init calls it, without the ROS master the node needs
        to start), lifelong_nav.world.load_world (the binding), render_map over a map that names the world.

The Python tools run in this process (their main(), through the same cli.run as on the command line) to keep the
suite short; test_cli_hostile.py runs them as programs.
"""

import glob
import importlib.machinery
import importlib.util
import os
import subprocess
import sys

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "src"))

from lifelong_nav import cli, transfer_metrics  # noqa: E402
from lifelong_nav.topomap import MapError, load_map  # noqa: E402
from lifelong_nav.world import WorldError, load_world  # noqa: E402

FIXTURES = os.path.join(REPO, "test", "fixtures")


def _rel(paths):
    return sorted(os.path.relpath(p, REPO) for p in paths)


MAP_FILES = _rel(glob.glob(os.path.join(FIXTURES, "maps", "*.yaml"))
                 + glob.glob(os.path.join(FIXTURES, "dqn", "*.yaml"))
                 + [p for p in glob.glob(os.path.join(REPO, "maps", "**", "*.yaml"), recursive=True)
                    if not p.endswith("_world.yaml") and not p.endswith("_places.yaml")])  # places: grid_to_topomap
WORLD_FILES = _rel(glob.glob(os.path.join(FIXTURES, "worlds", "**", "*.yaml"), recursive=True)
                   + glob.glob(os.path.join(REPO, "maps", "**", "*_world.yaml"), recursive=True))

# A valid world file whose spawn pose lies in a wall: every loader accepts it; tb3_sim_node then refuses it when it
# builds the physics world from it (sim::World), which is the simulator's check, not the file format's.
LOADER_VALID_WORLDS = {"test/fixtures/worlds/invalid/spawn_in_wall.yaml"}

# The loaders' edge cases (issue 13's probes, their world counterparts, bytes that are not UTF-8). Which way each
# goes is the core loader's rule (docs/map_format.md, docs/world_format.md); here only the agreement of the entry
# points is checked.
MAP_HEAD = "name: probe\nnodes:\n"
HOME = "  - {name: Home, kind: home, x: 0.0, y: 0.0}\n"
DEST = "  - {name: D1, kind: destination, x: 1.0, y: 0.0, parent: Home, branch: forward}\n"
MAP_PROBES = {
    "duplicate_key": MAP_HEAD + HOME + "  - {name: D1, kind: destination, x: 1.0, x: 2.0, y: 0, parent: Home, "
                                       "branch: forward}\n",
    "via_null": MAP_HEAD + HOME + "  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward, "
                                  "via: null}\n",
    "home_branch_null": MAP_HEAD + "  - {name: Home, kind: home, x: 0.0, y: 0.0, branch: null}\n" + DEST,
    "x_string": MAP_HEAD + HOME + "  - {name: D1, kind: destination, x: \"1.0\", y: 0, parent: Home, "
                                  "branch: forward}\n",
    "map_name_number": "name: 123\nnodes:\n" + HOME + DEST,
    "node_name_integer": MAP_HEAD + HOME + "  - {name: 123, kind: destination, x: 1, y: 0, parent: Home, "
                                           "branch: forward}\n",
    "frame_id_empty": "name: probe\nframe_id: \"\"\nnodes:\n" + HOME + DEST,
    "nodes_null": "name: probe\nnodes: null\n",
    "map_name_latin1": b"name: caf\xe9\nnodes:\n" + (HOME + DEST).encode(),
    "node_name_latin1": (MAP_HEAD + HOME).encode()
    + b"  - {name: D\xe9, kind: destination, x: 1, y: 0, parent: Home, branch: forward}\n",
    "deep_nesting": MAP_HEAD + HOME + "  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward, "
                                      "via: " + "[" * 5000 + "]" * 5000 + "}\n",
}
WORLD_PROBES = {
    "duplicate_key": "walls:\n  - {x: 0, x: 1, y: 0, length: 1, thickness: 0.1}\n",
    "frame_id_empty": "frame_id: \"\"\n",
    "x_string": "walls:\n  - {x: \"1.0\", y: 0, length: 1, thickness: 0.1}\n",
    "walls_null": "walls: null\n",
    "obstacle_name_number": "obstacles:\n  - {name: 123, x: 0, y: 0, size_x: 1, size_y: 1}\n",
    "frame_id_latin1": b"frame_id: m\xe9\n",
    "obstacle_name_latin1": b"obstacles:\n  - {name: caf\xe9, x: 0, y: 0, size_x: 1, size_y: 1}\n",
    "deep_nesting": "walls: " + "[" * 5000 + "]" * 5000 + "\n",
}


def _verdict(ok):
    return "accepted" if ok else "refused"


def _exit_verdict(rc, what):
    assert rc in (0, 2), "%s exited %r (0 or 2 expected)" % (what, rc)
    return _verdict(rc == 0)


def _script(name):
    loader = importlib.machinery.SourceFileLoader("lifelong_nav_script_" + name, os.path.join(REPO, "scripts", name))
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(loader.name, loader))
    loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def render_map():
    return _script("render_map")


@pytest.fixture(scope="module")
def world_file_check(build_dir):
    p = os.path.join(build_dir, "test_bin", "world_file_check")
    assert os.access(p, os.X_OK), "%s is not built (run make build)" % p
    return p


def _run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True,
                       errors="backslashreplace", timeout=60)
    return p.returncode, p.stderr


def _binding_verdict(load, error, path):
    try:
        load(path)
    except error:
        return "refused"
    return "accepted"


def map_verdicts(path, tool, render_map, out_dir, capsys):
    v = {"validate_map": _exit_verdict(_run([tool("validate_map"), path])[0], "validate_map"),
         "binding": _binding_verdict(load_map, MapError, path)}
    os.makedirs(out_dir)
    rc = cli.run("render_map", render_map.main, [path, "--tree", os.path.join(out_dir, "t.png"),
                                                 "--plan", os.path.join(out_dir, "p.png")])
    v["render_map"] = _exit_verdict(rc, "render_map")
    rc = cli.run("transfer_metrics", transfer_metrics.main, ["beta0", path, path])
    v["transfer_metrics beta0"] = _exit_verdict(rc, "transfer_metrics")
    capsys.readouterr()
    return v


def world_verdicts(path, world_file_check, render_map, out_dir, capsys):
    v = {"sim::loadWorldFile": _exit_verdict(_run([world_file_check, path])[0], "world_file_check"),
         "binding": _binding_verdict(load_world, WorldError, path)}
    os.makedirs(out_dir)
    holder = os.path.join(out_dir, "holder.yaml")
    with open(holder, "w") as f:
        f.write("name: holder\nworld: %s\nnodes:\n%s%s" % (os.path.abspath(path), HOME, DEST))
    rc = cli.run("render_map", render_map.main, [holder, "--out-dir", out_dir])
    v["render_map"] = _exit_verdict(rc, "render_map")
    capsys.readouterr()
    return v


@pytest.mark.parametrize("rel", MAP_FILES)
def test_every_entry_point_gives_a_map_file_the_same_verdict(rel, tool, render_map, tmp_path, capsys):
    v = map_verdicts(os.path.join(REPO, rel), tool, render_map, str(tmp_path / "out"), capsys)
    expected = "refused" if os.path.basename(rel).startswith("bad_") else "accepted"
    assert v == dict.fromkeys(v, expected)


@pytest.mark.parametrize("rel", WORLD_FILES)
def test_every_entry_point_gives_a_world_file_the_same_verdict(rel, world_file_check, render_map, tmp_path, capsys):
    v = world_verdicts(os.path.join(REPO, rel), world_file_check, render_map, str(tmp_path / "out"), capsys)
    refused = "/invalid/" in rel and rel not in LOADER_VALID_WORLDS
    assert v == dict.fromkeys(v, "refused" if refused else "accepted")


@pytest.mark.parametrize("kind,probe", [("map", p) for p in sorted(MAP_PROBES)]
                         + [("world", p) for p in sorted(WORLD_PROBES)])
def test_probes_get_one_verdict(kind, probe, tool, world_file_check, render_map, tmp_path, capsys):
    path = str(tmp_path / ("probe_%s%s.yaml" % (probe, "" if kind == "map" else "_world")))
    content = (MAP_PROBES if kind == "map" else WORLD_PROBES)[probe]
    with open(path, "wb") as f:
        f.write(content if isinstance(content, bytes) else content.encode())
    out = str(tmp_path / "out")
    if kind == "map":
        v = map_verdicts(path, tool, render_map, out, capsys)
    else:
        v = world_verdicts(path, world_file_check, render_map, out, capsys)
    assert len(set(v.values())) == 1, v


def test_the_fixture_lists_are_complete():
    """Nothing silently left out: every fixture folder and every shipped map is in the lists."""
    assert len(MAP_FILES) >= 40 and len(WORLD_FILES) >= 25
    assert "maps/maze.yaml" in MAP_FILES and "maps/lifelong/hospital_5_vaccination.yaml" in MAP_FILES
    assert "maps/maze_world.yaml" in WORLD_FILES and "test/fixtures/worlds/invalid/not_yaml.yaml" in WORLD_FILES

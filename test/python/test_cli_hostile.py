"""The Python command-line tools on hostile input (docs/cli.md): never a traceback, one line naming the fault, exit 2,
and nothing written -- not even half of a pair of outputs."""

import os
import shutil
import subprocess
import sys

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MAPS = os.path.join(REPO, "maps")
GRID = os.path.join(REPO, "data", "movingai", "maze512-32-0.map")
SMALL_MAP = "name: small\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n" \
            "  - {name: D1, kind: destination, x: 1, y: 0, parent: Home, branch: forward}\n"


def tool(name, *args, env=None):
    p = subprocess.run([sys.executable, os.path.join(REPO, "scripts", name)] + [str(a) for a in args],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True, timeout=120, env=env)
    return p


def refused(p, prog, *words):
    """Exit 2, no stdout, and on stderr only `prog: ...` lines (progress, then the one message) -- the last holds
    every word."""
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr and p.stdout == ""
    lines = p.stderr.splitlines()
    assert lines and all(ln.startswith(prog + ": ") for ln in lines), p.stderr
    for w in words:
        assert w in lines[-1], (w, lines[-1])
    return lines[-1]


def tree_of(path):
    return sorted(os.path.relpath(os.path.join(d, f), str(path)) for d, _, fs in os.walk(str(path)) for f in fs)


@pytest.fixture
def house(tmp_path):
    """A copy of the house map and its world in tmp_path/in."""
    d = tmp_path / "in"
    d.mkdir()
    for f in ("house.yaml", "house_world.yaml"):
        shutil.copy(os.path.join(MAPS, f), str(d / f))
    return d


# -- render_map -------------------------------------------------------------------------------------------------

def test_render_map_output_in_a_missing_folder_or_onto_a_folder(house, tmp_path):
    m = house / "house.yaml"
    before = tree_of(tmp_path)
    refused(tool("render_map", m, "--tree", tmp_path / "no" / "t.png", "--plan", tmp_path / "p.png"),
            "render_map", "does not exist")
    refused(tool("render_map", m, "--out-dir", tmp_path / "nowhere"), "render_map", "does not exist")
    refused(tool("render_map", m, "--out-dir", m), "render_map", "is not a folder")
    (tmp_path / "dir.png").mkdir()
    refused(tool("render_map", m, "--tree", tmp_path / "t.png", "--plan", tmp_path / "dir.png"),
            "render_map", "dir.png", "folder")
    assert tree_of(tmp_path) == before  # not even the tree PNG of a pair


@pytest.mark.parametrize("which", ["--tree", "--plan"])
def test_render_map_never_overwrites_its_map_or_world(house, tmp_path, which):
    m, w = house / "house.yaml", house / "house_world.yaml"
    text, wtext = m.read_text(), w.read_text()
    other = "--plan" if which == "--tree" else "--tree"
    refused(tool("render_map", m, which, m, other, tmp_path / "x.png"), "render_map", "input of this run")
    refused(tool("render_map", m, which, w, other, tmp_path / "x.png"), "render_map", "input of this run")
    refused(tool("render_map", m, "--tree", tmp_path / "x.png", "--plan", tmp_path / "x.png"), "render_map",
            "same file")
    assert m.read_text() == text and w.read_text() == wtext and not (tmp_path / "x.png").exists()


def test_render_map_refuses_a_world_that_is_a_fifo_or_a_device(tmp_path):
    os.mkfifo(str(tmp_path / "w.fifo"))  # nobody writes: reading it would block for ever
    for world, kind in ((tmp_path / "w.fifo", "FIFO"), ("/dev/zero", "character device"), (tmp_path, "folder")):
        m = tmp_path / "m.yaml"
        m.write_text("world: %s\n" % world + SMALL_MAP)
        refused(tool("render_map", m, "--out-dir", tmp_path), "render_map", str(world), kind)
    refused(tool("render_map", tmp_path / "w.fifo", "--out-dir", tmp_path), "render_map", "FIFO")
    refused(tool("render_map", "/dev/null", "--out-dir", tmp_path), "render_map", "character device")
    assert not [f for f in os.listdir(str(tmp_path)) if f.endswith(".png")]


def test_render_map_refuses_deep_nesting(tmp_path):
    m = tmp_path / "deep.yaml"
    m.write_text(SMALL_MAP.replace("branch: forward}", "branch: forward, via: %s%s}" % ("[" * 20000, "]" * 20000)))
    refused(tool("render_map", m, "--out-dir", tmp_path), "render_map", "deep.yaml")
    w = tmp_path / "deep_world.yaml"
    w.write_text("walls: " + "{a: " * 20000 + "1" + "}" * 20000 + "\n")
    m.write_text("world: deep_world.yaml\n" + SMALL_MAP)
    refused(tool("render_map", m, "--out-dir", tmp_path), "render_map", "deep_world.yaml")


def test_render_map_refuses_a_map_name_that_would_leave_the_out_dir(tmp_path):
    out = tmp_path / "a" / "b"
    out.mkdir(parents=True)
    for name in ("../../escaped", "sub/x", ".."):
        m = tmp_path / "m.yaml"
        m.write_text(SMALL_MAP.replace("name: small", "name: '%s'" % name))
        refused(tool("render_map", m, "--out-dir", out), "render_map", "--out-dir", "--tree")
    assert tree_of(tmp_path) == ["m.yaml"]


# -- maze_to_topomap ---------------------------------------------------------------------------------------------

def test_maze_to_topomap_leaves_no_world_behind_when_the_map_cannot_be_written(tmp_path):
    (tmp_path / "m.yaml").mkdir()  # the map's path is taken by a folder
    refused(tool("maze_to_topomap", GRID, "--destinations", 3, "--out", tmp_path / "m.yaml"), "maze_to_topomap",
            "m.yaml", "folder")
    assert tree_of(tmp_path) == []  # in particular no m_world.yaml
    (tmp_path / "n_world.yaml").mkdir()  # and the other way round: the world cannot be written
    refused(tool("maze_to_topomap", GRID, "--destinations", 3, "--out", tmp_path / "n.yaml"), "maze_to_topomap",
            "n_world.yaml", "folder")
    assert not (tmp_path / "n.yaml").exists()


def test_maze_to_topomap_never_overwrites_its_grid(tmp_path):
    for grid_name, out in (("g.yaml", "g.yaml"), ("m_world.yaml", "m.yaml")):
        grid = tmp_path / grid_name
        shutil.copy(GRID, str(grid))
        refused(tool("maze_to_topomap", grid, "--destinations", 3, "--out", tmp_path / out), "maze_to_topomap",
                "input of this run")
        with open(GRID) as a:
            assert grid.read_text() == a.read()
        grid.unlink()


def test_maze_to_topomap_refuses_a_grid_that_is_not_a_regular_file(tmp_path):
    os.mkfifo(str(tmp_path / "g.map"))
    for grid, kind in ((tmp_path / "g.map", "FIFO"), ("/dev/zero", "character device"), (tmp_path, "folder")):
        refused(tool("maze_to_topomap", grid, "--destinations", 3, "--out", tmp_path / "m.yaml"), "maze_to_topomap",
                str(grid), kind)
    assert tree_of(tmp_path) == ["g.map"]  # the FIFO, and nothing written


def test_maze_to_topomap_out_in_a_folder_that_is_a_file(tmp_path):
    (tmp_path / "f").write_text("x")
    refused(tool("maze_to_topomap", GRID, "--destinations", 3, "--out", tmp_path / "f" / "m.yaml"), "maze_to_topomap",
            "not a folder")


# -- build_maps / build_transfer_maps ----------------------------------------------------------------------------

def test_build_maps_bad_folders_and_names(tmp_path):
    (tmp_path / "f").write_text("x")
    refused(tool("build_maps", "--out-dir", tmp_path / "missing"), "build_maps", "does not exist")
    refused(tool("build_maps", "--out-dir", tmp_path / "f"), "build_maps", "not a folder")
    refused(tool("build_maps", "--out-dir", tmp_path, "castle"), "build_maps", "unknown building 'castle'")
    refused(tool("build_maps", "--out-dir", tmp_path, "--docs", tmp_path / "img"), "build_maps", "--docs",
            "no such folder")
    (tmp_path / "house_world.yaml").mkdir()  # one output of three buildings cannot be written: none is
    refused(tool("build_maps", "--out-dir", tmp_path), "build_maps", "house_world.yaml", "folder")
    assert tree_of(tmp_path) == ["f"]


def test_build_transfer_maps_bad_folders(tmp_path):
    refused(tool("build_transfer_maps", "--out-dir", tmp_path / "missing"), "build_transfer_maps", "no such folder")
    (tmp_path / "lifelong").write_text("in the way")
    refused(tool("build_transfer_maps", "--out-dir", tmp_path), "build_transfer_maps", "lifelong")
    assert tree_of(tmp_path) == ["lifelong"]


# -- every tool: a missing binding ---------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["render_map", "maze_to_topomap", "build_maps", "build_transfer_maps"])
def test_a_missing_binding_is_one_message(name, tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    args = {"render_map": [os.path.join(MAPS, "house.yaml"), "--out-dir", tmp_path],
            "maze_to_topomap": [GRID, "--destinations", 3, "--out", tmp_path / "m.yaml"],
            "build_maps": ["--out-dir", tmp_path], "build_transfer_maps": ["--out-dir", tmp_path]}[name]
    p = tool(name, *args, env=env)
    refused(p, name, "lifelong_nav._core", "make build")
    assert tree_of(tmp_path) == []

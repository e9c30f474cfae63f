"""bench/gen_maze.py (docs/dqn.md, "Held-out mazes"): perfect mazes in the Moving AI maze512 layout.

maze_to_topomap is the judge: it refuses a grid whose pixels do not fit the cell pattern or whose cells hold a loop,
so a grid it converts is a tree in the layout the shipped grids have.
"""

import json
import os
import subprocess
import sys

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
GEN = os.path.join(REPO, "bench", "gen_maze.py")
TOOL = os.path.join(REPO, "scripts", "maze_to_topomap")


def gen(tmp_path, name, *args):
    out = tmp_path / name
    proc = subprocess.run([sys.executable, GEN, "--out", str(out)] + [str(a) for a in args], capture_output=True,
                          text=True, timeout=60)
    return proc, out


def convert(tmp_path, grid, k=10):
    out = tmp_path / (grid.stem + ".yaml")
    proc = subprocess.run([sys.executable, TOOL, str(grid), "--destinations", str(k), "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("corridor,size", [(8, 256), (16, 512)])
def test_a_generated_maze_converts_with_the_moving_ai_share_of_junctions_and_dead_ends(tmp_path, corridor, size):
    proc, grid = gen(tmp_path, "m.map", "--corridor", corridor, "--seed", 1, "--size", size)
    assert proc.returncode == 0, proc.stderr
    made = json.loads(proc.stdout.strip().splitlines()[-1])
    res = convert(tmp_path, grid)
    assert res["pitch"] == corridor + 1
    assert res["cells"] == made["cells"]
    # maze512-16-0 and maze512-8-0 have 34.5 % and 33.7 % of their cells as junctions or dead ends
    share = (res["junctions"] + res["dead_ends"]) / float(res["cells"])
    assert 0.30 < share < 0.40, share


def test_the_same_seed_gives_the_same_grid_and_another_seed_another(tmp_path):
    a = gen(tmp_path, "a.map", "--corridor", 8, "--seed", 5, "--size", 128)[1].read_bytes()
    b = gen(tmp_path, "b.map", "--corridor", 8, "--seed", 5, "--size", 128)[1].read_bytes()
    c = gen(tmp_path, "c.map", "--corridor", 8, "--seed", 6, "--size", 128)[1].read_bytes()
    assert a == b
    assert a != c


def test_newest_first_carves_longer_corridors_than_random_first(tmp_path):
    dfs = convert(tmp_path, gen(tmp_path, "dfs.map", "--corridor", 4, "--seed", 2, "--size", 256, "--newest", 1)[1])
    prim = convert(tmp_path, gen(tmp_path, "prim.map", "--corridor", 4, "--seed", 2, "--size", 256, "--newest", 0)[1])
    assert dfs["cells"] == prim["cells"]
    assert dfs["junctions"] + dfs["dead_ends"] < 0.3 * dfs["cells"] < prim["junctions"] + prim["dead_ends"]


@pytest.mark.parametrize("args", [["--corridor", 0, "--seed", 1], ["--corridor", 8, "--seed", 1, "--newest", 1.5],
                                  ["--corridor", 8, "--seed", 1, "--size", 9], ["--seed", 1]])
def test_bad_arguments_exit_2_without_writing(tmp_path, args):
    proc, out = gen(tmp_path, "bad.map", *args)
    assert proc.returncode == 2
    assert "gen_maze.py" in proc.stderr
    assert not out.exists()

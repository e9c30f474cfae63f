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


def _open_walls(path):
    """Open interior wall segments of a pitch-p maze grid (read from the text: the first pixel of each segment)."""
    lines = open(path).read().splitlines()
    rows = lines[4:]
    return rows


def test_braid_opens_that_share_of_the_closed_walls_and_makes_loops(tmp_path):
    perfect = gen(tmp_path, "p.map", "--corridor", 8, "--seed", 3, "--size", 128)[1]
    braided = gen(tmp_path, "b.map", "--corridor", 8, "--seed", 3, "--size", 128, "--braid", 0.2)[1]
    p, b = _open_walls(perfect), _open_walls(braided)
    n = (128 - 1 + 8) // 9  # cells per side
    cells = n * n
    free_p = sum(r.count(".") for r in p)
    free_b = sum(r.count(".") for r in b)
    # each opened wall segment frees one corridor width of pixels (8 here), never removes free space
    assert all(cp == "@" or cb == "." for rp, rb in zip(p, b) for cp, cb in zip(rp, rb))
    opened = (free_b - free_p) / 8.0
    interior = 2 * n * (n - 1)  # wall segments between two cells of the grid
    closed = interior - (cells - 1)  # a perfect maze opens cells - 1 of them
    assert opened == pytest.approx(round(0.2 * closed), abs=2)
    # and a braided maze is no tree: maze_to_topomap refuses it for its loops
    proc = subprocess.run([sys.executable, TOOL, str(braided), "--destinations", "3", "--out", str(tmp_path / "b.yaml")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "loop" in proc.stderr


def test_grid_out_writes_a_map_server_grid_with_1_6_m_corridors(tmp_path):
    from PIL import Image
    import yaml
    proc, out = gen(tmp_path, "g.map", "--corridor", 8, "--seed", 3, "--size", 64, "--braid", 0.1,
                    "--grid-out", tmp_path / "g.yaml")
    assert proc.returncode == 0, proc.stderr
    doc = yaml.safe_load(open(tmp_path / "g.yaml"))
    assert doc["image"] == "g.pgm" and doc["resolution"] == 0.05 and doc["origin"] == [0.0, 0.0, 0.0]
    im = Image.open(tmp_path / "g.pgm")
    assert im.format == "PPM" and im.mode == "L" and im.size == (64 * 4, 64 * 4)  # 8 px -> 1.6 m at 0.05 m: k = 4
    rows = open(out).read().splitlines()[4:]
    a = list(im.getdata())
    for r in (0, 5, 37):
        for c in (0, 9, 40):
            assert a[(4 * r + 2) * 256 + 4 * c + 1] == (0 if rows[r][c] == "@" else 254)

"""maze_to_topomap (docs/maps.md, docs/cli.md): Moving AI grid -> topological tree + world.

The expected junctions and dead ends are counted here straight from the grid text, sampling
pixels at the cell pitch the data README states, independently of the tool's lattice detection.
"""

import json
import math
import os
import subprocess
import sys

import pytest
import yaml

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "src"))

from lifelong_nav.topomap import branch_mismatches, load_map  # noqa: E402
from lifelong_nav.world import load_world, segment_box_distance  # noqa: E402

TOOL = os.path.join(REPO, "scripts", "maze_to_topomap")
GRIDS = os.path.join(REPO, "data", "movingai")


def run_tool(*args):
    proc = subprocess.run([sys.executable, TOOL] + [str(a) for a in args], capture_output=True, text=True,
                          timeout=120)
    result = None
    if proc.returncode == 0:
        result = json.loads(proc.stdout.strip().splitlines()[-1])
    return proc, result


def grid_rows(path):
    lines = open(path).read().splitlines()
    h, w = int(lines[1].split()[1]), int(lines[2].split()[1])
    rows = lines[4:4 + h]
    assert len(rows) == h and all(len(r) == w for r in rows)
    return rows


def grid_cells(rows, pitch):
    """Cells (i, j) -> list of open directions, reading pixels: walls on rows/columns k*pitch."""
    H, W = len(rows), len(rows[0])
    n_r = len(range(1, H, pitch))
    n_c = len(range(1, W, pitch))

    def centre(i, n):  # a pixel in the middle of the cell's in-grid interior
        a = 1 + pitch * i
        b = min(a + pitch - 1, n)
        return (a + b - 1) // 2

    cells = {}
    for i in range(n_r):
        for j in range(n_c):
            r, c = centre(i, H), centre(j, W)
            assert rows[r][c] == "."
            dirs = []
            if i > 0 and rows[pitch * i][c] == ".":
                dirs.append((-1, 0))
            if i + 1 < n_r and rows[pitch * (i + 1)][c] == ".":
                dirs.append((1, 0))
            if j > 0 and rows[r][pitch * j] == ".":
                dirs.append((0, -1))
            if j + 1 < n_c and rows[r][pitch * (j + 1)] == ".":
                dirs.append((0, 1))
            cells[(i, j)] = dirs
    return cells


def cell_pose(rows, pitch, cell, metres):
    """Expected node pose: centre of the cell's in-grid interior, y up, metres."""
    H, W = len(rows), len(rows[0])
    ra = 1 + pitch * cell[0]
    rb = min(ra + pitch - 1, H)
    ca = 1 + pitch * cell[1]
    cb = min(ca + pitch - 1, W)
    s = metres / pitch
    return ((ca + cb) / 2.0 * s, (H - (ra + rb) / 2.0) * s)


def synthetic_grid(n_r, n_c, passages, corridor=3, blocked_cells=()):
    """A Moving AI map of n_r x n_c cells; ``passages`` = set of ((i, j), (i2, j2)) open walls."""
    p = corridor + 1
    H, W = n_r * p + 1, n_c * p + 1
    g = [["@"] * W for _ in range(H)]
    for i in range(n_r):
        for j in range(n_c):
            if (i, j) in blocked_cells:
                continue
            for r in range(1 + p * i, p * (i + 1)):
                for c in range(1 + p * j, p * (j + 1)):
                    g[r][c] = "."
    for (a, b) in passages:
        (i, j), (i2, j2) = sorted([a, b])
        if i2 == i + 1 and j2 == j:
            for c in range(1 + p * j, p * (j + 1)):
                g[p * i2][c] = "."
        elif i2 == i and j2 == j + 1:
            for r in range(1 + p * i, p * (i + 1)):
                g[r][p * j2] = "."
        else:
            raise ValueError("not neighbours: %s %s" % (a, b))
    return "type octile\nheight %d\nwidth %d\nmap\n%s\n" % (H, W, "\n".join("".join(r) for r in g))


def random_maze(corridor, size, seed):
    """A Moving AI style perfect maze (depth-first): walls on rows/columns k*pitch, cut at ``size``."""
    import random
    p = corridor + 1
    n = len(range(1, size, p))
    rnd = random.Random(seed)
    g = [["@"] * size for _ in range(size)]

    def fill(r0, r1, c0, c1):
        for r in range(r0, min(r1, size)):
            for c in range(c0, min(c1, size)):
                g[r][c] = "."
    for i in range(n):
        for j in range(n):
            fill(1 + p * i, 1 + p * i + corridor, 1 + p * j, 1 + p * j + corridor)
    seen, stack = {(0, 0)}, [(0, 0)]
    while stack:
        i, j = stack[-1]
        nb = [(i + a, j + b) for a, b in ((1, 0), (-1, 0), (0, 1), (0, -1))
              if 0 <= i + a < n and 0 <= j + b < n and (i + a, j + b) not in seen]
        if not nb:
            stack.pop()
            continue
        a, b = rnd.choice(nb)
        seen.add((a, b))
        stack.append((a, b))
        if a != i:
            fill(p * max(i, a), p * max(i, a) + 1, 1 + p * j, 1 + p * j + corridor)
        else:
            fill(1 + p * i, 1 + p * i + corridor, p * max(j, b), p * max(j, b) + 1)
    return "type octile\nheight %d\nwidth %d\nmap\n%s\n" % (size, size, "\n".join("".join(r) for r in g))


@pytest.mark.parametrize("corridor,size", [(1, 41), (2, 63), (4, 70), (8, 95), (5, 77)])
def test_other_corridor_widths_and_cut_grids(tmp_path, corridor, size):
    """Mazes of other widths (Moving AI also ships 1, 2, 4, 8) and grids cut mid-cell."""
    grid = tmp_path / "g.map"
    text = random_maze(corridor, size, seed=corridor)
    grid.write_text(text)
    cells = grid_cells(text.splitlines()[4:], corridor + 1)
    keep = sum(1 for d in cells.values() if len(d) != 2)
    out = tmp_path / "g.yaml"
    proc, res = run_tool(grid, "--destinations", 3, "--cell-metres", 1.0, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert res["pitch"] == corridor + 1 and res["cells"] == len(cells)
    m = load_map(str(out))
    assert m.num_nodes == keep and m.num_goals == 3
    assert branch_mismatches(m) == []


@pytest.fixture(scope="module")
def maze32(tmp_path_factory):
    out = tmp_path_factory.mktemp("m32") / "m32.yaml"
    proc, res = run_tool(os.path.join(GRIDS, "maze512-32-0.map"), "--destinations", 12, "--seed", 3, "--out", out)
    assert proc.returncode == 0, proc.stderr
    return out, res


@pytest.fixture(scope="module")
def maze16(tmp_path_factory):
    out = tmp_path_factory.mktemp("m16") / "m16.yaml"
    proc, res = run_tool(os.path.join(GRIDS, "maze512-16-0.map"), "--destinations", 40, "--cell-metres", 2.0,
                         "--out", out)
    assert proc.returncode == 0, proc.stderr
    return out, res


def _check_tree_holds_every_junction_and_dead_end(out, res, grid, pitch, k, metres):
    rows = grid_rows(os.path.join(GRIDS, grid))
    cells = grid_cells(rows, pitch)
    edges = sum(len(v) for v in cells.values()) // 2
    assert edges == len(cells) - 1  # the grid itself is a perfect maze (a tree)
    keep = {c for c, d in cells.items() if len(d) != 2}
    dead = {c for c, d in cells.items() if len(d) == 1}
    m = load_map(str(out))  # the strict loader accepts it: a valid tree
    assert m.num_nodes == len(keep) == res["nodes"]
    assert res["states"] == len(keep) + 1 and res["goals"] == k == m.num_goals
    want = {(round(x, 1), round(y, 1)): c for c, (x, y) in ((c, cell_pose(rows, pitch, c, metres)) for c in keep)}
    got = {(round(n.x, 1), round(n.y, 1)): n for n in m.nodes}
    assert set(got) == set(want)  # one node at the centre of every junction and dead end
    home_cell = want[(round(m.home.x, 1), round(m.home.y, 1))]
    assert home_cell in dead  # Home is a dead end
    assert list(m.home.children) == ["forward"]
    for g in m.goals:
        assert want[(round(g.x, 1), round(g.y, 1))] in dead and not g.children
    for n in m.nodes:  # junction / dead-end nodes keep the grid degree as tree degree
        deg = len(n.children) + (n.parent is not None)
        assert deg == len(cells[want[(round(n.x, 1), round(n.y, 1))]])
    assert branch_mismatches(m) == []
    return m


def test_maze32_0_tree_holds_every_junction_and_dead_end(maze32):
    out, res = maze32
    m = _check_tree_holds_every_junction_and_dead_end(out, res, "maze512-32-0.map", 33, 12, 1.5)
    assert m.num_nodes == 95  # data README


def test_maze16_0_tree_holds_every_junction_and_dead_end(maze16):
    out, res = maze16
    m = _check_tree_holds_every_junction_and_dead_end(out, res, "maze512-16-0.map", 17, 40, 2.0)
    assert m.num_nodes == 332  # data README


def test_via_points_are_the_corridor_corners(maze32):
    out, _ = maze32
    m = load_map(str(out))
    bends = 0
    for p, c in m.edges():
        pts = m.edge_polyline(c)
        for a, b in zip(pts[:-1], pts[1:]):
            assert a != b
            assert abs(a[0] - b[0]) < 1e-6 or abs(a[1] - b[1]) < 1e-6  # axis-aligned corridor legs
        for a, b, q in zip(pts[:-2], pts[1:-1], pts[2:]):
            straight = abs((b[0] - a[0]) * (q[1] - b[1]) - (b[1] - a[1]) * (q[0] - b[0])) < 1e-9
            assert not straight  # every via point is a real corner
            bends += 1
    assert bends > 20


def test_world_walls_cover_the_grid_walls_and_leave_corridors_free(maze32):
    out, res = maze32
    w = load_world(res["world"])
    m = load_map(str(out))
    assert m.world == res["world"]
    assert set(yaml.safe_load(open(res["world"]))) == {"frame_id", "robot", "walls", "obstacles"}
    # Every corridor leg keeps more than 0.3 m from every wall; walls are not thinner than 0.05 m.
    for p, c in m.edges():
        pts = m.edge_polyline(c)
        for a, b in zip(pts[:-1], pts[1:]):
            assert min(segment_box_distance(a, b, box) for box in w.walls) >= 0.3
    assert min(min(b.sx, b.sy) for b in w.walls) >= 0.05 - 1e-9
    # Blocked pixels are inside walls: the left/top border and a post in the grid.
    s = 1.5 / 33
    H = 512
    for px, py in ((0, 200), (300, 0), (33, 33), (33 * 5, 33 * 7)):
        pt = ((px + 0.5) * s, (H - py - 0.5) * s)
        assert any(segment_box_distance(pt, pt, b) == 0.0 for b in w.walls), (px, py)
    # ... and the cell centres are not.
    for n in m.nodes:
        assert min(segment_box_distance(n.pose, n.pose, b) for b in w.walls) > 0.3
    assert len(w.walls) < 400  # merged into few boxes, not one per pixel
    # The spawn pose is Home, facing its child.
    hx, hy, yaw = w.robot
    assert (round(hx, 3), round(hy, 3)) == (round(m.home.x, 3), round(m.home.y, 3))
    first = m.edge_polyline(m.home.children["forward"])[1]
    assert abs(math.atan2(first[1] - hy, first[0] - hx) - yaw) < 1e-3


def test_json_summary_and_seeded_determinism(tmp_path):
    grid = os.path.join(GRIDS, "maze512-32-0.map")
    a, b, c = tmp_path / "a.yaml", tmp_path / "b.yaml", tmp_path / "c.yaml"
    pa, ra = run_tool(grid, "--destinations", 10, "--seed", 7, "--out", a)
    pb, rb = run_tool(grid, "--destinations", 10, "--seed", 7, "--out", b)
    pc, rc = run_tool(grid, "--destinations", 10, "--seed", 8, "--out", c)
    assert pa.returncode == pb.returncode == pc.returncode == 0
    for key in ("nodes", "states", "goals", "waypoints", "depth", "out", "world"):
        assert key in ra
    assert ra["waypoints"] == ra["nodes"] - 1 - 10
    assert ra["out"] == str(a) and ra["world"] == str(tmp_path / "a_world.yaml")
    assert a.read_text().replace("a_world", "b_world").replace("name: a\n", "name: b\n") == b.read_text()
    goals = lambda p: {(n.x, n.y) for n in load_map(str(p)).goals}  # noqa: E731
    assert goals(a) == goals(b) != goals(c)
    assert "maze_to_topomap:" in pa.stderr  # progress on stderr


def test_shipped_maze_is_the_tool_output_for_maze512_32_6(tmp_path):
    out = tmp_path / "maze.yaml"
    proc, res = run_tool(os.path.join(GRIDS, "maze512-32-6.map"), "--destinations", 18, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert (res["nodes"], res["states"], res["goals"], res["waypoints"]) == (107, 108, 18, 88)
    assert out.read_text() == open(os.path.join(REPO, "maps", "maze.yaml")).read()
    assert (tmp_path / "maze_world.yaml").read_text() == open(os.path.join(REPO, "maps", "maze_world.yaml")).read()


def test_plus_junction_labels_left_forward_right(tmp_path):
    # A plus: centre (1, 1) joined to four arms; corner cells are solid.
    grid = tmp_path / "plus.map"
    grid.write_text(synthetic_grid(3, 3, {((0, 1), (1, 1)), ((1, 0), (1, 1)), ((1, 1), (1, 2)), ((1, 1), (2, 1))},
                                   blocked_cells={(0, 0), (0, 2), (2, 0), (2, 2)}))
    out = tmp_path / "plus.yaml"
    proc, res = run_tool(grid, "--destinations", 3, "--cell-metres", 2.0, "--out", out)
    assert proc.returncode == 0, proc.stderr
    m = load_map(str(out))
    assert (m.num_nodes, m.num_goals) == (5, 3)
    centre = m.by_name[m.home.children["forward"]]
    assert centre.kind == "waypoint" and set(centre.children) == {"left", "forward", "right"}
    # Home is the top arm (ties go to the top-left), so the robot enters the centre heading south
    # (-y): its left is east (+x), forward south, right west.
    assert m.home.y > centre.y
    L, F, R = (m.by_name[centre.children[b]] for b in ("left", "forward", "right"))
    assert L.x > centre.x and F.y < centre.y and R.x < centre.x
    assert branch_mismatches(m) == []


def test_corridor_cells_are_contracted_with_corner_via_points(tmp_path):
    # An S-shaped corridor: (0,0)-(0,1)-(0,2)-(1,2)-(1,1)-(1,0): only the two ends are nodes.
    grid = tmp_path / "s.map"
    grid.write_text(synthetic_grid(2, 3, {((0, 0), (0, 1)), ((0, 1), (0, 2)), ((0, 2), (1, 2)),
                                          ((1, 2), (1, 1)), ((1, 1), (1, 0))}))
    out = tmp_path / "s.yaml"
    proc, _ = run_tool(grid, "--destinations", 1, "--out", out)
    assert proc.returncode == 0, proc.stderr
    m = load_map(str(out))
    assert [n.name for n in m.nodes] == ["Home", "D1"]
    assert len(m.nodes[1].via) == 2  # the corners (0, 2) and (1, 2)


def test_grid_with_a_loop_is_refused_and_nothing_is_written(tmp_path):
    # 3 x 3 cells: a ring around the centre plus a spur into it -> one loop.
    ring = [((0, 0), (0, 1)), ((0, 1), (0, 2)), ((0, 2), (1, 2)), ((1, 2), (2, 2)), ((2, 2), (2, 1)),
            ((2, 1), (2, 0)), ((2, 0), (1, 0)), ((1, 0), (0, 0)), ((1, 1), (1, 2))]
    grid = tmp_path / "loop.map"
    grid.write_text(synthetic_grid(3, 3, set(ring)))
    out = tmp_path / "loop.yaml"
    proc, _ = run_tool(grid, "--destinations", 1, "--out", out)
    assert proc.returncode == 2
    assert "loop" in proc.stderr and "loop.map" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) <= 2  # progress line + one message
    assert sorted(os.listdir(tmp_path)) == ["loop.map"]  # no map, no world, no temp file


BAD_ARGS = {
    "missing grid": (["/nonexistent/maze.map", "--destinations", 3], "cannot open grid file"),
    "not a Moving AI map": (["@BADGRID", "--destinations", 3], "not a Moving AI map"),
    "too many destinations": ([os.path.join(GRIDS, "maze512-32-0.map"), "--destinations", 49], "dead ends"),
    "zero destinations": ([os.path.join(GRIDS, "maze512-32-0.map"), "--destinations", 0], "at least 1"),
    "bad cell metres": ([os.path.join(GRIDS, "maze512-32-0.map"), "--destinations", 3, "--cell-metres", -1],
                        "cell-metres"),
    "no destinations option": ([os.path.join(GRIDS, "maze512-32-0.map")], "--destinations"),
    "non-integer destinations": ([os.path.join(GRIDS, "maze512-32-0.map"), "--destinations", "many"], "invalid int"),
}


@pytest.mark.parametrize("case", sorted(BAD_ARGS))
def test_bad_arguments_exit_2_with_one_message(case, tmp_path):
    args, words = BAD_ARGS[case]
    bad = tmp_path / "bad.map"
    bad.write_text("this is not\na grid\n")
    args = [str(bad) if a == "@BADGRID" else a for a in args]
    out = tmp_path / "out.yaml"
    proc, _ = run_tool(*(args + ["--out", out]))
    assert proc.returncode == 2
    assert words in proc.stderr
    assert proc.stdout == ""
    assert not out.exists() and not (tmp_path / "out_world.yaml").exists()


def test_out_directory_must_exist(tmp_path):
    proc, _ = run_tool(os.path.join(GRIDS, "maze512-32-0.map"), "--destinations", 3,
                       "--out", tmp_path / "no" / "m.yaml")
    assert proc.returncode == 2 and "does not exist" in proc.stderr


def test_failed_run_leaves_an_existing_map_untouched(tmp_path):
    out = tmp_path / "m.yaml"
    out.write_text("precious\n")
    proc, _ = run_tool(os.path.join(GRIDS, "maze512-32-0.map"), "--destinations", 500, "--out", out)
    assert proc.returncode == 2
    assert out.read_text() == "precious\n"

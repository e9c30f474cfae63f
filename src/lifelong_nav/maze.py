"""Moving AI grid maze -> topological tree (docs/maps.md), ROS-free.

Pipeline: parse the ``.map`` grid; find the cell pitch (corridor width + wall thickness) and the
lattice offsets; check every pixel fits the cell pattern; build the cell graph (cells joined by
open wall segments); check it is a tree; keep junctions and dead ends as nodes (corridor cells
are contracted, corner cells become ``via`` points); root it at a dead end (Home); label every
child left/forward/right from the heading with which the robot enters its parent; pick K
destinations among the other dead ends (seeded); name nodes Home, V1.., D1.. in breadth-first
order; and build the world (walls = the grid's blocked pixels merged into boxes).

Map frame: x to the right of the grid, y up (REP 103) — grid rows are flipped; the origin is
the grid's bottom-left corner; one maze cell (pitch) is ``cell_metres`` metres.
"""

import math
import os
import random
from collections import deque

import numpy as np

from lifelong_nav.files import read_input
from lifelong_nav.topomap import Node, dump_map
from lifelong_nav.world import World, boxes_from_grid, dump_world

FREE_CHARS = set(".GS")  # Moving AI: '.', 'G' (ground) and 'S' (swamp) are passable
# Directions in grid terms: (d_row, d_col). Row grows downwards in the file.
NORTH, EAST, SOUTH, WEST = (-1, 0), (0, 1), (1, 0), (0, -1)
DIRS = (NORTH, EAST, SOUTH, WEST)
DIR_NAME = {NORTH: "north", EAST: "east", SOUTH: "south", WEST: "west"}


class MazeError(ValueError):
    """A grid that is not a Moving AI map, not a cell maze, has a loop, or cannot give K goals."""


def left_of(d):
    return (-d[1], d[0])


def right_of(d):
    return (d[1], -d[0])


def branch_of(heading, d):
    """Branch label of leaving in grid direction ``d`` after entering with ``heading``."""
    if d == heading:
        return "forward"
    if d == left_of(heading):
        return "left"
    if d == right_of(heading):
        return "right"
    raise ValueError("direction %s is backwards from heading %s" % (d, heading))


def parse_movingai(text, source="<grid>"):
    """Blocked-pixel array (bool, H x W, row 0 = first map row) of a Moving AI map text."""
    lines = text.splitlines()
    header = {}
    i = 0
    while i < len(lines) and lines[i].strip().lower() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0].lower()] = parts[1]
        elif parts:
            raise MazeError("%s: not a Moving AI map (unexpected header line %d: %r)" % (source, i + 1, lines[i][:40]))
        i += 1
    if i >= len(lines) or "type" not in header:
        raise MazeError("%s: not a Moving AI map (expected 'type', 'height', 'width', 'map' header)" % source)
    try:
        h, w = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise MazeError("%s: not a Moving AI map (missing or bad 'height'/'width')" % source)
    if h < 3 or w < 3:
        raise MazeError("%s: grid %d x %d is too small for a maze" % (source, h, w))
    rows = [ln.rstrip("\r") for ln in lines[i + 1:i + 1 + h]]
    if len(rows) != h:
        raise MazeError("%s: header says height %d but the map has %d rows" % (source, h, len(rows)))
    for r, ln in enumerate(rows):
        if len(ln) != w:
            raise MazeError("%s: map row %d has %d characters, header says width %d" % (source, r, len(ln), w))
    flat = np.frombuffer("".join(rows).encode("latin-1", "replace"), dtype=np.uint8).reshape(h, w)
    free = np.zeros((h, w), dtype=bool)
    for ch in FREE_CHARS:
        free |= flat == ord(ch)
    return ~free


def _runs(line):
    """(start, length) of the True runs of a 1-D bool array."""
    padded = np.concatenate(([False], line, [False]))
    d = np.diff(padded.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1)
    return starts, ends - starts


def _inner_runs(arr, value):
    """Runs of ``value`` along each row of ``arr`` that touch neither end: (start, length) arrays."""
    ss, ls = [], []
    n = arr.shape[1]
    for line in arr:
        starts, lengths = _runs(line == value)
        keep = (starts > 0) & (starts + lengths < n)
        ss.append(starts[keep])
        ls.append(lengths[keep])
    return np.concatenate(ss) if ss else np.zeros(0, int), np.concatenate(ls) if ls else np.zeros(0, int)


class CellGrid(object):
    """The maze's cell lattice: pitch ``p`` = corridor width ``w`` + wall thickness ``t``."""

    def __init__(self, blocked, source="<grid>"):
        self.blocked = blocked
        self.source = source
        H, W = blocked.shape
        fs, fl = _inner_runs(blocked, False)
        fs_t, fl_t = _inner_runs(blocked.T, False)
        bs, bl = _inner_runs(blocked, True)
        bs_t, bl_t = _inner_runs(blocked.T, True)
        if len(fl) == 0 or len(fl_t) == 0:
            raise MazeError("%s: no maze structure (no corridors between walls)" % source)
        # Openings in a wall line are exactly one corridor wide and every other free run is wider;
        # walls seen across are exactly one wall thick. Both are the shortest inner runs. (A tiny
        # maze may show no wall end-on; Moving AI walls are one pixel thick, and the pattern check
        # below refuses the grid if that guess is wrong.)
        self.w = int(min(fl.min(), fl_t.min()))
        inner_walls = np.concatenate((bl, bl_t))
        self.t = int(inner_walls.min()) if len(inner_walls) else 1
        self.p = self.w + self.t
        # A free run of exactly w starts right after a lattice line: that fixes the offsets.
        col_starts = fs[fl == self.w]
        row_starts = fs_t[fl_t == self.w]
        if len(col_starts) == 0 or len(row_starts) == 0:
            raise MazeError("%s: no maze structure (cannot find the cell lattice)" % source)
        self.oc = int((col_starts[0] - self.t) % self.p)
        self.orow = int((row_starts[0] - self.t) % self.p)
        self.H, self.W = H, W
        self.rows = self._spans(self.orow, H)  # interior pixel spans [a, b) of each cell row
        self.cols = self._spans(self.oc, W)
        self._check_pattern()

    def _spans(self, off, n):
        spans = []
        k = -1
        while True:
            a = off + k * self.p + self.t
            b = a + self.w
            if a >= n:
                break
            if b > 0:
                spans.append((max(a, 0), min(b, n)))
            k += 1
        return spans

    def _lines(self, spans, n):
        """Pixel spans [a, b) of the lattice lines just before each cell span and after the last."""
        out = [(max(a - self.t, 0), a) for a, _ in spans]
        last = spans[-1][1]
        out.append((last, min(last + self.t, n)))
        return out

    def _check_pattern(self):
        B = self.blocked
        nr, nc = len(self.rows), len(self.cols)
        self.cell_free = np.zeros((nr, nc), dtype=bool)
        for i, (ra, rb) in enumerate(self.rows):
            for j, (ca, cb) in enumerate(self.cols):
                block = B[ra:rb, ca:cb]
                if block.all():
                    continue
                if block.any():
                    r, c = np.argwhere(block)[0]
                    self._bad(ra + r, ca + c, "a blocked pixel inside a cell")
                self.cell_free[i, j] = True
        rlines = self._lines(self.rows, self.H)
        clines = self._lines(self.cols, self.W)
        for ra, rb in rlines:
            for ca, cb in clines:
                if rb > ra and cb > ca and not B[ra:rb, ca:cb].all():
                    r, c = np.argwhere(~B[ra:rb, ca:cb])[0]
                    self._bad(ra + r, ca + c, "a free pixel on a wall corner post")
        # open_e[i, j]: cell (i, j) joins (i, j+1); open_s[i, j]: cell (i, j) joins (i+1, j)
        self.open_e = np.zeros((nr, max(nc - 1, 0)), dtype=bool)
        self.open_s = np.zeros((max(nr - 1, 0), nc), dtype=bool)
        for i, (ra, rb) in enumerate(self.rows):
            for j in range(nc - 1):
                ca, cb = clines[j + 1]
                self.open_e[i, j] = self._segment(B[ra:rb, ca:cb], ra, ca)
        for i in range(nr - 1):
            ra, rb = rlines[i + 1]
            for j, (ca, cb) in enumerate(self.cols):
                self.open_s[i, j] = self._segment(B[ra:rb, ca:cb], ra, ca)

    def _segment(self, seg, r0, c0):
        if seg.all():
            return False
        if not seg.any():
            return True
        r, c = np.argwhere(seg != seg.flat[0])[0]
        self._bad(r0 + r, c0 + c, "a wall segment that is partly open")

    def _bad(self, r, c, what):
        raise MazeError("%s: not a cell maze with pitch %d (corridor %d + wall %d): pixel row %d, column %d is %s"
                        % (self.source, self.p, self.w, self.t, r, c, what))

    def neighbours(self, cell):
        i, j = cell
        out = []
        if i > 0 and self.open_s[i - 1, j]:
            out.append(NORTH)
        if j < self.open_e.shape[1] and self.open_e[i, j]:
            out.append(EAST)
        if i < self.open_s.shape[0] and self.open_s[i, j]:
            out.append(SOUTH)
        if j > 0 and self.open_e[i, j - 1]:
            out.append(WEST)
        return out

    def centre_px(self, cell):
        """Centre of the cell's in-grid interior, in pixel units (column, row from the top)."""
        (ra, rb), (ca, cb) = self.rows[cell[0]], self.cols[cell[1]]
        return (ca + cb) / 2.0, (ra + rb) / 2.0


class MazeTree(object):
    """Result of :func:`extract`: nodes (state order), world, and counts for the report."""

    def __init__(self, nodes, world, grid, stats):
        self.nodes = nodes
        self.world = world
        self.grid = grid
        self.stats = stats


def extract(blocked, destinations, seed=0, cell_metres=1.5, source="<grid>", min_wall=0.05):
    """Turn a blocked-pixel grid into a topological tree and its world (see the module doc)."""
    if cell_metres <= 0 or not math.isfinite(cell_metres):
        raise MazeError("--cell-metres must be a positive number, got %r" % cell_metres)
    g = CellGrid(blocked, source)
    cells = [tuple(c) for c in np.argwhere(g.cell_free)]
    if len(cells) < 2:
        raise MazeError("%s: fewer than two maze cells" % source)
    nbrs = {c: g.neighbours(c) for c in cells}
    _check_tree(cells, nbrs, source)
    dead_ends = [c for c in cells if len(nbrs[c]) == 1]
    junctions = [c for c in cells if len(nbrs[c]) >= 3]
    home = _pick_home(cells, nbrs, dead_ends)
    goal_cells = _pick_goals(dead_ends, home, destinations, seed, source)

    s = cell_metres / g.p  # metres per pixel

    def pose(cell):
        cx, cy = g.centre_px(cell)
        return (round(cx * s, 4), round((g.H - cy) * s, 4))

    records = _walk_tree(home, nbrs, pose, source)
    nodes = _tree_nodes(records, goal_cells, pose)
    world = _maze_world(blocked, g, s, pose(home), nodes, min_wall)
    depth = {}
    for i, (_, parent, _, _) in enumerate(records):
        depth[i] = 0 if parent is None else depth[parent] + 1
    stats = {
        "pitch": g.p, "corridor_px": g.w, "wall_px": g.t,
        "cells": len(cells), "cell_rows": len(g.rows), "cell_cols": len(g.cols),
        "junctions": len(junctions), "dead_ends": len(dead_ends),
        "home_cell": list(home), "depth": max(depth.values()),
    }
    return MazeTree(nodes, world, g, stats)


def _check_tree(cells, nbrs, source):
    """MazeError unless the cell graph is a tree: no loop (fewer passages than cells) and connected."""
    n_edges = sum(len(v) for v in nbrs.values()) // 2
    # Connectivity by BFS from the first cell.
    seen = {cells[0]}
    queue = deque([cells[0]])
    while queue:
        c = queue.popleft()
        for d in nbrs[c]:
            n = (c[0] + d[0], c[1] + d[1])
            if n not in seen:
                seen.add(n)
                queue.append(n)
    if n_edges >= len(cells):
        raise MazeError("%s: the maze has a loop (%d open passages between %d cells; a tree has %d), e.g. %s"
                        % (source, n_edges, len(cells), len(cells) - 1, _describe_cell(_find_loop_cell(cells, nbrs))))
    if len(seen) != len(cells):
        lone = next(c for c in cells if c not in seen)
        raise MazeError("%s: the maze is not connected: %s cannot be reached from %s"
                        % (source, _describe_cell(lone), _describe_cell(cells[0])))


def _pick_goals(dead_ends, home, destinations, seed, source):
    """The set of ``destinations`` dead ends other than Home, sampled with the seed."""
    if destinations < 1:
        raise MazeError("--destinations must be at least 1, got %d" % destinations)
    others = [c for c in dead_ends if c != home]
    if destinations > len(others):
        raise MazeError("%s: --destinations %d is more than the %d dead ends available besides Home"
                        % (source, destinations, len(others)))
    return set(random.Random(seed).sample(sorted(others), destinations))


def _walk_tree(home, nbrs, pose, source):
    """Breadth-first from Home over the node cells (junctions and dead ends), children left, forward, right:
    records (cell, parent record index, branch, via corners) in state order."""
    # Each queue entry: (node cell, heading entering it, parent index, branch, via).
    records = []  # (cell, parent_record, branch, via)
    home_dir = nbrs[home][0]
    queue = deque([(home, home_dir, None, None, [])])
    while queue:
        cell, heading, parent, branch, via = queue.popleft()
        idx = len(records)
        records.append((cell, parent, branch, via))
        outs = [d for d in nbrs[cell] if parent is None or d != (-heading[0], -heading[1])]
        if len(outs) > 3:
            raise MazeError("%s: junction %s has %d children; a node may have at most three (left, forward, right)"
                            % (source, _describe_cell(cell), len(outs)))
        labelled = [(branch_of(heading, d), d) for d in outs]
        order = {"left": 0, "forward": 1, "right": 2}
        for lab, d in sorted(labelled, key=lambda t: order[t[0]]):
            cur, step, corners = _follow_corridor(cell, d, nbrs, pose)
            queue.append((cur, step, idx, lab, corners))
    return records


def _follow_corridor(cell, d, nbrs, pose):
    """From ``cell`` in direction ``d`` along corridor cells to the next node cell: (that cell, the heading entering
    it, the poses of the corners passed)."""
    cur, step, corners = cell, d, []
    while True:
        cur = (cur[0] + step[0], cur[1] + step[1])
        nd = nbrs[cur]
        if len(nd) != 2:
            break
        nxt = next(e for e in nd if e != (-step[0], -step[1]))
        if nxt != step:
            corners.append(pose(cur))
        step = nxt
    return cur, step, corners


def _tree_nodes(records, goal_cells, pose):
    """The map's nodes in state order: Home, then V1.. (waypoints) and D1.. (destinations) as they come."""
    nodes = []
    nv = nd_ = 0
    names = []
    for cell, parent, branch, via in records:
        if parent is None:
            name, kind = "Home", "home"
        elif cell in goal_cells:
            nd_ += 1
            name, kind = "D%d" % nd_, "destination"
        else:
            nv += 1
            name, kind = "V%d" % nv, "waypoint"
        names.append(name)
        x, y = pose(cell)
        nodes.append(Node(name, kind, x, y, names[parent] if parent is not None else None, branch, via))
    return nodes


def _maze_world(blocked, g, s, home_xy, nodes, min_wall):
    """The world: the grid's walls as boxes, the robot at Home facing its child's first corner (or the child)."""
    # The blocked pixels, with a one-pixel frame outside the grid so that a truncated last
    # row or column of cells is closed too. Row order flipped so that row 0 is the lowest y.
    framed = np.ones((g.H + 2, g.W + 2), dtype=bool)
    framed[1:-1, 1:-1] = blocked
    walls = boxes_from_grid(framed[::-1].tolist(), -s, -s, s, min_thickness=min_wall)
    hx, hy = home_xy
    first = nodes[1] if len(nodes) > 1 else None
    tx, ty = (first.via[0] if first is not None and first.via else (first.x, first.y))
    return World("map", (hx, hy, round(math.atan2(ty - hy, tx - hx), 6)), walls, [])


def _pick_home(cells, nbrs, dead_ends):
    """The dead end of smallest eccentricity (shortest worst-case route); ties -> top-left-most.

    A central Home keeps episodes short; the choice depends only on the grid, not the seed.
    """
    def bfs(src):
        dist = {src: 0}
        q = deque([src])
        while q:
            c = q.popleft()
            for d in nbrs[c]:
                n = (c[0] + d[0], c[1] + d[1])
                if n not in dist:
                    dist[n] = dist[c] + 1
                    q.append(n)
        return dist
    # Eccentricity in a tree: the farthest cell from v is an end of a diameter path; with the two
    # diameter ends a, b, ecc(v) = max(d(v, a), d(v, b)). Two BFS instead of one per dead end.
    d0 = bfs(dead_ends[0] if dead_ends else cells[0])
    a = max(d0, key=lambda c: (d0[c], c))
    da = bfs(a)
    b = max(da, key=lambda c: (da[c], c))
    db = bfs(b)
    return min(sorted(dead_ends), key=lambda c: max(da[c], db[c]))


def _find_loop_cell(cells, nbrs):
    """A cell on a loop: peel dead ends repeatedly; what stays lies on (or between) loops."""
    deg = {c: len(nbrs[c]) for c in cells}
    q = deque(c for c in cells if deg[c] <= 1)
    removed = set()
    while q:
        c = q.popleft()
        if c in removed:
            continue
        removed.add(c)
        for d in nbrs[c]:
            n = (c[0] + d[0], c[1] + d[1])
            if n not in removed:
                deg[n] -= 1
                if deg[n] <= 1:
                    q.append(n)
    rest = sorted(c for c in cells if c not in removed)
    return rest[0] if rest else cells[0]


def _describe_cell(cell):
    return "cell (row %d, column %d)" % (int(cell[0]), int(cell[1]))


def load_grid(path):
    data = read_input(path, "grid file", MazeError)
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError:
        raise MazeError("%s: not a Moving AI map (not an ASCII text file)" % path)
    return parse_movingai(text, source=path)


def maze_files(grid_path, out_path, destinations, seed=0, cell_metres=1.5):
    """(map_text, world_text, tree) for ``grid_path``; nothing is written here."""
    tree = extract(load_grid(grid_path), destinations, seed, cell_metres, source=grid_path)
    name = os.path.splitext(os.path.basename(out_path))[0]
    world_name = "%s_world.yaml" % name
    st = tree.stats
    header = (
        "Maze: generated by maze_to_topomap from the Moving AI grid %s\n"
        "(N. Sturtevant, Benchmarks for Grid-Based Pathfinding, IEEE TCIAIG 4(2), 2012; ODC-By).\n"
        "%d x %d cells, pitch %d px (corridor %d + wall %d), %.3g m per cell; %d junctions + %d dead ends;\n"
        "Home = the most central dead end, %d destinations picked with seed %d. Walls in %s."
        % (os.path.basename(grid_path), st["cell_rows"], st["cell_cols"], st["pitch"], st["corridor_px"],
           st["wall_px"], cell_metres, st["junctions"], st["dead_ends"], destinations, seed, world_name))
    map_text = dump_map(name, tree.nodes, world_name, header=header)
    world_text = dump_world(tree.world, header="World of %s.yaml: the grid's walls as boxes, %.3g m per maze cell."
                            % (name, cell_metres))
    return map_text, world_text, tree

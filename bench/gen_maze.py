#!/usr/bin/python3
"""gen_maze.py --corridor W --seed S [--size N] [--newest P] [--braid B] --out FILE.map [--grid-out GRID.yaml]

A perfect maze (a tree of cells) in the layout of the Moving AI maze512-W-* grids (docs/maps.md): an N x N grid
of '@' walls and '.' floor, a wall row and column 0, square cells of W pixels at a pitch of W + 1 (one-pixel walls),
the last row and column of cells clipped by the grid's edge. It serves as a held-out maze for the large-map
recipe (docs/dqn.md, "Held-out mazes"): the repository carries only maze512-{32,16,8}-0, and a recipe tuned on
them must also hold on mazes it has never seen.

Carved by the growing-tree algorithm: from a random cell, repeatedly take a cell of the active list, the newest
with probability P and a random one otherwise, and open the wall to a random unvisited neighbour, or drop the
cell from the list when it has none. --braid B then opens a share B of the interior walls that are still closed
(chosen with the same seeded generator), which makes loops: a braided maze. P = 1 is a depth-first maze (long corridors, about 20 % of the cells are
junctions or dead ends), P = 0 a Prim-like one (about 50 %). The default 0.62 gives the 34-35 % of the Moving AI
grids (maze512-16-0: 332 of 961 cells; maze512-8-0: 1096 of 3249). Deterministic for a seed.
--grid-out also writes the maze as a map_server occupancy grid (GRID.yaml + GRID.pgm: free 254, walls 0) with
corridors of --corridor-metres (default 1.6 m) at --resolution (default 0.05 m; each maze pixel becomes k x k cells,
k = round(corridor metres / corridor / resolution)), the input of grid_to_topomap (docs/grid_topomap.md). One JSON object on
the last stdout line; exit 2 with one message on bad arguments or an output it cannot write.
"""
import json
import os
import random
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "src"))

from lifelong_nav.cli import ArgumentParser, run  # noqa: E402

PROG = "gen_maze.py"


def generate(corridor, seed, size=512, newest=0.62, braid=0.0):
    """The grid as a list of strings (row 0 first) and the number of cells per side."""
    pitch = corridor + 1
    n = (size - 1 + pitch - 1) // pitch  # cells per side, the last one possibly clipped
    g = [bytearray(b"@" * size) for _ in range(size)]

    def carve(r0, c0, r1, c1):
        for r in range(max(r0, 1), min(r1, size)):
            g[r][max(c0, 1):min(c1, size)] = b"." * (min(c1, size) - max(c0, 1))

    for i in range(n):
        for j in range(n):
            carve(1 + i * pitch, 1 + j * pitch, 1 + i * pitch + corridor, 1 + j * pitch + corridor)
    rng = random.Random(seed)
    seen = [[False] * n for _ in range(n)]
    start = (rng.randrange(n), rng.randrange(n))
    seen[start[0]][start[1]] = True
    active = [start]
    while active:
        k = len(active) - 1 if rng.random() < newest else rng.randrange(len(active))
        i, j = active[k]
        free = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= i + di < n and 0 <= j + dj < n and not seen[i + di][j + dj]]
        if not free:
            active.pop(k)
            continue
        a, b = rng.choice(free)
        seen[a][b] = True
        active.append((a, b))
        if a != i:  # the wall row between two cells of one column
            r = 1 + min(i, a) * pitch + corridor
            carve(r, 1 + j * pitch, r + 1, 1 + j * pitch + corridor)
        else:  # the wall column between two cells of one row
            c = 1 + min(j, b) * pitch + corridor
            carve(1 + i * pitch, c, 1 + i * pitch + corridor, c + 1)
    if braid > 0:
        closed = []
        for i in range(n):
            for j in range(n):
                for a, b in ((i + 1, j), (i, j + 1)):
                    if a >= n or b >= n:
                        continue
                    if a != i:
                        r, c = 1 + i * pitch + corridor, 1 + j * pitch
                    else:
                        r, c = 1 + i * pitch, 1 + j * pitch + corridor
                    if r < size and c < size and g[r][c] == ord("@"):
                        closed.append((i, j, a, b))
        for i, j, a, b in rng.sample(closed, int(round(braid * len(closed)))):
            if a != i:
                r = 1 + i * pitch + corridor
                carve(r, 1 + j * pitch, r + 1, 1 + j * pitch + corridor)
            else:
                c = 1 + j * pitch + corridor
                carve(1 + i * pitch, c, 1 + i * pitch + corridor, c + 1)
    return [row.decode("ascii") for row in g], n


def grid_files(rows, corridor, grid_yaml, corridor_metres=1.6, resolution=0.05):
    """(yaml text, pgm bytes, k) of the maze as a map_server grid: walls occupied (0), floor free (254)."""
    import io

    import numpy as np
    from PIL import Image
    k = max(1, int(round(corridor_metres / corridor / resolution)))
    a = np.array([[0 if ch == "@" else 254 for ch in row] for row in rows], dtype=np.uint8)
    a = np.repeat(np.repeat(a, k, axis=0), k, axis=1)
    buf = io.BytesIO()
    Image.fromarray(a).save(buf, format="PPM")  # a greyscale image saves as binary PGM (P5)
    image = os.path.splitext(os.path.basename(grid_yaml))[0] + ".pgm"
    text = ("image: %s\nresolution: %s\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
            "free_thresh: 0.196\n" % (image, repr(float(resolution))))
    return text, buf.getvalue(), k


def main(argv=None):
    from lifelong_nav.files import write_atomic
    ap = ArgumentParser(prog=PROG, description="A perfect maze in the Moving AI maze512 layout.")
    ap.add_argument("--corridor", type=int, required=True, help="corridor width W in pixels (Moving AI: 1-32)")
    ap.add_argument("--seed", type=int, required=True, help="seed of the carving")
    ap.add_argument("--size", type=int, default=512, help="grid side in pixels (default 512)")
    ap.add_argument("--newest", type=float, default=0.62,
                    help="growing tree: probability of taking the newest active cell (default 0.62)")
    ap.add_argument("--braid", type=float, default=0.0,
                    help="share of the closed interior walls to open afterwards, making loops (default 0: perfect)")
    ap.add_argument("--out", required=True, help="output .map file")
    ap.add_argument("--grid-out", help="also write the maze as a map_server grid: this YAML and its .pgm beside it")
    ap.add_argument("--corridor-metres", type=float, default=1.6, help="corridor width in the grid (default 1.6 m)")
    ap.add_argument("--resolution", type=float, default=0.05, help="grid cell size (default 0.05 m)")
    args = ap.parse_args(argv)
    if args.corridor < 1 or args.size < args.corridor + 3:
        ap.error("--corridor must be >= 1 and --size at least corridor + 3 (got %d, %d)" % (args.corridor, args.size))
    if not 0.0 <= args.newest <= 1.0:
        ap.error("--newest must be in [0, 1], got %g" % args.newest)
    if not 0.0 <= args.braid <= 1.0:
        ap.error("--braid must be in [0, 1], got %g" % args.braid)
    if not (args.corridor_metres > 0 and args.resolution > 0 and args.resolution < 1e3 and args.corridor_metres < 1e3):
        ap.error("--corridor-metres and --resolution must be positive numbers")
    rows, n = generate(args.corridor, args.seed, args.size, args.newest, args.braid)
    text = "type octile\nheight %d\nwidth %d\nmap\n%s\n" % (args.size, args.size, "\n".join(rows))
    out = os.path.abspath(args.out)
    outputs = [(out, text)]
    result = {"out": out, "corridor": args.corridor, "seed": args.seed, "size": args.size,
              "newest": args.newest, "braid": args.braid, "cells": n * n}
    if args.grid_out:
        grid_yaml = os.path.abspath(args.grid_out)
        if not grid_yaml.endswith((".yaml", ".yml")):
            ap.error("--grid-out must name a .yaml file, got '%s'" % args.grid_out)
        ytext, pgm, k = grid_files(rows, args.corridor, grid_yaml, args.corridor_metres, args.resolution)
        pgm_path = os.path.join(os.path.dirname(grid_yaml), os.path.splitext(os.path.basename(grid_yaml))[0] + ".pgm")
        outputs += [(pgm_path, pgm), (grid_yaml, ytext)]
        result.update({"grid": grid_yaml, "image": pgm_path, "cells_per_pixel": k, "resolution": args.resolution})
    write_atomic(outputs)  # never a partial grid under the final name
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(run(PROG, main))

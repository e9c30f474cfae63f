"""The simulator world's walls (docs/grid_topomap.md, MAP_world.yaml, and docs/world_format.md): boxes covering every
occupied cell, merged greedily into large axis-aligned rectangles.
"""

import math

import numpy as np


def wall_boxes(grid, keep=None, keep_reach=0.0):
    """Axis-aligned boxes covering every occupied cell: (x, y, length, thickness, yaw).

    A box may also cover unknown cells and, given the kept free part ``keep``, free cells farther than
    ``keep_reach`` from it (space the robot never enters: other parts, laser spokes), never a free cell the robot
    may use. That lets the ragged one- or two-cell walls of a SLAM map merge into few long boxes: from each occupied
    cell not yet covered (row by row), the larger (in occupied cells newly covered) of two rectangles of coverable
    cells, the row's run extended downwards and the column's run extended sideways. Nothing comes closer to the kept
    part than the grid's own non-free cells, so every clearance the graph keeps holds against the boxes too; the
    simulator's lidar sees unknown space beside a wall as wall.
    """
    occ = grid.occupied
    allowed = ~grid.free
    if keep is not None:
        from scipy import ndimage
        allowed |= ndimage.distance_transform_edt(~keep) * grid.res > keep_reach
    H, W = occ.shape
    covered = np.zeros_like(occ)
    todo = occ.copy()
    rects = []
    for r in range(H):
        while True:
            cols = np.flatnonzero(todo[r])
            if not len(cols):
                break
            c = int(cols[0])
            # horizontal: the row's run, extended down while the whole span stays non-free
            a, b = _run_of(allowed[r], c)
            r1 = r + 1
            while r1 < H and allowed[r1, a:b].all():
                r1 += 1
            h_rect = (r, a, r1, b)
            # vertical: the column's run from here down, extended sideways
            r0_, rb = _run_of(allowed[:, c], r)
            rb = max(rb, r + 1)
            c0, c1 = c, c + 1
            while c0 > 0 and allowed[r:rb, c0 - 1].all():
                c0 -= 1
            while c1 < W and allowed[r:rb, c1].all():
                c1 += 1
            v_rect = (r, c0, rb, c1)
            best = max((h_rect, v_rect), key=lambda t: (int(todo[t[0]:t[2], t[1]:t[3]].sum()),
                                                        -(t[2] - t[0]) * (t[3] - t[1])))
            r0, c0, r1, c1 = best
            todo[r0:r1, c0:c1] = False
            covered[r0:r1, c0:c1] = True
            rects.append(best)
    res = grid.res
    out = []
    for r0, c0, r1, c1 in rects:
        w, h = (c1 - c0) * res, (r1 - r0) * res
        x, y = grid.to_xy((r0 + r1 - 1) / 2.0, (c0 + c1 - 1) / 2.0)
        yaw = grid.origin[2]
        if h > w:
            out.append((float(x), float(y), h, w, _wrap(yaw + math.pi / 2.0)))
        else:
            out.append((float(x), float(y), w, h, _wrap(yaw)))
    return out


def _run_of(line, i):
    """[a, b) of the True run of a 1-D array that holds index i."""
    a = i
    left = np.flatnonzero(~line[:i])
    a = int(left[-1]) + 1 if len(left) else 0
    right = np.flatnonzero(~line[i:])
    b = i + int(right[0]) if len(right) else len(line)
    return a, b


def _wrap(a):
    return math.atan2(math.sin(a), math.cos(a))

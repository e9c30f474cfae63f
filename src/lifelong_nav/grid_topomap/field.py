"""The clearance field of a grid and the straight-segment checks on it (docs/grid_topomap.md, Method, steps 1 and 6):
how far each pixel is from the nearest blocked cell, whether a straight segment keeps a clearance, the greedy
straightening of a pixel path, and the small pixel-geometry helpers the other steps share.
"""

import math

import numpy as np

from lifelong_nav.grid_topomap.params import SAMPLE


class Field(object):
    """Clearance F (metres from a pixel centre to the nearest blocked cell's edge) and segment checks on it."""

    def __init__(self, grid, blocked=None):
        from scipy import ndimage
        self.grid = grid
        blocked = ~grid.free if blocked is None else blocked
        padded = np.ones((grid.H + 2, grid.W + 2), dtype=bool)
        padded[1:-1, 1:-1] = blocked
        d = ndimage.distance_transform_edt(~padded)[1:-1, 1:-1]
        # Centre-to-centre distance minus half a pixel: the distance to the blocked cell's near edge.
        self.F = np.maximum(d - 0.5, 0.0) * grid.res
        self.res = grid.res

    def at(self, pts):
        """Clearance at continuous pixel points (N x 2, row/col), bilinear; outside the grid 0."""
        from scipy import ndimage
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        return ndimage.map_coordinates(self.F, pts.T, order=1, mode="constant", cval=0.0)

    def segment_min(self, a, b):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = int(math.ceil(np.hypot(*(b - a)) / SAMPLE)) + 1
        t = np.linspace(0.0, 1.0, max(n, 2))[:, None]
        return float(self.at(a[None, :] * (1 - t) + b[None, :] * t).min())

    def visible(self, a, b, thr):
        return self.segment_min(a, b) >= thr

    def pull(self, path, thr):
        """Greedy straightening of a pixel path (N x 2): from each corner the farthest path point a straight segment
        reaches with clearance >= thr (exponential then binary search); returns the corner points, ends included.
        A step to the next path point is always taken, so the result follows the path where nothing is visible."""
        path = np.asarray(path, dtype=float)
        n = len(path)
        if n <= 2:
            return [tuple(p) for p in path]
        out = [tuple(path[0])]
        i = 0
        while i < n - 1:
            if self.visible(path[i], path[n - 1], thr):
                break
            lo, step = i + 1, 1
            hi = None
            while True:  # exponential search for a point that is not visible
                j = i + step * 2
                if j >= n - 1:
                    hi = n - 1
                    break
                if self.visible(path[i], path[j], thr):
                    lo = j
                    step *= 2
                else:
                    hi = j
                    break
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if self.visible(path[i], path[mid], thr):
                    lo = mid
                else:
                    hi = mid
            i = lo
            out.append(tuple(path[i]))
        out.append(tuple(path[n - 1]))
        # a corner whose neighbours see each other is not needed (the forced steps leave some)
        k = 1
        while k < len(out) - 1:
            if self.visible(out[k - 1], out[k + 1], thr):
                del out[k]
            else:
                k += 1
        return out


def _polyline_length(pts):
    p = np.asarray(pts, dtype=float)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


def _nearest_in(mask, rc):
    """Nearest True pixel of mask to a continuous pixel point, or None."""
    idx = np.argwhere(mask)
    if not len(idx):
        return None
    d = (idx[:, 0] - rc[0]) ** 2 + (idx[:, 1] - rc[1]) ** 2
    return tuple(int(v) for v in idx[int(np.argmin(d))])

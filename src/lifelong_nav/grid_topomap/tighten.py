"""Tightening the straightened graph (docs/grid_topomap.md, Method, step 9; the package doc's step 6): the centre-line corners and junctions
of step 6 lie in the middle of halls and corridor corners, so a route zig-zags through them while the free space
allows a shorter way. Each edge's corners are drawn toward the straight line between their neighbours (an elastic
band) and each junction moves toward the geometric median of its edges' first corners (a Weiszfeld step); a move
is taken only when it shortens and every segment it changes keeps the clearance the edge had. Places, Home,
doorways and dead ends (picked destinations) never move.
"""

import numpy as np

from lifelong_nav.grid_topomap.field import _polyline_length

PASSES = 4  # rounds of (junctions, then corners)
STEPS = (1.0, 0.5, 0.25, 0.125)  # the fractions of a move tried, largest first
MIN_GAIN = 0.02  # pixels: a move that shortens less is not taken
BISECT = 6  # halvings of a corner's move that its segments block


def tighten(G, field, R, r, fixed, passes=PASSES, min_edge=0.0):
    """Tighten G in place (module doc); ``fixed`` nodes never move, and a junction's move leaves each of its edges at
    least ``min_edge`` pixels long (or as long as it was, when shorter). Returns the pixels of length saved."""
    t = _Tightener(G, field, R, r, set(fixed), min_edge)
    before = t.total()
    for _ in range(passes):
        moved = t.move_nodes()
        bent = t.relax_corners()
        if not moved and not bent:
            break
    t.store()
    return before - t.total()


class _Tightener(object):
    """Edges as corner lists from their lower-id end, each with the clearance it must keep."""

    def __init__(self, G, field, R, r, fixed, min_edge):
        self.G, self.field, self.R, self.r = G, field, R, r
        self.fixed, self.min_edge = fixed, min_edge
        self.edges = {}  # (u, v, k) -> [corner list from u to v, threshold]
        for u, v, k, d in G.edges(keys=True, data=True):
            if u == v:
                continue
            poly = d["poly"] if d["src"] == u else d["poly"][::-1]
            pts = [np.asarray(p, dtype=float) for p in poly]
            thr = max(min(R, G.nodes[u]["F"], G.nodes[v]["F"]), r)
            # a segment the straightening had to take below thr bounds what the edge keeps
            low = min(field.segment_min(a, b) for a, b in zip(pts[:-1], pts[1:]))
            self.edges[(u, v, k)] = [pts, min(thr, low)]

    def total(self):
        return sum(_polyline_length(p) for p, _ in self.edges.values())

    def ok(self, a, b, thr):
        return self.field.visible(a, b, thr)

    def move_nodes(self):
        """One Weiszfeld step per free junction, toward the geometric median of its edges' first corners."""
        G, field = self.G, self.field
        moved = 0
        for n in sorted(G.nodes):
            if n in self.fixed or G.degree(n) < 2 or G.nodes[n].get("door"):
                continue
            inc = [(e, ent) for e, ent in self.edges.items() if n in e[:2]]
            if len(inc) != G.degree(n):
                continue  # a self-loop
            p = inc[0][1][0][0] if inc[0][0][0] == n else inc[0][1][0][-1]
            anchors = [(ent[0][1] if e[0] == n else ent[0][-2], ent[1]) for e, ent in inc]
            A = np.array([a for a, _ in anchors])
            d = np.maximum(np.hypot(*(A - p).T), 1e-6)
            w = (A / d[:, None]).sum(axis=0) / (1.0 / d).sum()
            cost = d.sum()
            for s in STEPS:
                q = p + s * (w - p)
                nd = np.hypot(*(A - q).T).sum()
                if nd > cost - MIN_GAIN or not self._long_enough(inc, n, p, q):
                    continue
                if field.at([q])[0] < self.R or not all(self.ok(q, a, thr) for a, thr in anchors):
                    continue
                for e, ent in inc:
                    ent[0][0 if e[0] == n else -1] = q
                G.nodes[n]["rc"] = (float(q[0]), float(q[1]))
                G.nodes[n]["F"] = float(field.at([q])[0])
                moved += 1
                break
        return moved

    def _long_enough(self, inc, n, p, q):
        """Whether moving node n from p to q leaves every edge of it at least min_edge long (or no shorter than it
        was): the geometric median can lie on a neighbour, and a junction pulled onto it made edges of 4 mm."""
        for e, ent in inc:
            pts = ent[0]
            length = _polyline_length(pts)
            end = pts[1] if e[0] == n else pts[-2]
            moved = length - np.hypot(*(end - p)) + np.hypot(*(end - q))
            if moved < min(length, self.min_edge):
                return False
        return True

    def relax_corners(self):
        """Each corner moves as far as its segments keep the clearance toward the straight line of its neighbours,
        or slides along either of its segments (a corner held by a wall slides along the tangent); corners whose
        neighbours see each other go."""
        bent = 0
        for key in sorted(self.edges):
            pts, thr = self.edges[key]
            k = 1
            while k < len(pts) - 1:
                a, p, c = pts[k - 1], pts[k], pts[k + 1]
                if self.ok(a, c, thr):
                    del pts[k]
                    bent += 1
                    continue
                ac = c - a
                L2 = float(ac @ ac)
                t = 0.0 if L2 == 0 else float(np.clip((p - a) @ ac / L2, 0.0, 1.0))
                here = np.hypot(*(p - a)) + np.hypot(*(c - p))
                best, best_len = None, here - MIN_GAIN
                for target in (a + t * ac, a, c):
                    q = self._farthest(p, target, lambda q: self.ok(a, q, thr) and self.ok(q, c, thr))
                    if q is not None and np.hypot(*(q - a)) + np.hypot(*(c - q)) < best_len:
                        best, best_len = q, np.hypot(*(q - a)) + np.hypot(*(c - q))
                if best is not None:
                    pts[k] = best
                    bent += 1
                k += 1
        return bent

    @staticmethod
    def _farthest(p, target, valid, steps=BISECT):
        """The point farthest from p toward target (the whole way, else by bisection) that is valid, or None."""
        d = target - p
        if valid(p + d):
            return p + d
        lo, hi = 0.0, 1.0
        for _ in range(steps):
            mid = 0.5 * (lo + hi)
            if valid(p + mid * d):
                lo = mid
            else:
                hi = mid
        return p + lo * d if lo > 0 else None

    def store(self):
        res = self.field.res
        for (u, v, k), (pts, _) in self.edges.items():
            poly = [(float(p[0]), float(p[1])) for p in pts]
            self.G.edges[u, v, k].update(poly=poly, src=u, length=_polyline_length(poly) * res, path=poly)

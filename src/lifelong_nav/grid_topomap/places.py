"""Places on the graph (docs/grid_topomap.md, Input and Method, step 7): each place is checked to lie in Home's free
part (snapped by up to 0.05 m), then joined by the cheapest path through the free space to the nearest edge (split
there) or node, straightened like the edges. PlaceAttacher holds these steps as methods of the Extractor
(extractor.py), whose grid, clearance field and graph they use.
"""

import math

import numpy as np

from lifelong_nav.grid_topomap.field import _nearest_in, _polyline_length
from lifelong_nav.grid_topomap.grid import GridError


class Place(object):
    def __init__(self, name, x, y):
        self.name, self.x, self.y = name, float(x), float(y)
        self.snap = 0.0
        self.node = None
        self.auto = False  # Home made by the tool, not a place of the file


class PlaceAttacher(object):
    """The Extractor's place steps: reads self.grid, self.field, self.G, self.r and self.R, sets self.place_nodes."""

    def _part_of(self, rc, lab, place, source, want=None):
        """The free part (label) a place belongs to, snapping it by up to 0.05 m; GridError naming the place."""
        g, F = self.grid, self.field.F
        r0, c0 = rc
        best = None
        reach = 0.05 / g.res
        rr = range(int(math.floor(r0 - reach)) - 1, int(math.ceil(r0 + reach)) + 2)
        cc = range(int(math.floor(c0 - reach)) - 1, int(math.ceil(c0 + reach)) + 2)
        fpt = float(self.field.at([rc])[0]) if 0 <= r0 < g.H and 0 <= c0 < g.W else 0.0
        if fpt >= self.r:
            best = (0.0, (r0, c0))
        else:
            for r in rr:
                for c in cc:
                    if 0 <= r < g.H and 0 <= c < g.W and F[r, c] >= self.r:
                        d = math.hypot(r - r0, c - c0) * g.res
                        if d <= 0.05 and (best is None or d < best[0]):
                            best = (d, (float(r), float(c)))
        if best is None:
            where = self._nearest_free_text(rc, lab, want)
            what = ("outside the grid" if not (0 <= r0 < g.H and 0 <= c0 < g.W) else
                    "in a wall" if g.occupied[int(r0), int(c0)] or self._near_occupied(rc) else
                    "in unknown space" if g.unknown[int(r0), int(c0)] else "too close to a wall or unknown space")
            raise GridError("%s: place '%s' at (%.3f, %.3f) is %s (clearance %.3f m < robot radius %.3f m); "
                            "nearest free point %s" % (source, place.name, place.x, place.y, what, max(fpt, 0.0),
                                                       self.r, where))
        place.snap, place.rc = best[0], best[1]
        # the part: the kept-space component reachable from the place through space with clearance >= its own
        from scipy import ndimage
        r, c = int(round(best[1][0])), int(round(best[1][1]))
        thr = min(self.R, F[r, c]) - 1e-9
        win = int(math.ceil((self.R - thr) / g.res)) + 3
        r_a, r_b, c_a, c_b = max(r - win, 0), min(r + win + 1, g.H), max(c - win, 0), min(c + win + 1, g.W)
        sub = F[r_a:r_b, c_a:c_b] >= thr
        sl, _ = ndimage.label(sub)
        mine = sl == sl[r - r_a, c - c_a]
        parts = lab[r_a:r_b, c_a:c_b][mine]
        parts = parts[parts > 0]
        if want is None:
            if not len(parts):
                where = self._nearest_free_text(rc, lab, None)
                raise GridError("%s: place '%s' at (%.3f, %.3f) has no room for the robot around it (clearance "
                                "%.3f m); nearest free point %s" % (source, place.name, place.x, place.y, F[r, c], where))
            vals, counts = np.unique(parts, return_counts=True)
            return int(vals[np.argmax(counts)])
        if want not in set(parts.tolist()):
            where = self._nearest_free_text(rc, lab, want)
            raise GridError("%s: place '%s' at (%.3f, %.3f) is in another free part than Home's; nearest free point "
                            "of Home's part %s" % (source, place.name, place.x, place.y, where))
        return want

    def _near_occupied(self, rc):
        g = self.grid
        r, c = int(round(rc[0])), int(round(rc[1]))
        k = int(math.ceil(self.r / g.res))
        return bool(g.occupied[max(r - k, 0):r + k + 1, max(c - k, 0):c + k + 1].any()) and \
            not g.unknown[min(max(r, 0), g.H - 1), min(max(c, 0), g.W - 1)]

    def _nearest_free_text(self, rc, lab, want):
        mask = (lab == want) if want is not None else (lab > 0)
        n = _nearest_in(mask, rc)
        if n is None:
            return "(none)"
        x, y = self.xy(n)
        return "(%.3f, %.3f)" % (x, y)

    def _draw(self, u, v, k):
        """Draw edge (u, v, k)'s straightened polyline into the edge id image under a new id."""
        g = self.grid
        self._next_eid += 1
        i = self._next_eid
        self._table[i] = (u, v, k)
        poly = np.asarray(self.G.edges[u, v, k]["poly"])
        for a, b in zip(poly[:-1], poly[1:]):
            n = int(math.ceil(np.hypot(*(b - a)) / 0.5)) + 1
            t = np.linspace(0, 1, n)[:, None]
            q = np.rint(a * (1 - t) + b * t).astype(int)
            ok = (q[:, 0] >= 0) & (q[:, 0] < g.H) & (q[:, 1] >= 0) & (q[:, 1] < g.W)
            self._lab[q[ok, 0], q[ok, 1]] = i

    def _raster(self):
        """Edge id image of the straightened edges (sampled every half pixel) and the id -> edge table."""
        g = self.grid
        self._lab = np.zeros((g.H, g.W), dtype=np.int32)
        self._table = {}
        self._next_eid = 0
        for u, v, k in list(self.G.edges(keys=True)):
            self._draw(u, v, k)

    def _reach_graph(self, p, thr):
        """Cheapest path (pixels, from the place) through the free space to the nearest drawn edge pixel, searched in
        growing windows round the place: (path, end pixel, edge) or None."""
        from skimage.graph import MCP_Geometric
        g, F = self.grid, self.field.F
        pr, pc = int(round(p.rc[0])), int(round(p.rc[1]))
        for half in (int(5.0 / g.res), int(20.0 / g.res), max(g.H, g.W)):
            r0, r1, c0, c1 = max(pr - half, 0), min(pr + half + 1, g.H), max(pc - half, 0), min(pc + half + 1, g.W)
            lab = self._lab[r0:r1, c0:c1]
            if not lab.any():
                continue
            f = F[r0:r1, c0:c1]
            cost = np.where(f >= self.R, 1.0, np.where(f >= thr, 4.0, np.inf))
            cost[pr - r0, pc - c0] = 1.0
            ends = np.argwhere(lab > 0)
            m = MCP_Geometric(cost)
            cum, _ = m.find_costs([(pr - r0, pc - c0)], ends, find_all_ends=False)
            vals = cum[ends[:, 0], ends[:, 1]]
            if not np.isfinite(vals).any():
                if half >= max(g.H, g.W):
                    return None
                continue
            e = tuple(int(x) for x in ends[int(np.argmin(vals))])
            path = [(float(r + r0), float(c + c0)) for r, c in m.traceback(e)]
            end = (e[0] + r0, e[1] + c0)
            eid = int(self._lab[end])
            u, v, k = self._table[eid]
            if not self.G.has_edge(u, v, k):  # a stale id: redraw everything and search again
                self._raster()
                return self._reach_graph(p, thr)
            return path, end, (u, v, k)
        return None

    def _attach_places(self, places, home_place, source):
        """Join every place, Home first, to the graph: to the nearest node when the reached point of an edge is
        near one of its ends, else to a new node splitting that edge there."""
        g, field = self.grid, self.field
        G = self.G
        res = g.res
        next_id = max(G.nodes) + 1 if len(G) else 1
        self._raster()
        for p in [home_place] + [q for q in places if q is not home_place]:
            rc = p.rc
            fp = float(field.at([rc])[0])
            thr = max(min(self.R, fp) - 1e-6, self.r)
            if G.number_of_edges() == 0:
                # a graph of one node: the place joins it directly
                (only,) = list(G.nodes)
                self._join(p, only, [rc, G.nodes[only]["rc"]], thr, next_id)
                next_id += 1
                self._raster()
                continue
            found = self._reach_graph(p, thr)
            if found is None:
                raise GridError("%s: place '%s' at (%.3f, %.3f) cannot be joined to the graph through free space"
                                % (source, p.name, p.x, p.y))
            px_path, end, (u, v, k) = found
            d = G.edges[u, v, k]
            poly = np.asarray(d["poly"] if d["src"] == u else d["poly"][::-1])
            seg_i, q, along, total = _closest_on(poly, end)
            near_u = along * res < max(0.3, 2 * self.R)
            near_v = (total - along) * res < max(0.3, 2 * self.R)
            if near_u or near_v:
                target = u if (near_u and (not near_v or along <= total - along)) else v
                rest = poly[:seg_i + 1][::-1] if target == u else poly[seg_i + 1:]
                path = px_path + [q] + [tuple(x) for x in rest]
                before = set(G.edges(target, keys=True))
                self._join(p, target, path, thr, next_id)
                next_id += 1
                for e in set(G.edges(target, keys=True)) - before:
                    self._draw(*e)
                if p.node == target:  # the node moved onto the place: its edges changed
                    for e in G.edges(target, keys=True):
                        self._draw(*e)
                continue
            # split the edge at q
            mid = next_id
            next_id += 1
            G.add_node(mid, rc=(float(q[0]), float(q[1])), F=float(field.at([q])[0]))
            first = [tuple(x) for x in poly[:seg_i + 1]] + [q]
            second = [q] + [tuple(x) for x in poly[seg_i + 1:]]
            G.remove_edge(u, v, k)
            for a, b, pl in ((u, mid, first), (mid, v, second)):
                kk = G.add_edge(a, b, poly=pl, src=a, length=_polyline_length(pl) * res, path=pl)
                self._draw(a, b, kk)
            self._join(p, mid, px_path + [q], thr, next_id)
            next_id += 1
            for e in G.edges(mid, keys=True):
                self._draw(*e)

    def _join(self, p, target, path, thr, new_id):
        """Add place p as a node joined to graph node ``target`` along a pixel path (from p)."""
        G, field, res = self.G, self.field, self.grid.res
        d_t = math.hypot(path[0][0] - G.nodes[target]["rc"][0], path[0][1] - G.nodes[target]["rc"][1]) * res
        if d_t < 0.05 and target not in getattr(self, "place_nodes", {}).values():
            # the place is (nearly) on the node: the node becomes the place, moved onto it
            G.nodes[target]["rc"] = p.rc
            self._place_node(p, target)
            for _, w, k, d in list(G.edges(target, keys=True, data=True)):
                poly = d["poly"] if d["src"] == target else d["poly"][::-1]
                poly = [p.rc] + list(poly[1:])
                poly = field.pull(poly, min(thr, self.R)) if len(poly) > 2 else poly
                d.update(poly=poly, src=target, length=_polyline_length(poly) * res, path=poly)
            return
        G.add_node(new_id, rc=p.rc, F=float(field.at([p.rc])[0]))
        path = [p.rc] + list(path[1:])
        poly = self._pull_place(path, thr)
        G.add_edge(new_id, target, poly=poly, src=new_id, length=_polyline_length(poly) * res, path=path)
        self._place_node(p, new_id)

    def _pull_place(self, path, thr):
        """Straighten a path that starts at a place of clearance thr (<= R): first leave the narrow space."""
        return self.field.pull(path, thr)

    def _place_node(self, p, n):
        if not hasattr(self, "place_nodes"):
            self.place_nodes = {}
        self.place_nodes[p.name] = n
        p.node = n


def _closest_on(poly, end):
    """The closest point of a polyline (N x 2 pixels) to a pixel: (its segment's index, the point, the polyline's
    length up to it, the polyline's length), lengths in pixels."""
    best = None
    acc = 0.0
    for i, (a, b) in enumerate(zip(poly[:-1], poly[1:])):
        ab = b - a
        L = float(np.hypot(*ab))
        t = 0.0 if L == 0 else float(np.clip(np.dot(np.asarray(end) - a, ab) / (L * L), 0, 1))
        q = a + t * ab
        dist = float(np.hypot(*(q - np.asarray(end))))
        if best is None or dist < best[0]:
            best = (dist, i, tuple(q), acc + t * L)
        acc += L
    _, seg_i, q, along = best
    return seg_i, q, along, acc

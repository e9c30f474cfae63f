"""The extraction pipeline from a Grid to a TopoResult (docs/grid_topomap.md, Method): the free part holding Home
(step 1), the topology without small obstacles (2), the skeleton graph and its clean-up (3-5: skeleton.py,
cleanup.py), the nodes and edges brought back onto the real free space and straightened (2, 6), the places (7:
places.py), the dead ends and pass-through nodes they leave (8), the tightening (9: tighten.py), shortcuts (10),
the degree limit (11) and the result (result.py).
"""

import math

import numpy as np

from lifelong_nav.grid_topomap.cleanup import cleanup, split_doorways
from lifelong_nav.grid_topomap.field import Field, _nearest_in, _polyline_length
from lifelong_nav.grid_topomap.grid import GridError, _finite_number
from lifelong_nav.grid_topomap.params import (HOLE, MARGIN, MAX_DEGREE, MERGE, PLACE_SHORTCUT, ROBOT_RADIUS,
                                              SHORTCUT, SPECK, SPUR)
from lifelong_nav.grid_topomap.places import Place, PlaceAttacher
from lifelong_nav.grid_topomap.result import ResultBuilder
from lifelong_nav.grid_topomap.skeleton import skeleton_graph
from lifelong_nav.grid_topomap.tighten import tighten


class Extractor(PlaceAttacher, ResultBuilder):
    """One extraction: Extractor(grid, robot radius, margin, spur).run(places, home, destinations, seed) is the
    TopoResult; afterwards r, R (the clearance kept) and keep (the free part holding Home) describe it."""

    def __init__(self, grid, robot_radius=ROBOT_RADIUS, margin=MARGIN, spur=SPUR, log=None):
        if not _finite_number(robot_radius) or robot_radius <= 0:
            raise GridError("--robot-radius must be a finite number > 0, got %r" % robot_radius)
        self.grid = grid
        self.r = float(robot_radius)
        self.margin = max(float(margin), grid.res)  # at least one pixel: covers the sampling of the checks
        self.R = self.r + self.margin
        self.spur = spur
        self.log = log or (lambda msg: None)

    def xy(self, rc):
        x, y = self.grid.to_xy(rc[0], rc[1])
        return (float(x), float(y))

    def run(self, places=None, home=None, destinations=None, seed=0, places_source="places"):
        """The pipeline (package doc, steps 2-7) on this grid: the TopoResult; GridError naming what it refuses."""
        g = self.grid
        self.log("grid %d x %d px at %.3g m, %d free / %d occupied / %d unknown"
                 % (g.W, g.H, g.res, g.free.sum(), g.occupied.sum(), g.unknown.sum()))
        self.field = Field(g)
        lab, n_lab, sizes = self._free_parts()
        places, home_place, part = self._home(places, home, lab, sizes, places_source)
        keep = lab == part
        self.keep = keep
        self.log("kept the free part holding Home: %d of %d parts, %.1f m^2"
                 % (1, n_lab, keep.sum() * g.res ** 2))
        # places must lie in that part
        for p in places:
            if p is not home_place:
                self._part_of(g.to_rc(p.x, p.y), lab, p, places_source, want=part)
        tfield, tkeep = self._topology_space(keep)
        G = self._topology_graph(tkeep, tfield, keep, home_place)
        self._onto_free_space(G, keep)
        self.G = G
        self._attach_places(places, home_place, places_source)
        self._finish(prune_leaves=len(places) > 1 and not destinations)
        self._tighten()
        self._shortcuts()
        self._limit_degree()
        return self._result(places, home_place, destinations, seed)

    def _free_parts(self):
        """The 4-connected parts of the space where the robot's centre has clearance R: labels, count, sizes."""
        from scipy import ndimage
        g = self.grid
        feas = self.field.F >= self.R
        if not feas.any():
            raise GridError("%s: no free space with %.3f m clearance for the robot (radius %.3f m + margin %.3f m)"
                            % (g.source, self.R, self.r, self.margin))
        lab, n_lab = ndimage.label(feas)  # 4-connected
        sizes = np.bincount(lab.ravel())
        sizes[0] = 0
        return lab, n_lab, sizes

    def _home(self, places, home, lab, sizes, places_source):
        """(places, Home's place, its free part): Home is the place --home names or the place named Home, else a
        place the tool makes at the free point nearest the map origin in the largest free part (put first)."""
        g = self.grid
        places = [Place(*p) for p in (places or [])]
        names = [p.name for p in places]
        if home is not None and home not in names:
            raise GridError("%s: --home %s is not one of its places (%s)" % (places_source, home, ", ".join(names)))
        if home is None and "Home" in names:
            home = "Home"
        if home is not None:
            hp = places[names.index(home)]
            hrc = g.to_rc(hp.x, hp.y)
            return places, hp, self._part_of(hrc, lab, hp, places_source)
        big = int(np.argmax(sizes))
        o = g.to_rc(0.0, 0.0)
        near = _nearest_in(lab == big, o)
        home_place = Place("Home", *self.xy(near))
        home_place.rc, home_place.auto = (float(near[0]), float(near[1])), True
        self.log("Home: the free point nearest the map origin in the largest free part, (%.3f, %.3f)"
                 % (home_place.x, home_place.y))
        return [home_place] + places, home_place, big

    def _topology_space(self, keep):
        """Topology: small obstacles (speckle, chair legs) do not make loops; their cells are left out of the
        clearance used for the skeleton and the clean-up, and the edges are routed round them afterwards.
        Returns that clearance field and the part of its free space holding Home."""
        from scipy import ndimage
        from skimage.morphology import remove_small_holes
        g = self.grid
        filled = remove_small_holes(keep, area_threshold=max(1, int(HOLE / g.res ** 2))) & ~keep
        if filled.any():  # only holes round a few cells: a pillar or a table still makes its loop
            hl, nh = ndimage.label(filled)
            cells = ndimage.sum(~g.free, hl, index=np.arange(1, nh + 1))
            small = np.concatenate(([False], cells <= max(4.0, SPECK / g.res ** 2)))
            filled = small[hl]
        tfield = Field(g, ~g.free & ~filled) if filled.any() else self.field
        tlab, _ = ndimage.label(tfield.F >= self.R)
        hr, hc = np.argwhere(keep)[0]
        tkeep = tlab == tlab[hr, hc]
        return tfield, tkeep

    def _topology_graph(self, tkeep, tfield, keep, home_place):
        """The skeleton graph of the topology's space, cleaned up and with its doorways (steps 3-5); one node near
        Home when the space has no skeleton."""
        g, F = self.grid, self.field.F
        G = skeleton_graph(tkeep, tfield)
        self.log("skeleton graph: %d nodes, %d edges" % (G.number_of_nodes(), G.number_of_edges()))
        if G.number_of_nodes() == 0:
            r, c = _nearest_in(keep, g.to_rc(home_place.x, home_place.y))
            G.add_node(1, rc=(float(r), float(c)), F=float(F[r, c]))
        cleanup(G, tfield, self.R, spur=self.spur)
        n_doors = split_doorways(G, tfield)
        self.log("after clean-up: %d nodes, %d edges, %d doorways" % (G.number_of_nodes(), G.number_of_edges(), n_doors))
        return G

    def _onto_free_space(self, G, keep):
        """Nodes onto the real free space, edges round the small obstacles, then straightened (step 6)."""
        from scipy import ndimage
        g, field = self.grid, self.field
        F = field.F
        moved = set()
        near_r = near_c = None
        for n, d in G.nodes(data=True):
            r, c = int(round(d["rc"][0])), int(round(d["rc"][1]))
            if not keep[r, c]:
                if near_r is None:
                    _, (near_r, near_c) = ndimage.distance_transform_edt(~keep, return_indices=True)
                d["rc"] = (float(near_r[r, c]), float(near_c[r, c]))
                moved.add(n)
            d["F"] = float(F[int(round(d["rc"][0])), int(round(d["rc"][1]))])
        rerouted = 0
        for u, v, k, d in G.edges(keys=True, data=True):
            p = d["path"] if d["src"] == u else d["path"][::-1]
            p = [G.nodes[u]["rc"]] + list(p[1:-1]) + [G.nodes[v]["rc"]]
            pi = np.rint(np.asarray(p)).astype(int)
            if not keep[pi[:, 0], pi[:, 1]].all():
                p = self._route(p, keep)
                rerouted += 1
            d["poly"] = field.pull(p, self.R)
            d["src"] = u
            d["path"] = p
            d["length"] = _polyline_length(d["poly"]) * g.res
        self.log("%d nodes moved off small obstacles, %d edges routed round them" % (len(moved), rerouted))

    def _route(self, path, keep):
        """Shortest path in the kept free space from path[0] to path[-1], near the given path (window around it)."""
        from skimage.graph import MCP_Geometric
        g = self.grid
        P = np.asarray(path)
        a, b = np.rint(P[0]).astype(int), np.rint(P[-1]).astype(int)
        for pad in (40, 200, None):
            if pad is None:
                r0, r1, c0, c1 = 0, g.H, 0, g.W
            else:
                r0, r1 = max(int(P[:, 0].min()) - pad, 0), min(int(P[:, 0].max()) + pad + 1, g.H)
                c0, c1 = max(int(P[:, 1].min()) - pad, 0), min(int(P[:, 1].max()) + pad + 1, g.W)
            sub = keep[r0:r1, c0:c1]
            # prefer the middle of the free space: a step costs more where the clearance is small
            cost = np.where(sub, 1.0 + 0.5 * self.R / np.maximum(self.field.F[r0:r1, c0:c1], 1e-3), np.inf)
            m = MCP_Geometric(cost)
            start, end = (a[0] - r0, a[1] - c0), (b[0] - r0, b[1] - c0)
            cum, _ = m.find_costs([start], [end], find_all_ends=False)
            if math.isfinite(cum[end]):
                pts = [(float(r + r0), float(c + c0)) for r, c in m.traceback(end)]
                return [tuple(path[0])] + pts[1:-1] + [tuple(path[-1])]
        raise GridError("%s: internal: no free path between two nodes of the kept part" % g.source)

    def _finish(self, prune_leaves):
        """With places, drop the dead ends that are no place (no route goes there); then join the two edges of every
        plain pass-through node (not a place, not a doorway) into one, straightened again."""
        G, field, res = self.G, self.field, self.grid.res
        keep = set(self.place_nodes.values())
        if prune_leaves:
            leaves = [n for n in G.nodes if G.degree(n) == 1 and n not in keep]
            while leaves:
                G.remove_nodes_from(leaves)
                leaves = [n for n in G.nodes if G.degree(n) <= 1 and n not in keep]
        for n in sorted(G.nodes):
            if n in keep or G.nodes[n].get("door") or G.degree(n) != 2:
                continue
            (_, a, ka, da), (_, b, kb, db) = list(G.edges(n, keys=True, data=True))
            if a == b or G.has_edge(a, b):
                continue
            pa = da["poly"] if da["src"] == a else da["poly"][::-1]  # a -> n
            pb = db["poly"] if db["src"] == n else db["poly"][::-1]  # n -> b
            thr = max(min(self.R, G.nodes[a]["F"], G.nodes[b]["F"]), self.r)
            poly = field.pull(list(pa) + list(pb[1:]), thr)
            G.remove_node(n)
            G.add_edge(a, b, poly=poly, src=a, length=_polyline_length(poly) * res, path=poly)

    def _tighten(self):
        """Corners and junctions drawn toward shorter routes (tighten.py); places and Home stay."""
        saved = tighten(self.G, self.field, self.R, self.r, getattr(self, "place_nodes", {}).values(),
                        min_edge=MERGE / self.grid.res)
        self.log("tightened: %.1f m of edges saved" % (saved * self.grid.res))

    def _shortcuts(self, ratio=SHORTCUT, max_len=12.0):
        """Join node pairs whose straight line has the clearance R and is much shorter than the graph route."""
        import networkx as nx
        G, field, res = self.G, self.field, self.grid.res
        S = nx.Graph()
        for u, v, k, d in G.edges(keys=True, data=True):
            if u != v and (not S.has_edge(u, v) or S[u][v]["w"] > d["length"]):
                S.add_edge(u, v, w=d["length"])
        nodes = sorted(G.nodes)
        pos = np.array([G.nodes[n]["rc"] for n in nodes])
        places = set(getattr(self, "place_nodes", {}).values())
        added = 0
        for i, u in enumerate(nodes):
            dd = np.hypot(pos[:, 0] - pos[i, 0], pos[:, 1] - pos[i, 1]) * res
            near = [j for j in np.argsort(dd, kind="stable") if 0 < dd[j] < max_len]
            if not near:
                continue
            route = nx.single_source_dijkstra_path_length(S, u, cutoff=ratio * max_len, weight="w")
            for j in near:
                v, straight = nodes[j], float(dd[j])
                if G.degree(u) >= MAX_DEGREE or G.degree(v) >= MAX_DEGREE or S.has_edge(u, v):
                    continue
                rt = PLACE_SHORTCUT if (u in places or v in places) else ratio
                if route.get(v, float("inf")) <= rt * straight:
                    continue
                a, b = G.nodes[u]["rc"], G.nodes[v]["rc"]
                thr = min(self.R, G.nodes[u]["F"], G.nodes[v]["F"])
                if not field.visible(a, b, max(thr, self.r)):
                    continue
                G.add_edge(u, v, poly=[a, b], src=u, length=straight, path=[a, b], shortcut=True)
                S.add_edge(u, v, w=straight)
                route[v] = straight
                added += 1
        self.n_shortcuts = added
        self.log("shortcuts: %d straight edges added" % added)

    def _limit_degree(self):
        import networkx as nx
        G = self.G
        for n in sorted(G.nodes):
            while G.degree(n) > MAX_DEGREE:
                es = sorted(G.edges(n, keys=True, data=True), key=lambda e: -e[3]["length"])
                removed = False
                for u, v, k, d in es:
                    G.remove_edge(u, v, k)
                    if nx.has_path(G, u, v):
                        removed = True
                        break
                    G.add_edge(u, v, key=k, **d)
                if not removed:
                    raise GridError("%s: node at (%.2f, %.2f) has %d edges, more than %d, and none can go"
                                    % (self.grid.source, *self.xy(G.nodes[n]["rc"]), G.degree(n), MAX_DEGREE))

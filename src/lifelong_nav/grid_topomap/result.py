"""The graph as a map (docs/grid_topomap.md, Input and "Node names"; docs/map_format.md): destinations picked at dead
ends / room centres by seeded farthest-point sampling, nodes ordered breadth-first from Home and named, links with
their via corners, the spawn pose, the world's walls and the figures of the report, gathered in a TopoResult.
"""

import math
import random

import numpy as np

from lifelong_nav.grid_topomap.grid import GridError
from lifelong_nav.grid_topomap.walls import wall_boxes


class TopoResult(object):
    """The graph (nodes in state order, links) and the world of one extraction, plus the figures for the report."""

    def __init__(self):
        self.nodes = []  # dicts name, kind, x, y
        self.links = []  # dicts from, to, via (list of (x, y))
        self.walls = []  # (x, y, length, thickness, yaw)
        self.robot = (0.0, 0.0, 0.0)
        self.stats = {}
        self.places = {}
        self.pixel_nodes = []  # (row, col) of each node, for the picture
        self.pixel_links = []  # pixel polylines of each link


class ResultBuilder(object):
    """The Extractor's last step: reads self.G, self.grid, self.field, self.place_nodes, self.keep, self.r, self.R."""

    def _result(self, places, home_place, n_dest, seed):
        """The TopoResult of the finished graph: destinations, node order and names, links, spawn, walls, figures."""
        g = self.grid
        place_nodes = getattr(self, "place_nodes", {})
        home_n = place_nodes[home_place.name]
        named = {n: name for name, n in place_nodes.items()}
        dests = [n for name, n in place_nodes.items() if n != home_n]
        auto = self._pick_destinations(n_dest, seed, home_n, named, dests) if n_dest else []
        order = self._node_order(home_n)
        names = _node_names(order, named, auto)
        res = TopoResult()
        dest_set = set(dests) | set(auto)
        if not dest_set:
            raise GridError("%s: no destination: give --places with more than Home, or --destinations N" % g.source)
        index = self._add_nodes(res, order, names, home_n, dest_set)
        edges = self._edges_by_index(index)
        self._add_links(res, edges)
        min_clear = self._min_clearance(edges, order)
        res.places = {p.name: round(p.snap, 3) for p in places if not p.auto}
        res.robot = self._spawn(res, edges)
        res.walls = wall_boxes(g, self.keep, self.R + 2 * g.res)
        n_e = len(res.links)
        res.stats = {"nodes": len(res.nodes), "edges": n_e, "cycles": n_e - len(res.nodes) + 1,
                     "destinations": len(dest_set), "min_clearance_m": round(min_clear, 4),
                     "clearance_m": round(self.R, 4), "robot_radius": self.r, "shortcuts": self.n_shortcuts,
                     "walls": len(res.walls)}
        return res

    def _pick_destinations(self, n_dest, seed, home_n, named, dests):
        """n_dest nodes that are no place, dead ends first: seeded farthest-point sampling from Home and the places."""
        G, g = self.G, self.grid
        auto = []
        cand = [n for n in sorted(G.nodes) if G.degree(n) == 1 and n not in named]
        cand = sorted(cand, key=lambda n: -G.nodes[n]["F"])
        if len(cand) < n_dest:
            extra = sorted((n for n in G.nodes if n not in named and n not in cand), key=lambda n: -G.nodes[n]["F"])
            cand += extra
        if len(cand) < n_dest:
            raise GridError("%s: --destinations %d is more than the %d nodes available besides Home and the places"
                            % (g.source, n_dest, len(cand)))
        rng = random.Random(seed)
        pts = {n: np.asarray(G.nodes[n]["rc"]) for n in cand}
        chosen_from = [np.asarray(G.nodes[n]["rc"]) for n in [home_n] + dests]
        first = rng.choice(cand[:max(1, len(cand) // 2)]) if not dests else None
        if first is not None:
            auto.append(first)
            chosen_from.append(pts[first])
        while len(auto) < n_dest:
            rest = [n for n in cand if n not in auto]
            dmin = {n: min(float(np.hypot(*(pts[n] - c))) for c in chosen_from) for n in rest}
            top = max(dmin.values())
            # farthest point sampling, ties and near-ties broken by the seed
            near_top = sorted((n for n in rest if dmin[n] >= 0.7 * top), key=lambda n: -G.nodes[n]["F"])
            pick = rng.choice(near_top[:3])  # far from the others, and the roomiest of those: a room centre
            auto.append(pick)
            chosen_from.append(pts[pick])
        return auto

    def _node_order(self, home_n):
        """The nodes in state order: breadth-first from Home, neighbours by heading."""
        G = self.G

        def heading(a, b):
            ra, ca = G.nodes[a]["rc"]
            rb, cb = G.nodes[b]["rc"]
            return math.atan2(-(rb - ra), cb - ca)
        order, seen = [home_n], {home_n}
        q = [home_n]
        while q:
            nq = []
            for a in q:
                for b in sorted(set(G.neighbors(a)) - seen, key=lambda b: heading(a, b)):
                    seen.add(b)
                    order.append(b)
                    nq.append(b)
            q = nq
        if len(order) != G.number_of_nodes():
            raise GridError("%s: internal: the graph is not connected" % self.grid.source)
        return order

    def _add_nodes(self, res, order, names, home_n, dest_set):
        """The result's nodes in state order; returns each graph node's index among them."""
        G = self.G
        index = {}
        for n in order:
            x, y = self.xy(G.nodes[n]["rc"])
            kind = "home" if n == home_n else "destination" if n in dest_set else "waypoint"
            index[n] = len(res.nodes)
            res.nodes.append({"name": names[n], "kind": kind, "x": round(x, 3), "y": round(y, 3)})
            res.pixel_nodes.append(G.nodes[n]["rc"])
        return index

    def _edges_by_index(self, index):
        """(from index, to index, pixel polyline from -> to) of every edge, from the lower index, sorted."""
        edges = []
        for u, v, k, d in self.G.edges(keys=True, data=True):
            poly = d["poly"] if d["src"] == u else d["poly"][::-1]
            a, b = (u, v) if index[u] < index[v] else (v, u)
            if a != u:
                poly = poly[::-1]
            edges.append((index[a], index[b], poly))
        edges.sort(key=lambda e: (e[0], e[1]))
        return edges

    def _add_links(self, res, edges):
        """The result's links in edge order, their via corners in the map frame."""
        for ia, ib, poly in edges:
            via = [self.xy(pt) for pt in poly[1:-1]]
            res.links.append({"from": res.nodes[ia]["name"], "to": res.nodes[ib]["name"],
                              "via": [(round(x, 3), round(y, 3)) for x, y in via]})
            res.pixel_links.append(poly)

    def _min_clearance(self, edges, order):
        """The smallest clearance of any edge segment or node, measured on the grid (metres)."""
        field = self.field
        min_clear = float("inf")
        for _, _, poly in edges:
            for a, b in zip(poly[:-1], poly[1:]):
                min_clear = min(min_clear, field.segment_min(a, b))
        for n in order:
            min_clear = min(min_clear, float(field.at([self.G.nodes[n]["rc"]])[0]))
        return min_clear

    def _spawn(self, res, edges):
        """The robot's pose at Home, facing along Home's first link."""
        hx, hy = res.nodes[0]["x"], res.nodes[0]["y"]
        first = [e for e in edges if e[0] == 0]
        yaw = 0.0
        if first:
            tx, ty = self.xy(first[0][2][1])
            yaw = math.atan2(ty - hy, tx - hx)
        return (hx, hy, round(yaw, 4))


def _node_names(order, named, auto):
    """Graph node -> map name: places keep theirs, the picked destinations are D1.., the others W1.. in state order
    (an underscore or the next number where a place already has the name)."""
    taken = set(named.values())
    auto_names = {}
    for i, n in enumerate(auto, start=1):
        nm = "D%d" % i
        while nm in taken:
            nm += "_"
        auto_names[n] = nm
        taken.add(nm)
    names, wi = {}, 0
    for n in order:
        if n in named:
            names[n] = named[n]
        elif n in auto_names:
            names[n] = auto_names[n]
        else:
            wi += 1
            nm = "W%d" % wi
            while nm in taken:
                wi += 1
                nm = "W%d" % wi
            names[n] = nm
            taken.add(nm)
    return names

"""Cleaning the skeleton graph of SLAM noise (docs/grid_topomap.md, Method, steps 4 and 5): spurs into laser spoke
fans and room corners are pruned, clusters of junctions contracted, loops round small obstacles reduced to one edge
(longer ones kept, split by a node), pass-through nodes contracted; then doorways get a node at their narrowing.
"""

import numpy as np

from lifelong_nav.grid_topomap.field import _polyline_length
from lifelong_nav.grid_topomap.params import LOOP_KEEP, MERGE, SPUR, TIP


def _edge_path_from(G, u, v, k, a):
    d = G.edges[u, v, k]
    p = d["path"]
    # stored from d['src'] to the other end
    return p if d["src"] == a else p[::-1]


def _add_edge(G, a, b, path, res):
    G.add_edge(a, b, path=list(path), length=_polyline_length(path) * res, src=a)


def cleanup(G, field, R, spur=SPUR, tip=TIP, merge=MERGE, loop_keep=LOOP_KEEP, protected=()):
    """Prune, contract and de-duplicate the skeleton graph in place (see the package doc, step 4): the four passes
    repeat, in this order, until none changes anything (at most 100 rounds)."""
    edit = _GraphEdit(G, field, protected)
    changed = True
    rounds = 0
    while changed and rounds < 100:
        rounds += 1
        changed = edit.prune_leaves(R, spur, tip)
        changed = edit.reduce_loops(loop_keep) or changed  # every pass runs, whatever the ones before did
        changed = edit.merge_short(merge) or changed
        changed = edit.contract_pass_through(loop_keep) or changed
    return G


class _GraphEdit(object):
    """The clean-up's passes over one graph; each returns whether it changed the graph."""

    def __init__(self, G, field, protected):
        self.G, self.field, self.res = G, field, field.res
        self.protected = set(protected)
        self.next_id = max(G.nodes) + 1 if len(G) else 1

    def new_node(self, rc):
        n = self.next_id
        self.next_id += 1
        r, c = int(round(rc[0])), int(round(rc[1]))
        self.G.add_node(n, rc=(float(rc[0]), float(rc[1])), F=float(self.field.F[r, c]))
        return n

    def contract(self, u, v, k):
        """Merge v into u (u keeps its pose); v's other edges get the u-v path prepended."""
        G, res = self.G, self.res
        pv = _edge_path_from(G, u, v, k, u)  # u -> v
        G.remove_edge(u, v, k)
        for _, w, k2, d in list(G.edges(v, keys=True, data=True)):
            pw = _edge_path_from(G, v, w, k2, v)
            G.remove_edge(v, w, k2)
            target = u if w == v else w
            _add_edge(G, u, target, pv + pw[1:] if target != u or w != v else pv + pw[1:] + pv[::-1][1:], res)
        G.remove_node(v)

    def prune_leaves(self, R, spur, tip):
        """1. Leaves whose edge is shorter than spur or whose tip clearance is below R + tip."""
        G = self.G
        changed = False
        leaves = [n for n in G.nodes if G.degree(n) == 1 and n not in self.protected]
        for n in leaves:
            if n not in G or G.degree(n) != 1:
                continue
            (_, m, k, d), = list(G.edges(n, keys=True, data=True))
            if G.degree(m) < 2 and len(G) <= 2:
                continue
            if d["length"] < spur or G.nodes[n]["F"] < R + tip:
                G.remove_node(n)
                changed = True
        return changed

    def reduce_loops(self, loop_keep):
        """2. Self-loops and parallel edges: short loops lose an edge, longer ones are split by nodes."""
        G = self.G
        changed = False
        for u, v in list(set((min(a, b), max(a, b)) for a, b in G.edges())):
            if u not in G or v not in G or not G.has_edge(u, v):
                continue
            keys = sorted(G[u][v], key=lambda k: G.edges[u, v, k]["length"])
            if u == v:
                self._self_loops(u, keys, loop_keep)
            elif len(keys) >= 2:
                self._parallel(u, v, keys, loop_keep)
            else:
                continue
            changed = True  # keys is never empty: the edge u-v exists
        return changed

    def _self_loops(self, u, keys, loop_keep):
        """A self-loop shorter than loop_keep goes; a longer one becomes a loop of three edges through two new nodes."""
        G, res = self.G, self.res
        for k in keys:
            if G.edges[u, u, k]["length"] < loop_keep:
                G.remove_edge(u, u, k)
            else:
                p = _edge_path_from(G, u, u, k, u)
                G.remove_edge(u, u, k)
                i1, i2 = len(p) // 3, (2 * len(p)) // 3
                a, b = self.new_node(p[i1]), self.new_node(p[i2])
                _add_edge(G, u, a, p[:i1 + 1], res)
                _add_edge(G, a, b, p[i1:i2 + 1], res)
                _add_edge(G, b, u, p[i2:], res)

    def _parallel(self, u, v, keys, loop_keep):
        """The shortest of parallel u-v edges stays; another goes when its loop with the shortest is shorter than
        loop_keep, else it is split by a new node at its middle."""
        G, res = self.G, self.res
        shortest = G.edges[u, v, keys[0]]["length"]
        for k in keys[1:]:
            if G.edges[u, v, k]["length"] + shortest < loop_keep:
                G.remove_edge(u, v, k)
            else:
                p = _edge_path_from(G, u, v, k, u)
                G.remove_edge(u, v, k)
                m = self.new_node(p[len(p) // 2])
                _add_edge(G, u, m, p[:len(p) // 2 + 1], res)
                _add_edge(G, m, v, p[len(p) // 2:], res)

    def merge_short(self, merge):
        """3. Short edges between nodes, shortest first: the roomier (or protected) end absorbs the other."""
        G, protected = self.G, self.protected
        changed = False
        for u, v, k in sorted(G.edges(keys=True), key=lambda e: G.edges[e]["length"]):
            if u == v or u not in G or v not in G or not G.has_edge(u, v, k):
                continue
            if G.edges[u, v, k]["length"] >= max(merge, min(G.nodes[u]["F"], G.nodes[v]["F"])):
                continue
            if v in protected and u in protected:
                continue
            keep, drop = (u, v) if (u in protected or (v not in protected and G.nodes[u]["F"] >= G.nodes[v]["F"])) \
                else (v, u)
            self.contract(keep, drop, k)
            changed = True
        return changed

    def contract_pass_through(self, loop_keep):
        """4. Pass-through nodes: the two edges of a node of degree 2 become one."""
        G, res = self.G, self.res
        changed = False
        for n in list(G.nodes):
            if n in self.protected or n not in G or G.degree(n) != 2:
                continue
            es = list(G.edges(n, keys=True))
            if len(es) != 2 or any(e[1] == n for e in es):
                continue
            (_, a, ka), (_, b, kb) = es
            through = G.edges[n, a, ka]["length"] + G.edges[n, b, kb]["length"]
            if a == b or (G.has_edge(a, b) and through + min(G.edges[a, b, k]["length"] for k in G[a][b]) >= loop_keep):
                continue  # contracting would make a self-loop or a duplicate edge of a loop that is kept
            pa = _edge_path_from(G, n, a, ka, a)  # a -> n
            pb = _edge_path_from(G, n, b, kb, n)  # n -> b
            G.remove_node(n)
            _add_edge(G, a, b, pa + pb[1:], res)
            changed = True
        return changed


def split_doorways(G, field, ratio=0.6, max_half=0.6, min_side=1.0):
    """Put a node at the narrowest point of an edge that narrows well below both of its sides (a doorway)."""
    res = field.res
    next_id = max(G.nodes) + 1 if len(G) else 1
    work = list(G.edges(keys=True))
    count = 0
    while work:
        u, v, k = work.pop()
        if not G.has_edge(u, v, k):
            continue
        p = _edge_path_from(G, u, v, k, u)
        if len(p) < 5:
            continue
        pts = np.asarray(p)
        f = field.at(pts)
        seg = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T)))) * res
        inner = np.flatnonzero((seg > min_side) & (seg < seg[-1] - min_side))
        if not len(inner):
            continue
        i = int(inner[np.argmin(f[inner])])
        fmin = f[i]
        if fmin > max_half or fmin > ratio * min(f[:i].max(), f[i + 1:].max()):
            continue
        G.remove_edge(u, v, k)
        m = next_id
        next_id += 1
        r, c = p[i]
        G.add_node(m, rc=(float(r), float(c)), F=float(fmin), door=True)
        _add_edge(G, u, m, p[:i + 1], res)
        _add_edge(G, m, v, p[i:], res)
        count += 1
        work.extend([(u, m, k2) for k2 in G[u][m]] + [(m, v, k2) for k2 in G[m][v]])
    return count

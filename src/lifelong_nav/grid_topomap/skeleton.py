"""The skeleton (centre lines) of the kept free space as a graph (docs/grid_topomap.md, Method, step 3): skeleton pixels
with other than two neighbours are nodes (junctions, dead ends), the pixel chains between them edges.
"""

import numpy as np

from lifelong_nav.grid_topomap.field import _polyline_length

_NB = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def skeleton_graph(mask, field):
    """networkx MultiGraph of the skeleton of ``mask``: nodes with 'rc' (row, col) and 'F'; edges with 'path'
    (pixel points from the first node to the second) and 'length' (metres)."""
    import networkx as nx
    from scipy import ndimage
    from skimage.morphology import skeletonize
    sk = skeletonize(mask)
    nb = ndimage.convolve(sk.astype(np.uint8), np.ones((3, 3), dtype=np.uint8), mode="constant") - 1
    node_px = sk & (nb != 2)
    node_lab, n_nodes = ndimage.label(node_px, structure=np.ones((3, 3)))
    chain = sk & ~node_px
    chain_lab, n_chains = ndimage.label(chain, structure=np.ones((3, 3)))
    G = nx.MultiGraph()
    if n_nodes:
        _add_node_pixels(G, node_lab, field.F)
    next_id = n_nodes + 1
    if n_chains:
        for group in _chain_groups(chain_lab):
            next_id = _add_chain(G, group, node_lab, field, next_id)
    return G


def _add_node_pixels(G, node_lab, F):
    """One graph node per group of node pixels (label), at its pixel of the largest clearance."""
    W = node_lab.shape[1]
    idx = np.flatnonzero(node_lab)
    labs = node_lab.flat[idx]
    best = {}
    for k, lab in zip(idx.tolist(), labs.tolist()):
        r, c = divmod(k, W)
        if lab not in best or F[r, c] > best[lab][0]:
            best[lab] = (F[r, c], r, c)
    for lab, (f, r, c) in best.items():
        G.add_node(lab, rc=(float(r), float(c)), F=float(f))


def _chain_groups(chain_lab):
    """The flat pixel indices of each chain (label), chains in label order."""
    idx = np.flatnonzero(chain_lab)
    labs = chain_lab.flat[idx]
    order = np.argsort(labs, kind="stable")
    idx, labs = idx[order], labs[order]
    cuts = np.flatnonzero(np.diff(labs)) + 1
    return np.split(idx, cuts)


def _walk_chain(pix):
    """The pixels of a chain (set of (row, col)) in order, from its lowest end (or lowest pixel of a ring)."""
    def chain_nbrs(p):
        return [(p[0] + dr, p[1] + dc) for dr, dc in _NB if (p[0] + dr, p[1] + dc) in pix]

    ends = [p for p in pix if len(chain_nbrs(p)) <= 1]
    start = min(ends) if ends else min(pix)
    seq = [start]
    seen = {start}
    cur = start
    while True:
        cand = [q for q in chain_nbrs(cur) if q not in seen]
        if not cand:
            break
        # prefer 4-neighbours so the walk does not skip a pixel of a staircase
        cand.sort(key=lambda q: (abs(q[0] - cur[0]) + abs(q[1] - cur[1]), q))
        cur = cand[0]
        seq.append(cur)
        seen.add(cur)
    return seq


def _touching(p, node_lab):
    """Labels of the node pixels 8-adjacent to pixel p."""
    H, W = node_lab.shape
    out = set()
    for dr, dc in _NB:
        r, c = p[0] + dr, p[1] + dc
        if 0 <= r < H and 0 <= c < W and node_lab[r, c]:
            out.add(int(node_lab[r, c]))
    return out


def _add_chain(G, group, node_lab, field, next_id):
    """The edge of one chain between the nodes it touches (a ring of its own: three nodes); the next free node id."""
    W = node_lab.shape[1]
    res = field.res
    pix = set(divmod(int(k), W) for k in group)
    seq = _walk_chain(pix)
    a_set, b_set = _touching(seq[0], node_lab), _touching(seq[-1], node_lab)
    pts = [(float(r), float(c)) for r, c in seq]
    if not a_set and not b_set:
        return _add_ring(G, seq, pts, field, next_id)
    if not a_set:
        a_set = b_set
    if not b_set:
        b_set = a_set
    if len(seq) == 1 and len(a_set) >= 2:
        u, v = sorted(a_set)[:2]
    else:
        u = min(a_set)
        v = min(b_set - {u}) if len(b_set - {u}) and len(seq) == 1 else min(b_set)
    path = [G.nodes[u]["rc"]] + pts + [G.nodes[v]["rc"]]
    G.add_edge(u, v, path=path, length=_polyline_length(path) * res, src=u)
    return next_id


def _add_ring(G, seq, pts, field, next_id):
    """A closed ring without any junction: three nodes keep it a loop of the graph; the next free node id."""
    F, res = field.F, field.res
    k = len(seq)
    ids = []
    for t in (0, k // 3, (2 * k) // 3):
        r, c = seq[t]
        G.add_node(next_id, rc=(float(r), float(c)), F=float(F[r, c]))
        ids.append((next_id, t))
        next_id += 1
    for (u, tu), (v, tv) in zip(ids, ids[1:] + [(ids[0][0], k)]):
        seg = [pts[t % k] for t in range(tu, tv + 1)]
        G.add_edge(u, v, path=seg, length=_polyline_length(seg) * res, src=u)
    return next_id

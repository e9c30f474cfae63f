"""SLAM occupancy grid (map_server YAML + PGM/PNG) -> topological graph map + simulator world (docs/grid_topomap.md).

ROS-free: numpy, scipy, scikit-image, networkx and PIL only; nothing here imports the core binding, so the
extraction runs (and is tested) without a build. The script scripts/grid_to_topomap validates the outputs with the
core's loaders before writing them.

Pipeline (docs/grid_topomap.md gives the numbers and why):
1. Read the grid exactly as map_server does: p = (255 - mean colour) / 255 (negate flips the colour), p >
   occupied_thresh is occupied, p < free_thresh is free, anything else unknown (mode trinary); mode scale also
   marks a transparent pixel unknown; mode raw reads the value as an occupancy percentage. Unknown and occupied
   cells (and everything outside the image) are blocked.
2. Clearance field F: metres from each pixel centre to the nearest blocked cell. The robot's centre may be where
   F >= R = robot radius + margin: that one threshold removes laser spokes (thin free rays into unknown), speckle
   gaps and clutter passages too narrow to drive. Only the 4-connected part holding Home is kept. Obstacles of a
   few cells (speckle, chair legs) are left out of the topology (a second field) and routed round afterwards.
3. The skeleton (centre lines) of that part becomes a graph: skeleton pixels with other than two neighbours are
   nodes (junctions, dead ends), the pixel chains between them edges.
4. Clean-up, repeated until nothing changes: prune leaves shorter than ``spur`` or whose tip is narrower than
   R + ``tip`` (a spur into a spoke fan or a room corner); contract edges shorter than ``merge`` (clusters of
   junctions); keep the shortest of parallel edges around small obstacles, split longer ones so their loop stays;
   contract pass-through nodes.
5. Doorways: an edge whose clearance dips well below both of its sides gets a node at the narrowing.
6. Geometry: every edge's chain is straightened greedily (the farthest chain point that a straight segment reaches
   while keeping F >= R everywhere, sampled every quarter pixel) -- the ``via`` corners; shortcuts then join nodes
   whose straight line has the clearance and is much shorter than the graph route between them.
7. Places are joined by the cheapest path in the free space to the nearest edge (split there) or node, straightened
   the same way. Without places, Home is the free point nearest the map origin in the largest free part and
   destinations are dead ends / room centres picked by seeded farthest-point sampling.
8. The world: boxes covering every occupied cell, merged greedily into large axis-aligned rectangles that may also
   cover unknown space and free space far from the kept part (never space the robot uses); the spawn at Home.

Coordinates: pixel (row i, column j) has its centre at map point origin + R(yaw) * ((j + 0.5) res, (H - i - 0.5) res),
row 0 being the top row of the image (map_server's convention).
"""

import io
import json
import math
import os
import random
import re

import numpy as np

NAME_RE = re.compile(r"^[A-Za-z0-9_]{1,255}$")
MIN_PLACE_GAP = 0.1  # metres between two places
MAX_DEGREE = 8  # the map format's kMaxDegree (docs/map_format.md)

# Defaults, documented in docs/grid_topomap.md.
ROBOT_RADIUS = 0.105  # TurtleBot3 Burger footprint radius, metres
MARGIN = 0.08  # added to the robot radius for the centre-line space and every straightened segment
SPUR = 1.0  # leaves whose edge is shorter than this (metres) are pruned
TIP = 0.10  # leaves whose tip clearance is below R + TIP are pruned (spoke fans, room corners)
MERGE = 0.6  # edges shorter than this (metres, or than the smaller clearance of their ends) are contracted
LOOP_KEEP = 6.0  # a loop (parallel edge pair or self-loop) with a longer perimeter is kept (split by a node)
HOLE = 1.0  # obstacles whose no-go zone is smaller than this (m^2) ...
SPECK = 0.06  # ... and that are at most this big themselves (m^2, at least 4 cells) do not shape the topology
SHORTCUT = 1.25  # a straight edge joins two nodes whose graph route is longer than this times their distance
PLACE_SHORTCUT = 1.1  # the same for a place's straight lines
SAMPLE = 0.25  # segment sampling step for the clearance check, pixels


class GridError(ValueError):
    """A grid, places file or request the tool refuses; the message names the file and the reason."""


# -- reading ----------------------------------------------------------------------------------------------------

def _finite_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class Grid(object):
    """A map_server grid: ``free``, ``occupied``, ``unknown`` (bool H x W, row 0 = top), resolution, origin."""

    def __init__(self, free, occupied, resolution, origin=(0.0, 0.0, 0.0), source="<grid>", image=None):
        self.free = np.asarray(free, dtype=bool)
        self.occupied = np.asarray(occupied, dtype=bool) & ~self.free
        self.unknown = ~(self.free | self.occupied)
        self.res = float(resolution)
        self.origin = tuple(float(v) for v in origin)
        self.source = source
        self.image = image  # path of the image file (for the error messages and the inputs list)
        self.H, self.W = self.free.shape
        self._c, self._s = math.cos(self.origin[2]), math.sin(self.origin[2])

    def to_xy(self, r, c):
        """Map frame point (metres) of continuous pixel coordinates (row, column; centres at integers)."""
        lx = (np.asarray(c, dtype=float) + 0.5) * self.res
        ly = (self.H - np.asarray(r, dtype=float) - 0.5) * self.res
        return (self.origin[0] + self._c * lx - self._s * ly, self.origin[1] + self._s * lx + self._c * ly)

    def to_rc(self, x, y):
        dx, dy = x - self.origin[0], y - self.origin[1]
        lx, ly = self._c * dx + self._s * dy, -self._s * dx + self._c * dy
        return (self.H - ly / self.res - 0.5, lx / self.res - 0.5)


def grid_from_values(p, resolution, origin=(0.0, 0.0, 0.0), occupied_thresh=0.65, free_thresh=0.196,
                     source="<grid>", unknown=None):
    """Grid from occupancy probabilities p in [0, 1] (H x W; row 0 = top) with map_server's thresholds."""
    p = np.asarray(p, dtype=float)
    free = p < free_thresh
    occ = p > occupied_thresh
    if unknown is not None:
        free &= ~unknown
        occ &= ~unknown
    return Grid(free, occ, resolution, origin, source)


def _image_values(data, path, mode, negate):
    """(p, unknown-mask or None) of image bytes as map_server reads them."""
    from PIL import Image
    try:
        im = Image.open(io.BytesIO(data))
        im.load()
    except Exception as exc:  # PIL raises many types for bad files
        raise GridError("%s: not a readable PGM or PNG image (%s)" % (path, str(exc).split("\n")[0]))
    if im.width < 2 or im.height < 2:
        raise GridError("%s: image of %d x %d pixels is too small for a map" % (path, im.width, im.height))
    alpha = None
    if im.mode in ("I;16", "I;16B", "I;16L", "I"):
        a = np.asarray(im, dtype=np.float64)
        top = 65535.0 if a.max() > 255 else 255.0
        colour = a * (255.0 / top)
    else:
        if im.mode in ("LA", "RGBA", "PA") or (im.mode == "P" and "transparency" in im.info):
            im = im.convert("RGBA")
            a = np.asarray(im, dtype=np.float64)
            alpha = a[..., 3]
            colour = a[..., :3].mean(axis=2)
        elif im.mode == "L":
            colour = np.asarray(im, dtype=np.float64)
        elif im.mode == "1":
            colour = np.asarray(im.convert("L"), dtype=np.float64)
        else:
            colour = np.asarray(im.convert("RGB"), dtype=np.float64).mean(axis=2)
    if negate:
        colour = 255.0 - colour
    unknown = None
    if mode == "raw":
        p = colour / 100.0  # raw: the value is the occupancy in percent; above 100 (255 = -1) is unknown
        unknown = colour > 100.0
    else:
        p = (255.0 - colour) / 255.0
        if mode == "scale" and alpha is not None:
            unknown = alpha < 255.0
    return p, unknown


def load_grid(yaml_path):
    """Read a map_server YAML and its image; GridError naming the file and the reason."""
    import yaml
    from lifelong_nav.files import FileError, read_input
    try:
        text = read_input(yaml_path, "grid YAML", GridError)
    except FileError as exc:
        raise GridError(str(exc))
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise GridError("%s: not YAML (%s)" % (yaml_path, " ".join(str(exc).split())[:120]))
    if not isinstance(doc, dict):
        raise GridError("%s: not a map_server map YAML (expected a mapping with image, resolution, origin)" % yaml_path)
    for key in ("image", "resolution", "origin"):
        if key not in doc:
            raise GridError("%s: missing '%s'" % (yaml_path, key))
    image = doc["image"]
    if not isinstance(image, str) or not image:
        raise GridError("%s: 'image' must be a file name, got %r" % (yaml_path, image))
    res = doc["resolution"]
    if not _finite_number(res) or res <= 0:
        raise GridError("%s: 'resolution' must be a finite number > 0, got %r" % (yaml_path, res))
    origin = doc["origin"]
    if not isinstance(origin, list) or len(origin) != 3 or not all(_finite_number(v) for v in origin):
        raise GridError("%s: 'origin' must be [x, y, yaw] of finite numbers, got %r" % (yaml_path, origin))
    occ_t = doc.get("occupied_thresh", 0.65)
    free_t = doc.get("free_thresh", 0.196)
    for key, v in (("occupied_thresh", occ_t), ("free_thresh", free_t)):
        if not _finite_number(v) or not 0.0 <= v <= 1.0:
            raise GridError("%s: '%s' must be a number in [0, 1], got %r" % (yaml_path, key, v))
    if free_t > occ_t:
        raise GridError("%s: free_thresh %g is above occupied_thresh %g" % (yaml_path, free_t, occ_t))
    negate = doc.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise GridError("%s: 'negate' must be 0 or 1, got %r" % (yaml_path, negate))
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise GridError("%s: 'mode' must be trinary, scale or raw, got %r" % (yaml_path, mode))
    img_path = image if os.path.isabs(image) else os.path.join(os.path.dirname(os.path.abspath(yaml_path)), image)
    try:
        data = read_input(img_path, "map image", GridError)
    except FileError as exc:
        raise GridError("%s: image: %s" % (yaml_path, exc))
    except GridError as exc:
        raise GridError("%s: image: %s" % (yaml_path, exc))
    try:
        p, unknown = _image_values(data, img_path, mode, bool(negate))
    except GridError as exc:
        raise GridError("%s: image does not match: %s" % (yaml_path, exc))
    g = grid_from_values(p, float(res), [float(v) for v in origin], occ_t, free_t, yaml_path, unknown)
    g.image = img_path
    if not g.free.any():
        raise GridError("%s: no free space (no pixel below free_thresh %g in %s)" % (yaml_path, free_t, image))
    return g


def load_places(path):
    """[(name, x, y)] of a places file ``places: [{name, x, y}, ...]``; GridError naming the file and the entry."""
    import yaml
    from lifelong_nav.files import FileError, read_input
    try:
        text = read_input(path, "places file", GridError)
    except FileError as exc:
        raise GridError(str(exc))
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise GridError("%s: not YAML (%s)" % (path, " ".join(str(exc).split())[:120]))
    if not isinstance(doc, dict) or set(doc) != {"places"} or not isinstance(doc["places"], list):
        raise GridError("%s: a places file is one key 'places:' with a list of {name, x, y}" % path)
    if not doc["places"]:
        raise GridError("%s: 'places' is empty" % path)
    out, seen = [], set()
    for i, e in enumerate(doc["places"]):
        if not isinstance(e, dict):
            raise GridError("%s: places[%d] is not a mapping {name, x, y}" % (path, i))
        extra = sorted(str(k) for k in e if k not in ("name", "x", "y", "yaw"))
        if extra:
            raise GridError("%s: places[%d]: unknown key '%s' (allowed: name, x, y, yaw)" % (path, i, extra[0]))
        for k in ("name", "x", "y"):
            if k not in e:
                raise GridError("%s: places[%d]: missing '%s'" % (path, i, k))
        name = e["name"]
        if not isinstance(name, str) or not NAME_RE.match(name) or name == "U":
            raise GridError("%s: places[%d]: name %r is not a map node name (1-255 of [A-Za-z0-9_], not U)"
                            % (path, i, name))
        if name in seen:
            raise GridError("%s: places[%d]: place '%s' is named twice" % (path, i, name))
        seen.add(name)
        for k in ("x", "y"):
            if not _finite_number(e[k]):
                raise GridError("%s: place '%s': %s must be a finite number, got %r" % (path, name, k, e[k]))
        if "yaw" in e and not _finite_number(e["yaw"]):
            raise GridError("%s: place '%s': yaw must be a finite number, got %r" % (path, name, e["yaw"]))
        out.append((name, float(e["x"]), float(e["y"])))
    for i, (a, ax, ay) in enumerate(out):  # two nodes on one spot would make an edge of no length
        for b, bx, by in out[:i]:
            if math.hypot(ax - bx, ay - by) < MIN_PLACE_GAP:
                raise GridError("%s: places '%s' and '%s' are %.3f m apart; they must be at least %g m apart"
                                % (path, b, a, math.hypot(ax - bx, ay - by), MIN_PLACE_GAP))
    return out


# -- clearance and straight segments -------------------------------------------------------------------------------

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


# -- skeleton graph ------------------------------------------------------------------------------------------------

_NB = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def skeleton_graph(mask, field):
    """networkx MultiGraph of the skeleton of ``mask``: nodes with 'rc' (row, col) and 'F'; edges with 'path'
    (pixel points from the first node to the second) and 'length' (metres)."""
    import networkx as nx
    from scipy import ndimage
    from skimage.morphology import skeletonize
    sk = skeletonize(mask)
    H, W = sk.shape
    nb = ndimage.convolve(sk.astype(np.uint8), np.ones((3, 3), dtype=np.uint8), mode="constant") - 1
    node_px = sk & (nb != 2)
    node_lab, n_nodes = ndimage.label(node_px, structure=np.ones((3, 3)))
    chain = sk & ~node_px
    chain_lab, n_chains = ndimage.label(chain, structure=np.ones((3, 3)))
    G = nx.MultiGraph()
    F = field.F
    res = field.res
    if n_nodes:
        idx = np.flatnonzero(node_lab)
        labs = node_lab.flat[idx]
        best = {}
        for k, lab in zip(idx.tolist(), labs.tolist()):
            r, c = divmod(k, W)
            if lab not in best or F[r, c] > best[lab][0]:
                best[lab] = (F[r, c], r, c)
        for lab, (f, r, c) in best.items():
            G.add_node(lab, rc=(float(r), float(c)), F=float(f))
    next_id = n_nodes + 1

    def rc_of(n):
        return G.nodes[n]["rc"]

    if n_chains:
        idx = np.flatnonzero(chain_lab)
        labs = chain_lab.flat[idx]
        order = np.argsort(labs, kind="stable")
        idx, labs = idx[order], labs[order]
        cuts = np.flatnonzero(np.diff(labs)) + 1
        for group in np.split(idx, cuts):
            pix = set(divmod(int(k), W) for k in group)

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

            def touching(p):
                out = set()
                for dr, dc in _NB:
                    r, c = p[0] + dr, p[1] + dc
                    if 0 <= r < H and 0 <= c < W and node_lab[r, c]:
                        out.add(int(node_lab[r, c]))
                return out

            a_set, b_set = touching(seq[0]), touching(seq[-1])
            pts = [(float(r), float(c)) for r, c in seq]
            if not a_set and not b_set:
                # a closed ring without any junction: three nodes keep it a loop of the graph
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
                continue
            if not a_set:
                a_set = b_set
            if not b_set:
                b_set = a_set
            if len(seq) == 1 and len(a_set) >= 2:
                u, v = sorted(a_set)[:2]
            else:
                u = min(a_set)
                v = min(b_set - {u}) if len(b_set - {u}) and len(seq) == 1 else min(b_set)
            path = [rc_of(u)] + pts + [rc_of(v)]
            G.add_edge(u, v, path=path, length=_polyline_length(path) * res, src=u)
    return G


def _edge_path_from(G, u, v, k, a):
    d = G.edges[u, v, k]
    p = d["path"]
    # stored from d['src'] to the other end
    return p if d["src"] == a else p[::-1]


def _add_edge(G, a, b, path, res):
    G.add_edge(a, b, path=list(path), length=_polyline_length(path) * res, src=a)


def cleanup(G, field, R, spur=SPUR, tip=TIP, merge=MERGE, loop_keep=LOOP_KEEP, protected=()):
    """Prune, contract and de-duplicate the skeleton graph in place (see the module doc, step 4)."""
    res = field.res
    protected = set(protected)
    next_id = [max(G.nodes) + 1 if len(G) else 1]

    def new_node(rc):
        n = next_id[0]
        next_id[0] += 1
        r, c = int(round(rc[0])), int(round(rc[1]))
        G.add_node(n, rc=(float(rc[0]), float(rc[1])), F=float(field.F[r, c]))
        return n

    def contract(u, v, k):
        """Merge v into u (u keeps its pose); v's other edges get the u-v path prepended."""
        pv = _edge_path_from(G, u, v, k, u)  # u -> v
        G.remove_edge(u, v, k)
        for _, w, k2, d in list(G.edges(v, keys=True, data=True)):
            pw = _edge_path_from(G, v, w, k2, v)
            G.remove_edge(v, w, k2)
            target = u if w == v else w
            _add_edge(G, u, target, pv + pw[1:] if target != u or w != v else pv + pw[1:] + pv[::-1][1:], res)
        G.remove_node(v)

    changed = True
    rounds = 0
    while changed and rounds < 100:
        changed = False
        rounds += 1
        # 1. leaves
        leaves = [n for n in G.nodes if G.degree(n) == 1 and n not in protected]
        for n in leaves:
            if n not in G or G.degree(n) != 1:
                continue
            (_, m, k, d), = list(G.edges(n, keys=True, data=True))
            if G.degree(m) < 2 and len(G) <= 2:
                continue
            if d["length"] < spur or G.nodes[n]["F"] < R + tip:
                G.remove_node(n)
                changed = True
        # 2. self-loops and parallel edges
        for u, v in list(set((min(a, b), max(a, b)) for a, b in G.edges())):
            if u not in G or v not in G or not G.has_edge(u, v):
                continue
            keys = sorted(G[u][v], key=lambda k: G.edges[u, v, k]["length"])
            if u == v:
                for k in keys:
                    if G.edges[u, v, k]["length"] < loop_keep:
                        G.remove_edge(u, v, k)
                    else:
                        p = _edge_path_from(G, u, v, k, u)
                        G.remove_edge(u, v, k)
                        i1, i2 = len(p) // 3, (2 * len(p)) // 3
                        a, b = new_node(p[i1]), new_node(p[i2])
                        _add_edge(G, u, a, p[:i1 + 1], res)
                        _add_edge(G, a, b, p[i1:i2 + 1], res)
                        _add_edge(G, b, u, p[i2:], res)
                    changed = True
                continue
            if len(keys) < 2:
                continue
            shortest = G.edges[u, v, keys[0]]["length"]
            for k in keys[1:]:
                if G.edges[u, v, k]["length"] + shortest < loop_keep:
                    G.remove_edge(u, v, k)
                else:
                    p = _edge_path_from(G, u, v, k, u)
                    G.remove_edge(u, v, k)
                    m = new_node(p[len(p) // 2])
                    _add_edge(G, u, m, p[:len(p) // 2 + 1], res)
                    _add_edge(G, m, v, p[len(p) // 2:], res)
                changed = True
        # 3. short edges between nodes
        for u, v, k in sorted(G.edges(keys=True), key=lambda e: G.edges[e]["length"]):
            if u == v or u not in G or v not in G or not G.has_edge(u, v, k):
                continue
            if G.edges[u, v, k]["length"] >= max(merge, min(G.nodes[u]["F"], G.nodes[v]["F"])):
                continue
            if v in protected and u in protected:
                continue
            keep, drop = (u, v) if (u in protected or (v not in protected and G.nodes[u]["F"] >= G.nodes[v]["F"])) \
                else (v, u)
            contract(keep, drop, k)
            changed = True
        # 4. pass-through nodes
        for n in list(G.nodes):
            if n in protected or n not in G or G.degree(n) != 2:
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
    return G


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


# -- the extraction ------------------------------------------------------------------------------------------------

class Place(object):
    def __init__(self, name, x, y):
        self.name, self.x, self.y = name, float(x), float(y)
        self.snap = 0.0
        self.node = None
        self.auto = False  # Home made by the tool, not a place of the file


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


def _nearest_in(mask, rc):
    """Nearest True pixel of mask to a continuous pixel point, or None."""
    idx = np.argwhere(mask)
    if not len(idx):
        return None
    d = (idx[:, 0] - rc[0]) ** 2 + (idx[:, 1] - rc[1]) ** 2
    return tuple(int(v) for v in idx[int(np.argmin(d))])


class Extractor(object):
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
        from scipy import ndimage
        g = self.grid
        self.log("grid %d x %d px at %.3g m, %d free / %d occupied / %d unknown"
                 % (g.W, g.H, g.res, g.free.sum(), g.occupied.sum(), g.unknown.sum()))
        field = Field(g)
        self.field = field
        F = field.F
        feas = F >= self.R
        if not feas.any():
            raise GridError("%s: no free space with %.3f m clearance for the robot (radius %.3f m + margin %.3f m)"
                            % (g.source, self.R, self.r, self.margin))
        lab, n_lab = ndimage.label(feas)  # 4-connected
        sizes = np.bincount(lab.ravel())
        sizes[0] = 0
        places = [Place(*p) for p in (places or [])]
        names = [p.name for p in places]
        if home is not None and home not in names:
            raise GridError("%s: --home %s is not one of its places (%s)" % (places_source, home, ", ".join(names)))
        if home is None and "Home" in names:
            home = "Home"
        # Home's part
        if home is not None:
            hp = places[names.index(home)]
            hrc = g.to_rc(hp.x, hp.y)
            part = self._part_of(hrc, lab, hp, places_source)
            home_place = hp
        else:
            big = int(np.argmax(sizes))
            o = g.to_rc(0.0, 0.0)
            near = _nearest_in(lab == big, o)
            home_place = Place("Home", *self.xy(near))
            home_place.rc, home_place.auto = (float(near[0]), float(near[1])), True
            part = big
            self.log("Home: the free point nearest the map origin in the largest free part, (%.3f, %.3f)"
                     % (home_place.x, home_place.y))
            places = [home_place] + places
        keep = lab == part
        self.keep = keep
        self.log("kept the free part holding Home: %d of %d parts, %.1f m^2"
                 % (1, n_lab, keep.sum() * g.res ** 2))
        # places must lie in that part
        for p in places:
            if p is not home_place:
                self._part_of(g.to_rc(p.x, p.y), lab, p, places_source, want=part)
        # Topology: small obstacles (speckle, chair legs) do not make loops; their cells are left out of the
        # clearance used for the skeleton and the clean-up, and the edges are routed round them afterwards.
        from skimage.morphology import remove_small_holes
        filled = remove_small_holes(keep, area_threshold=max(1, int(HOLE / g.res ** 2))) & ~keep
        if filled.any():  # only holes round a few cells: a pillar or a table still makes its loop
            hl, nh = ndimage.label(filled)
            cells = ndimage.sum(~g.free, hl, index=np.arange(1, nh + 1))
            small = np.concatenate(([False], cells <= max(4.0, SPECK / g.res ** 2)))
            filled = small[hl]
        tfield = Field(g, ~g.free & ~filled) if filled.any() else field
        tlab, _ = ndimage.label(tfield.F >= self.R)
        hr, hc = np.argwhere(keep)[0]
        tkeep = tlab == tlab[hr, hc]
        G = skeleton_graph(tkeep, tfield)
        self.log("skeleton graph: %d nodes, %d edges" % (G.number_of_nodes(), G.number_of_edges()))
        if G.number_of_nodes() == 0:
            r, c = _nearest_in(keep, g.to_rc(home_place.x, home_place.y))
            G.add_node(1, rc=(float(r), float(c)), F=float(F[r, c]))
        cleanup(G, tfield, self.R, spur=self.spur)
        n_doors = split_doorways(G, tfield)
        self.log("after clean-up: %d nodes, %d edges, %d doorways" % (G.number_of_nodes(), G.number_of_edges(), n_doors))
        # nodes onto the real free space, edges round the small obstacles, then straightened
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
        self.G = G
        self._attach_places(places, home_place, places_source)
        self._finish(prune_leaves=len(places) > 1 and not destinations)
        self._shortcuts()
        self._limit_degree()
        return self._result(places, home_place, destinations, seed)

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

    # -- places ---------------------------------------------------------------------------------------------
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
        g, F, field = self.grid, self.field.F, self.field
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
            # the closest point of the edge's polyline to the reached pixel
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
            total = acc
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

    # -- shortcuts and degree ------------------------------------------------------------------------------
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

    # -- result ---------------------------------------------------------------------------------------------
    def _result(self, places, home_place, n_dest, seed):
        import networkx as nx
        G, g, field = self.G, self.grid, self.field
        place_nodes = getattr(self, "place_nodes", {})
        home_n = place_nodes[home_place.name]
        named = {n: name for name, n in place_nodes.items()}
        dests = [n for name, n in place_nodes.items() if n != home_n]
        auto = []
        if n_dest:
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
        # order: breadth-first from Home, neighbours by heading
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
            raise GridError("%s: internal: the graph is not connected" % g.source)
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
        res = TopoResult()
        dest_set = set(dests) | set(auto)
        if not dest_set:
            raise GridError("%s: no destination: give --places with more than Home, or --destinations N" % g.source)
        index = {}
        for n in order:
            x, y = self.xy(G.nodes[n]["rc"])
            kind = "home" if n == home_n else "destination" if n in dest_set else "waypoint"
            index[n] = len(res.nodes)
            res.nodes.append({"name": names[n], "kind": kind, "x": round(x, 3), "y": round(y, 3)})
            res.pixel_nodes.append(G.nodes[n]["rc"])
        edges = []
        for u, v, k, d in G.edges(keys=True, data=True):
            poly = d["poly"] if d["src"] == u else d["poly"][::-1]
            a, b = (u, v) if index[u] < index[v] else (v, u)
            if a != u:
                poly = poly[::-1]
            edges.append((index[a], index[b], poly))
        edges.sort(key=lambda e: (e[0], e[1]))
        min_clear = float("inf")
        for ia, ib, poly in edges:
            via = [self.xy(pt) for pt in poly[1:-1]]
            res.links.append({"from": res.nodes[ia]["name"], "to": res.nodes[ib]["name"],
                              "via": [(round(x, 3), round(y, 3)) for x, y in via]})
            res.pixel_links.append(poly)
            for a, b in zip(poly[:-1], poly[1:]):
                min_clear = min(min_clear, field.segment_min(a, b))
        for n in order:
            min_clear = min(min_clear, float(field.at([G.nodes[n]["rc"]])[0]))
        res.places = {p.name: round(p.snap, 3) for p in places if not p.auto}
        hx, hy = res.nodes[0]["x"], res.nodes[0]["y"]
        first = [e for e in edges if e[0] == 0]
        yaw = 0.0
        if first:
            tx, ty = self.xy(first[0][2][1])
            yaw = math.atan2(ty - hy, tx - hx)
        res.robot = (hx, hy, round(yaw, 4))
        res.walls = wall_boxes(g, self.keep, self.R + 2 * g.res)
        n_e = len(res.links)
        res.stats = {"nodes": len(res.nodes), "edges": n_e, "cycles": n_e - len(res.nodes) + 1,
                     "destinations": len(dest_set), "min_clearance_m": round(min_clear, 4),
                     "clearance_m": round(self.R, 4), "robot_radius": self.r, "shortcuts": self.n_shortcuts,
                     "walls": len(res.walls)}
        return res


# -- the world -----------------------------------------------------------------------------------------------------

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

    def run(line, i):
        """[a, b) of the True run of a 1-D array that holds index i."""
        a = i
        left = np.flatnonzero(~line[:i])
        a = int(left[-1]) + 1 if len(left) else 0
        right = np.flatnonzero(~line[i:])
        b = i + int(right[0]) if len(right) else len(line)
        return a, b

    for r in range(H):
        while True:
            cols = np.flatnonzero(todo[r])
            if not len(cols):
                break
            c = int(cols[0])
            # horizontal: the row's run, extended down while the whole span stays non-free
            a, b = run(allowed[r], c)
            r1 = r + 1
            while r1 < H and allowed[r1, a:b].all():
                r1 += 1
            h_rect = (r, a, r1, b)
            # vertical: the column's run from here down, extended sideways
            r0_, rb = run(allowed[:, c], r)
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


def _wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


# -- text ----------------------------------------------------------------------------------------------------------

def _fmt(v, digits=3):
    s = ("%.*f" % (digits, v)).rstrip("0")
    s = s + "0" if s.endswith(".") else s
    return "0.0" if s in ("-0.0", "-0") else s


def map_text(name, result, world_name, header=""):
    """The graph map YAML (docs/map_format.md, graph maps): one flow mapping per node and per link."""
    lines = [("# " + h).rstrip() for h in header.strip("\n").splitlines()]
    lines += ["name: %s" % name, "frame_id: map", "world: %s" % world_name, "nodes:"]
    for n in result.nodes:
        lines.append("  - {name: %s, kind: %s, x: %s, y: %s}" % (n["name"], n["kind"], _fmt(n["x"]), _fmt(n["y"])))
    lines.append("links:" if result.links else "links: []")
    for e in result.links:
        s = "  - {from: %s, to: %s" % (e["from"], e["to"])
        if e["via"]:
            s += ", via: [%s]" % ", ".join("[%s, %s]" % (_fmt(x), _fmt(y)) for x, y in e["via"])
        lines.append(s + "}")
    return "\n".join(lines) + "\n"


def world_text(result, header=""):
    """The world YAML (docs/world_format.md): walls and the spawn pose at Home."""
    lines = [("# " + h).rstrip() for h in header.strip("\n").splitlines()]
    x, y, yaw = result.robot
    lines += ["frame_id: map", "robot: {x: %s, y: %s, yaw: %s}" % (_fmt(x, 4), _fmt(y, 4), _fmt(yaw, 4))]
    lines.append("walls:" if result.walls else "walls: []")
    for wx, wy, L, T, yaw in result.walls:
        lines.append("  - {x: %s, y: %s, length: %s, thickness: %s, yaw: %s}"
                     % (_fmt(wx, 4), _fmt(wy, 4), _fmt(L, 4), _fmt(T, 4), _fmt(yaw, 4)))
    lines.append("obstacles: []")
    return "\n".join(lines) + "\n"


def picture(grid, result, keep=None):
    """PNG bytes: the grid (free white, unknown grey, occupied black, the kept free part tinted), the graph's
    edges (blue, through their via corners), nodes (Home yellow, destinations red, waypoints blue) with names."""
    from PIL import Image, ImageDraw
    H, W = grid.H, grid.W
    scale = max(1, min(3, 2400 // max(H, W)))
    rgb = np.full((H, W, 3), 190, dtype=np.uint8)
    rgb[grid.free] = (255, 255, 255)
    if keep is not None:
        rgb[keep] = (225, 240, 225)
    rgb[grid.occupied] = (0, 0, 0)
    im = Image.fromarray(rgb).resize((W * scale, H * scale), Image.NEAREST)
    dr = ImageDraw.Draw(im)

    def P(rc):
        return ((rc[1] + 0.5) * scale, (rc[0] + 0.5) * scale)

    for poly in result.pixel_links:
        dr.line([P(p) for p in poly], fill=(30, 80, 220), width=max(1, scale))
    colours = {"home": (240, 190, 0), "destination": (220, 30, 30), "waypoint": (30, 80, 220)}
    for n, rc in zip(result.nodes, result.pixel_nodes):
        x, y = P(rc)
        rad = 2 + scale * (2 if n["kind"] != "waypoint" else 1)
        dr.ellipse([x - rad, y - rad, x + rad, y + rad], fill=colours[n["kind"]], outline=(0, 0, 0))
    font = None
    try:  # DejaVu when the system has it (matplotlib's dependency fonts-dejavu-core), else PIL's bitmap font
        from PIL import ImageFont
        font = ImageFont.truetype("DejaVuSans-Bold.ttf", 9 + 4 * scale)
    except (OSError, ImportError):
        font = None
    for n, rc in zip(result.nodes, result.pixel_nodes):
        if n["kind"] != "waypoint":
            x, y = P(rc)
            dr.text((x + 4 + 2 * scale, y - 6 - 2 * scale), n["name"], font=font, stroke_width=2,
                    stroke_fill=(255, 255, 255), fill=(150, 0, 0) if n["kind"] == "destination" else (110, 70, 0))
    buf = io.BytesIO()
    im.save(buf, format="PNG")
    return buf.getvalue()


def summary_json(result, out, world, wall_s):
    d = dict(result.stats)
    d.update({"places": result.places, "world": world, "out": out, "wall_s": round(wall_s, 3)})
    return json.dumps(d)

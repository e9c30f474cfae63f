#!/usr/bin/python3
"""grid_route_ratio.py GRID.yaml MAP.yaml [--robot-radius R] [--pairs N] [--seed S]

Route quality of a graph map made by grid_to_topomap (docs/grid_topomap.md): for pairs of the map's destinations
and Home, the graph's shortest route (Dijkstra over edge polylines, via corners included) over the free-space
geodesic on the grid: the shortest 8-connected path of the robot's centre through cells at least the robot radius
from every occupied or unknown cell (skimage MCP_Geometric on a Euclidean distance transform, independent of the
tool's clearance field and skeleton), then straightened (greedy farthest visible point, clearance >= the radius)
so that the 8-connected path's detours of up to 8 % do not flatter the ratio. One JSON line: median, p90, max of the ratios, and the pairs measured.
"""
import argparse
import json
import math
import os
import random
import sys

import networkx as nx
import numpy as np
import yaml

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "src"))


def main():
    from scipy import ndimage
    from skimage.graph import MCP_Geometric
    from lifelong_nav.grid_topomap import Field, load_grid
    ap = argparse.ArgumentParser()
    ap.add_argument("grid")
    ap.add_argument("map")
    ap.add_argument("--robot-radius", type=float, default=0.105)
    ap.add_argument("--pairs", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    g = load_grid(a.grid)
    doc = yaml.safe_load(open(a.map))
    G = nx.Graph()
    pos = {n["name"]: (n["x"], n["y"]) for n in doc["nodes"]}
    for e in doc["links"]:
        pts = [pos[e["from"]]] + [tuple(p) for p in e.get("via", [])] + [pos[e["to"]]]
        G.add_edge(e["from"], e["to"], w=sum(math.dist(p, q) for p, q in zip(pts, pts[1:])))
    ends = [n["name"] for n in doc["nodes"] if n["kind"] in ("home", "destination")]
    pairs = [(u, v) for i, u in enumerate(ends) for v in ends[i + 1:]]
    random.Random(a.seed).shuffle(pairs)
    pairs = pairs[:a.pairs]
    padded = np.pad(~g.free, 1, constant_values=True)
    clear = (ndimage.distance_transform_edt(~padded)[1:-1, 1:-1] - 0.5) * g.res
    cost = np.where(clear >= a.robot_radius, 1.0, np.inf)
    ratios = []
    field = Field(g)
    by_src = {}
    for u, v in pairs:
        by_src.setdefault(u, []).append(v)
    for u, vs in by_src.items():
        ru, cu = (int(round(t)) for t in g.to_rc(*pos[u]))
        m = MCP_Geometric(cost)
        targets = [tuple(int(round(t)) for t in g.to_rc(*pos[v])) for v in vs]
        cum, _ = m.find_costs([(ru, cu)], targets)
        route = nx.single_source_dijkstra_path_length(G, u, weight="w")
        for v, t in zip(vs, targets):
            geo = cum[t] * g.res
            if math.isfinite(geo):
                pulled = field.pull([tuple(map(float, q)) for q in m.traceback(t)], a.robot_radius)
                geo = min(geo, sum(math.dist(p, q) for p, q in zip(pulled, pulled[1:])) * g.res)
            if math.isfinite(geo) and geo > 0.5:
                ratios.append(route[v] / geo)
                if os.environ.get("LN_VERBOSE"):
                    print(u, v, round(route[v], 2), round(geo, 2), round(route[v] / geo, 3), file=sys.stderr)
    r = np.array(ratios)
    print(json.dumps({"pairs": len(r), "median": round(float(np.median(r)), 3), "p90": round(float(np.percentile(r, 90)), 3),
                      "max": round(float(r.max()), 3)}))


if __name__ == "__main__":
    main()

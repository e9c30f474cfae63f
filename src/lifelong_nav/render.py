"""Draw a topological map to PNG (matplotlib, Agg backend, ROS-free).

* :func:`render_tree` — the map as a tree, like the paper's Fig. 4/5: Home on top, children
  ordered left / forward / right, kinds coloured, branch letters L/F/R on the edges.
* :func:`render_floor_plan` — the map over its world: walls, obstacles, node poses, and edges
  following their via points.

:func:`render_both` writes the two together (render_map); :func:`tree_figure` and :func:`floor_plan_figure` draw
without writing, and :func:`png` turns a figure into content for :func:`lifelong_nav.files.write_atomic`.
"""

import math
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from lifelong_nav.files import write_atomic  # noqa: E402

KIND_COLOURS = {"home": "#f4b400", "waypoint": "#8ab4f8", "destination": "#f28b82"}
KIND_EDGE = {"home": "#8a6500", "waypoint": "#1a5bb8", "destination": "#a50e0e"}
BRANCH_ORDER = ("left", "forward", "right")
BRANCH_LETTER = {"left": "L", "forward": "F", "right": "R"}
# A map's name may hold bytes that are not UTF-8 (they reach Python as surrogates): drawn as boxes, without a warning
# per figure.
warnings.filterwarnings("ignore", message="Glyph .* missing from current font")


def _legend(ax, topo, loc="upper right"):
    from matplotlib.lines import Line2D
    handles = [
        Line2D([], [], marker="o", ls="", markersize=9, markerfacecolor=KIND_COLOURS[k],
               markeredgecolor=KIND_EDGE[k], label="%s (%d)" % (k, sum(1 for n in topo.nodes if n.kind == k)))
        for k in ("home", "waypoint", "destination")
    ]
    ax.legend(handles=handles, loc=loc, fontsize=8, framealpha=0.9)


def _title(topo):
    return "%s: %d nodes + U = %d states, %d destinations, %d waypoints%s" % (
        topo.name, topo.num_nodes, topo.num_states, topo.num_goals, topo.num_waypoints,
        "\n%d edges, %d cycle%s" % (topo.num_edges, topo.num_cycles, "" if topo.num_cycles == 1 else "s")
        if topo.is_graph else "")


def spanning_children(topo):
    """Children of every node in the drawing's tree: a tree map's own (left, forward, right); on a graph map the
    breadth-first tree from Home (each node under its first neighbour one level up, in slot order), the other edges
    being the loops' links."""
    if not topo.is_graph:
        return {n.name: [n.children[b] for b in BRANCH_ORDER if b in n.children] for n in topo.nodes}
    kids = {n.name: [] for n in topo.nodes}
    core = topo.core
    edges = core.edges  # one conversion of the core's list
    for n in topo.nodes:
        if n is topo.home:
            continue
        for e in core.slots(n.index):
            other = edges[e].a if edges[e].b == n.index else edges[e].b
            if topo.nodes[other].depth == n.depth - 1:
                kids[topo.nodes[other].name].append(n.name)
                break
    return kids


def tree_layout(topo, kids=None):
    """x (in leaf slots) and depth of every node; children ordered left, forward, right (a graph map: its
    breadth-first tree, :func:`spanning_children`)."""
    kids_of = kids if kids is not None else spanning_children(topo)
    pos = {}
    slot = 0
    # Post-order walk without recursion (a maze can be thousands of levels deep).
    stack = [(topo.home.name, False)]
    while stack:
        name, done = stack.pop()
        n = topo.by_name[name]
        kids = kids_of[name]
        if not kids:
            pos[name] = (float(slot), n.depth)
            slot += 1
        elif done:
            pos[name] = ((pos[kids[0]][0] + pos[kids[-1]][0]) / 2.0, n.depth)
        else:
            stack.append((name, True))
            stack.extend((k, False) for k in reversed(kids))
    return pos, slot


def render_tree(topo, path, dpi=110):
    """Write the tree drawing of ``topo`` to ``path`` (PNG)."""
    fig, dpi = tree_figure(topo, dpi)
    _save(fig, path, dpi)


def tree_figure(topo, dpi=110):
    """The tree drawing of ``topo``: (figure, dpi), the dpi capped for very large trees. A graph map is drawn as its
    breadth-first tree, with the links that close its loops dashed."""
    kids = spanning_children(topo)
    pos, leaves = tree_layout(topo, kids)
    depth = topo.depth
    big = topo.num_nodes > 40
    # Size the canvas so that node labels never overlap: one leaf slot ~0.55 in, one level ~0.7 in.
    sx = 0.62 if not big else 0.42
    sy = 0.9 if not big else 0.55
    w = max(6.0, leaves * sx + 1.0)
    h = max(4.0, (depth + 1) * sy + 1.2)
    if max(w, h) > 150.0:  # thousands of nodes: cap the canvas (nodes then overlap) and the pixels
        w, h = min(w, 150.0), min(h, 150.0)
        dpi = min(dpi, int(12000 / max(w, h)))
    fig, ax = plt.subplots(figsize=(w, h))
    radius_pt = 15 if not big else 10
    font = 8 if not big else 5.5
    huge = topo.num_nodes > 400  # drop the label boxes, which cost most of the drawing time
    segs = []
    tree_edges = set()
    for parent, children in kids.items():
        for child in children:
            (x0, y0), (x1, y1) = pos[parent], pos[child]
            segs.append([(x0, -y0), (x1, -y1)])
            tree_edges.add(frozenset((parent, child)))
            if topo.is_graph:
                continue
            mx, my = x0 + 0.55 * (x1 - x0), -(y0 + 0.55 * (y1 - y0))
            box = None if huge else dict(boxstyle="round,pad=0.12", fc="white", ec="none", alpha=0.85)
            ax.text(mx, my, BRANCH_LETTER[topo.by_name[child].branch], fontsize=font, ha="center", va="center",
                    color="#333333", zorder=3, bbox=box)
    ax.add_collection(LineCollection(segs, colors="#777777", linewidths=1.0, zorder=1))
    loops = [[(pos[a][0], -pos[a][1]), (pos[b][0], -pos[b][1])] for a, b in topo.edges()
             if frozenset((a, b)) not in tree_edges]
    if loops:
        ax.add_collection(LineCollection(loops, colors="#e37400", linewidths=1.0, linestyles="dashed", zorder=1))
    for kind in ("home", "waypoint", "destination"):
        ns = [n for n in topo.nodes if n.kind == kind]
        ax.scatter([pos[n.name][0] for n in ns], [-pos[n.name][1] for n in ns], s=(2 * radius_pt) ** 2,
                   c=KIND_COLOURS[kind], edgecolors=KIND_EDGE[kind], linewidths=1.2, zorder=2)
    for n in topo.nodes:
        x, y = pos[n.name]
        ax.text(x, -y, n.name, fontsize=font, ha="center", va="center", zorder=4, fontweight="bold")
    ax.set_xlim(-0.8, leaves - 0.2)
    ax.set_ylim(-depth - 0.6, 0.6)
    ax.axis("off")
    ax.set_title(_title(topo) + ", depth %d" % depth + ("; dashed: the links that close them" if loops else ""),
                 fontsize=10)
    _legend(ax, topo)
    fig.tight_layout()
    return fig, dpi


def render_floor_plan(topo, world, path, dpi=110, labels=True, rooms=None):
    """Write the floor plan of ``topo`` over ``world`` (a :class:`lifelong_nav.world.World`) to ``path``.

    ``rooms``: optional (label, x0, y0, x1, y1) rectangles whose labels are written in their corner.
    """
    _save(floor_plan_figure(topo, world, labels, rooms), path, dpi)


def render_both(topo, world, tree_path, plan_path, labels=True, rooms=None, inputs=()):
    """Write the tree and the floor plan together: both PNGs or neither (files.write_atomic; ``inputs`` are the
    files the drawing came from, which neither output may overwrite)."""
    tree, tree_dpi = tree_figure(topo)
    plan = floor_plan_figure(topo, world, labels, rooms)
    try:
        write_atomic([(tree_path, png(tree, tree_dpi)), (plan_path, png(plan))], inputs)
    finally:
        plt.close(tree)
        plt.close(plan)


def floor_plan_figure(topo, world, labels=True, rooms=None):
    """The floor plan of ``topo`` over ``world`` (or None: nodes and edges only) as a figure."""
    x0, y0, x1, y1 = world.bounds() if world is not None and world.boxes() else _node_bounds(topo)
    nx0, ny0, nx1, ny1 = _node_bounds(topo)
    x0, y0, x1, y1 = min(x0, nx0), min(y0, ny0), max(x1, nx1), max(y1, ny1)
    span = max(x1 - x0, y1 - y0, 1.0)
    scale = (11.0 if span < 40 else 16.0) / span
    fig, ax = plt.subplots(figsize=(max(5.0, (x1 - x0) * scale + 1.0), max(4.0, (y1 - y0) * scale + 1.2)))
    import textwrap
    for label, rx0, ry0, rx1, ry1 in rooms or []:
        # Wrap to the room's width: about 11 characters per inch at 6.5 pt.
        chars = max(6, int((rx1 - rx0) * scale * 12))
        text = "\n".join(textwrap.wrap(label, chars, break_long_words=False))
        ax.text(rx0 + 0.15, ry1 - 0.15, text, fontsize=6.5, color="#5f6368", ha="left", va="top", zorder=1,
                style="italic")
    if world is not None:
        ax.add_collection(PolyCollection([b.corners() for b in world.walls], facecolors="#404040",
                                         edgecolors="#404040", linewidths=0.3, zorder=1))
        for b in world.obstacles:
            ax.add_patch(Polygon(b.corners(), closed=True, fc="#d93025", ec="#7a1010", lw=1.0, zorder=5,
                                 hatch="xx"))
            ax.text(b.x, b.y + b.sy / 2.0 + 0.15 * span / 14.0, b.name, color="#a50e0e", fontsize=8,
                    ha="center", va="bottom", zorder=6, fontweight="bold")
        rx, ry, ryaw = world.robot
        L = 0.04 * span
        ax.annotate("", xy=(rx + L * math.cos(ryaw), ry + L * math.sin(ryaw)), xytext=(rx, ry),
                    arrowprops=dict(arrowstyle="-|>", color="#0b8043", lw=1.5), zorder=7)
    big = topo.num_nodes > 40
    ax.add_collection(LineCollection(topo.edge_polylines(), colors="#1a73e8",
                                     linewidths=1.2 if not big else 0.9, alpha=0.8, zorder=2))
    ms = 70 if not big else 28
    for kind in ("waypoint", "destination", "home"):
        ns = [n for n in topo.nodes if n.kind == kind]
        ax.scatter([n.x for n in ns], [n.y for n in ns], s=ms, c=KIND_COLOURS[kind], edgecolors=KIND_EDGE[kind],
                   linewidths=1.0, zorder=3)
    if labels:
        fs = 8 if not big else 6
        off = 0.012 * span
        for n in topo.nodes:
            ax.text(n.x + off, n.y + off, n.name, fontsize=fs, zorder=4, color="#202124",
                    bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.7))
    pad = 0.03 * span
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, color="#e8eaed", lw=0.5, zorder=0)
    ax.set_title(_title(topo), fontsize=10)
    _legend(ax, topo, loc="best")
    fig.tight_layout()
    return fig


def _node_bounds(topo):
    pts = [p for line in topo.edge_polylines() for p in line] + [n.pose for n in topo.nodes]
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    return min(xs), min(ys), max(xs), max(ys)


def png(fig, dpi=110):
    """Content for files.write_atomic: the figure as PNG."""
    return lambda f: fig.savefig(f, dpi=dpi, format="png")


def _save(fig, path, dpi):
    """Save atomically (files.write_atomic) and close the figure."""
    try:
        write_atomic([(path, png(fig, dpi))])
    finally:
        plt.close(fig)

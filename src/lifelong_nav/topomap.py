"""Topological maps of docs/map_format.md in Python (ROS-free): a name-based view of the C++ core's map, the YAML
writer of generated maps, and a geometry check of the branch labels.

Loading and validation are the core's (``lifelong_nav._core.TopoMap``, the one loader the C++ tools use too), so
the renderer, the map generators and the C++ tools accept and refuse the same files with the same message naming
the file and the node. The view adds what Python code wants: nodes by name, parents and children as names, and
poses as (x, y) tuples; distances, paths and edge polylines come from the core as well.

State order is file order; the virtual unknown state ``U`` is appended last.
"""

import math

from lifelong_nav import _core
from lifelong_nav.files import check_input

MapError = _core.MapError  # a ValueError whose message is the core's


class Node(object):
    """One place of the map. ``x``/``y`` in metres in the map frame; ``parent`` and ``branch`` are names."""

    __slots__ = ("name", "kind", "x", "y", "parent", "branch", "via", "index", "children", "depth")

    def __init__(self, name, kind, x, y, parent=None, branch=None, via=None):
        self.name = name
        self.kind = kind
        self.x = float(x)
        self.y = float(y)
        self.parent = parent  # parent name, None for Home
        self.branch = branch  # branch under the parent, None for Home
        self.via = [tuple(p) for p in (via or [])]  # corridor corners from the parent, metres
        self.index = -1  # state index (loaded maps)
        self.children = {}  # branch -> child name (loaded maps)
        self.depth = 0  # edges from Home (loaded maps)

    @property
    def pose(self):
        return (self.x, self.y)

    def __repr__(self):
        return "Node(%s, %s, %.2f, %.2f)" % (self.name, self.kind, self.x, self.y)


class TopoMap(object):
    """A validated topological map by names, over the core's map (``core``): a tree, or a graph map with loops
    (docs/map_format.md, "Graph maps"). Use :func:`load_map` or :func:`from_yaml`."""

    def __init__(self, core):
        self.core = core
        self.name = core.name
        self.frame_id = core.frame_id
        self.world = core.world_path or None  # load_map: joined to the map file's folder; None when none is named
        self.source = core.source
        self.nodes = []  # file order == state order
        for i, cn in enumerate(core.nodes):
            n = Node(cn.name, cn.kind, cn.x, cn.y, core.state_name(cn.parent) if cn.parent >= 0 else None, cn.branch,
                     cn.via)
            n.index, n.depth = i, cn.depth
            n.children = {b: core.state_name(c) for b, c in sorted(cn.children.items(), key=lambda bc: bc[1])}
            self.nodes.append(n)
        self.by_name = {n.name: n for n in self.nodes}
        self.home = self.nodes[core.home]
        self.goals = [self.nodes[g] for g in core.goals]
        self._distances = None

    # -- counts (docs/map_format.md: |S| counts U), the core's --------------------------------------------
    num_nodes = property(lambda self: self.core.num_nodes, doc="real nodes, Home included, U excluded")
    num_states = property(lambda self: self.core.num_states, doc="|S|: nodes + U")
    num_goals = property(lambda self: self.core.num_goals, doc="|G|: destinations")
    num_waypoints = property(lambda self: self.core.num_waypoints)
    depth = property(lambda self: self.core.depth, doc="largest depth of any node (edges from Home)")
    is_graph = property(lambda self: self.core.is_graph, doc="a graph map (it has links), else a tree map")
    num_edges = property(lambda self: len(self.core.edges), doc="undirected edges")
    num_cycles = property(lambda self: self.core.num_cycles, doc="independent cycles, edges - nodes + 1")

    def state_names(self):
        """Names of all states in state order, U last."""
        return _core.state_names(self.core, list(range(self.num_states)))

    def summary(self):
        return {
            "name": self.name,
            "nodes": self.num_nodes,
            "states": self.num_states,
            "goals": self.num_goals,
            "waypoints": self.num_waypoints,
            "depth": self.depth,
            "edges": self.num_edges,
            "cycles": self.num_cycles,
        }

    # -- route queries (the core's ShortestPaths and routePoses) ------------------------------------------------
    def state(self, name):
        """State index of a node name; KeyError naming the map when there is none."""
        s = self.core.find(name)
        if s < 0 or s == self.core.unknown_state:
            raise KeyError("no node named '%s' in %s" % (name, self.source))
        return s

    def _tree(self):
        if self._distances is None:
            self._distances = _core.ShortestPaths(self.core)
        return self._distances

    def distances(self, start):
        """Edges of the shortest route (BFS on a tree, Dijkstra by length on a graph map) from node ``start`` to
        every node, as a dict name -> int."""
        s, tree = self.state(start), self._tree()
        return {n.name: tree.distance(s, n.index) for n in self.nodes}

    def distance(self, a, b):
        return self._tree().distance(self.state(a), self.state(b))

    def path(self, a, b):
        """Node names on the shortest route from ``a`` to ``b`` (both included; the only one on a tree)."""
        return _core.state_names(self.core, self._tree().path(self.state(a), self.state(b)))

    def length(self, a, b):
        """Length of the shortest route from ``a`` to ``b``, metres."""
        return self._tree().length(self.state(a), self.state(b))

    def edge_polyline(self, child):
        """Metric polyline parent -> via points -> child for the edge into ``child``."""
        n = self.by_name[child]
        return _core.route_poses(self.core, [self.state(n.parent), n.index])

    def edges(self):
        """Every edge as a name pair: a tree map's (parent, child) in file order of the child; a graph map's parent
        edges, then its links in file order, as (from, to)."""
        return [(self.nodes[e.a].name, self.nodes[e.b].name) for e in self.core.edges]

    def edge_polylines(self):
        """The metric polyline of every edge, in the order of :meth:`edges`: from -> via points -> to."""
        return [_core.route_poses(self.core, [e.a, e.b]) for e in self.core.edges]


def from_yaml(text, source="<yaml>"):
    """Parse and validate map YAML text (the core's TopoMap.from_yaml); ``source`` names it in errors. A relative
    ``world`` stays as written."""
    return TopoMap(_core.TopoMap.from_yaml(text, source))


def load_map(path):
    """Load and validate a map file (the core's TopoMap.load); raises :class:`MapError` naming the file and the node.
    A bare name ("house") is a map of the package's maps/, as for the C++ tools (package_paths.h)."""
    if isinstance(path, str):
        path = _core.resolve_map_argument(path)
    check_input(path, "map file", MapError)
    return TopoMap(_core.TopoMap.load(path))


def _fmt(v):
    """Short decimal text of a coordinate (millimetre resolution), always with a decimal point."""
    s = ("%.3f" % v).rstrip("0")
    s = s + "0" if s.endswith(".") else s
    return "0.0" if s == "-0.0" else s


def dump_map(name, nodes, world=None, frame_id="map", header=None, comments=None, links=None):
    """YAML text of a map. ``nodes`` are :class:`Node` objects in state order; one flow line per node.

    ``comments`` optionally maps node names to a trailing ``# ...`` comment (e.g. the room). ``links`` (a list of
    (from, to, via) with via a list of (x, y), possibly empty) makes it a graph map (docs/map_format.md, "Graph
    maps"): its nodes then carry no branch.
    """
    comments = comments or {}
    lines = []
    for h in (header or "").strip("\n").splitlines():
        lines.append(("# " + h).rstrip())
    lines.append("name: %s" % name)
    lines.append("frame_id: %s" % frame_id)
    if world:
        lines.append("world: %s" % world)
    lines.append("nodes:")
    for n in nodes:
        fields = ["name: %s" % n.name, "kind: %s" % n.kind, "x: %s" % _fmt(n.x), "y: %s" % _fmt(n.y)]
        if n.parent is not None:
            fields += ["parent: %s" % n.parent] + ([] if links is not None else ["branch: %s" % n.branch])
        if n.via:
            fields.append("via: [%s]" % ", ".join("[%s, %s]" % (_fmt(a), _fmt(b)) for a, b in n.via))
        line = "  - {%s}" % ", ".join(fields)
        if n.name in comments:
            line += "  # " + comments[n.name]
        lines.append(line)
    if links is not None:
        lines.append("links:" if links else "links: []")
        for a, b, via in links:
            fields = ["from: %s" % a, "to: %s" % b]
            if via:
                fields.append("via: [%s]" % ", ".join("[%s, %s]" % (_fmt(x), _fmt(y)) for x, y in via))
            lines.append("  - {%s}" % ", ".join(fields))
    return "\n".join(lines) + "\n"


def branch_mismatches(topo, tolerance_deg=30.0):
    """Edges whose branch label disagrees with the geometry: list of (child, label, angle_deg).

    The heading at a node is the direction of the last segment of the edge entering it (for Home:
    the first segment towards its forward child); each child's direction is the first segment of
    its edge. Left is counter-clockwise (REP 103, y up). Home without a forward child is skipped.
    """
    def direction(a, b):
        return (b[0] - a[0], b[1] - a[1])

    out = []
    for n in topo.nodes:
        if not n.children:
            continue
        if n.parent is not None:
            pts = topo.edge_polyline(n.name)
            heading = direction(pts[-2], pts[-1])
        elif "forward" in n.children:
            pts = topo.edge_polyline(n.children["forward"])
            heading = direction(pts[0], pts[1])
        else:
            continue
        for label, child in n.children.items():
            pts = topo.edge_polyline(child)
            d = direction(pts[0], pts[1])
            ang = math.degrees(math.atan2(heading[0] * d[1] - heading[1] * d[0], heading[0] * d[0] + heading[1] * d[1]))
            if abs(ang) <= tolerance_deg:
                geo = "forward"
            elif tolerance_deg < ang < 180.0 - tolerance_deg:
                geo = "left"
            elif -180.0 + tolerance_deg < ang < -tolerance_deg:
                geo = "right"
            else:
                geo = "backward"
            if geo != label:
                out.append((child, label, round(ang, 1)))
    return out

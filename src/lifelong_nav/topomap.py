"""Topological map of docs/map_format.md, loaded and validated in Python (ROS-free).

The C++ ``TopoMap`` loader is the strict reference; this module mirrors its rules so that the
renderer, the maze tool and the rospy transfer manager refuse the same files with messages that
name the file and the node at fault.

State order is file order; the virtual unknown state ``U`` is appended last.
"""

import math
import os
import re
from collections import deque

import yaml

KINDS = ("home", "waypoint", "destination")
BRANCHES = ("left", "right", "forward")
UNKNOWN = "U"
_NAME_RE = re.compile(r"^[A-Za-z0-9_]+$")
_TOP_KEYS = {"name", "frame_id", "world", "description", "nodes"}  # as the C++ loader
_NODE_KEYS = {"name", "kind", "x", "y", "parent", "branch", "via", "description"}


class MapError(Exception):
    """A map file that is missing, not YAML or violates the map contract."""


class Node(object):
    """One place of the map. ``x``/``y`` in metres in the map frame."""

    __slots__ = ("name", "kind", "x", "y", "parent", "branch", "via", "index", "children", "depth")

    def __init__(self, name, kind, x, y, parent=None, branch=None, via=None):
        self.name = name
        self.kind = kind
        self.x = float(x)
        self.y = float(y)
        self.parent = parent  # parent name, None for Home
        self.branch = branch  # branch under the parent, None for Home
        self.via = [tuple(p) for p in (via or [])]  # corridor corners from the parent, metres
        self.index = -1  # state index
        self.children = {}  # branch -> child name
        self.depth = 0  # edges from Home

    @property
    def pose(self):
        return (self.x, self.y)

    def __repr__(self):
        return "Node(%s, %s, %.2f, %.2f)" % (self.name, self.kind, self.x, self.y)


class TopoMap(object):
    """A validated topological tree. Use :func:`load_map` or :func:`from_yaml`."""

    def __init__(self, name, frame_id, nodes, world=None, source="<map>"):
        self.name = name
        self.frame_id = frame_id
        self.nodes = list(nodes)  # file order == state order
        self.world = world  # absolute world file path or None
        self.source = source
        self.by_name = {n.name: n for n in self.nodes}
        for i, n in enumerate(self.nodes):
            n.index = i
        self.home = next(n for n in self.nodes if n.kind == "home")
        self.goals = [n for n in self.nodes if n.kind == "destination"]

    # -- counts (docs/map_format.md: |S| counts U) --------------------------------------------------------
    @property
    def num_nodes(self):
        return len(self.nodes)

    @property
    def num_states(self):
        return len(self.nodes) + 1

    @property
    def num_goals(self):
        return len(self.goals)

    @property
    def num_waypoints(self):
        return sum(1 for n in self.nodes if n.kind == "waypoint")

    @property
    def depth(self):
        return max(n.depth for n in self.nodes)

    def state_names(self):
        """Names of all states in state order, U last."""
        return [n.name for n in self.nodes] + [UNKNOWN]

    def summary(self):
        return {
            "name": self.name,
            "nodes": self.num_nodes,
            "states": self.num_states,
            "goals": self.num_goals,
            "waypoints": self.num_waypoints,
            "depth": self.depth,
        }

    # -- tree queries --------------------------------------------------------------------------
    def neighbours(self, name):
        n = self.by_name[name]
        out = list(n.children.values())
        if n.parent is not None:
            out.append(n.parent)
        return out

    def distances(self, start):
        """BFS tree distance (edges) from node ``start`` to every node, as a dict name -> int."""
        if start not in self.by_name:
            raise KeyError("no node named '%s' in %s" % (start, self.source))
        dist = {start: 0}
        queue = deque([start])
        while queue:
            cur = queue.popleft()
            for nb in self.neighbours(cur):
                if nb not in dist:
                    dist[nb] = dist[cur] + 1
                    queue.append(nb)
        return dist

    def distance(self, a, b):
        return self.distances(a)[b]

    def path(self, a, b):
        """Node names on the unique tree path from ``a`` to ``b`` (both included)."""
        up_a = self._ancestors(a)
        up_b = self._ancestors(b)
        common = set(up_a) & set(up_b)
        meet = next(n for n in up_a if n in common)
        head = up_a[: up_a.index(meet) + 1]
        tail = up_b[: up_b.index(meet)]
        return head + list(reversed(tail))

    def _ancestors(self, name):
        out = [name]
        while self.by_name[out[-1]].parent is not None:
            out.append(self.by_name[out[-1]].parent)
        return out

    def edge_polyline(self, child):
        """Metric polyline parent -> via points -> child for the edge into ``child``."""
        n = self.by_name[child]
        p = self.by_name[n.parent]
        return [p.pose] + list(n.via) + [n.pose]

    def edges(self):
        """(parent, child) name pairs in file order of the child."""
        return [(n.parent, n.name) for n in self.nodes if n.parent is not None]


def _fail(source, msg):
    raise MapError("%s: %s" % (source, msg))


def _number(source, where, key, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(source, "%s: '%s' must be a number, got %r" % (where, key, value))
    if not math.isfinite(value):
        _fail(source, "%s: '%s' must be finite, got %r" % (where, key, value))
    return float(value)


def from_yaml(text, source="<yaml>", base_dir=None):
    """Parse and validate map YAML text. ``source`` names it in errors; ``base_dir`` resolves ``world``."""
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        _fail(source, "not valid YAML (%s)" % str(exc).replace("\n", " "))
    if doc is None:
        _fail(source, "empty map file")
    if not isinstance(doc, dict):
        _fail(source, "top level must be a mapping with 'nodes', got %s" % type(doc).__name__)
    unknown = sorted(str(k) for k in doc if k not in _TOP_KEYS)
    if unknown:
        _fail(source, "unknown top-level key '%s'" % unknown[0])
    name = doc.get("name", os.path.splitext(os.path.basename(source))[0])
    if not isinstance(name, str) or not name:
        _fail(source, "'name' must be a non-empty string")
    frame_id = doc.get("frame_id", "map")
    if not isinstance(frame_id, str) or not frame_id:
        _fail(source, "'frame_id' must be a non-empty string")
    world = doc.get("world")
    if world is not None:
        if not isinstance(world, str) or not world:
            _fail(source, "'world' must be a file name")
        if not os.path.isabs(world):
            world = os.path.normpath(os.path.join(base_dir or os.getcwd(), world))
    raw = doc.get("nodes")
    if raw is None:
        _fail(source, "missing 'nodes'")
    if not isinstance(raw, list):
        _fail(source, "'nodes' must be a list")
    if not raw:
        _fail(source, "'nodes' is empty")

    nodes = []
    for i, item in enumerate(raw):
        where = "node #%d" % i
        if not isinstance(item, dict):
            _fail(source, "%s: must be a mapping" % where)
        nm = item.get("name")
        if nm is None:
            _fail(source, "%s: missing 'name'" % where)
        if not isinstance(nm, str) or not _NAME_RE.match(nm):
            _fail(source, "%s: bad name %r (must match [A-Za-z0-9_]+)" % (where, nm))
        where = "node '%s'" % nm
        if nm == UNKNOWN:
            _fail(source, "%s: the name 'U' is reserved for the unknown state" % where)
        bad = sorted(str(k) for k in item if k not in _NODE_KEYS)
        if bad:
            _fail(source, "%s: unknown key '%s'" % (where, bad[0]))
        kind = item.get("kind")
        if kind not in KINDS:
            _fail(source, "%s: bad kind %r (must be one of %s)" % (where, kind, ", ".join(KINDS)))
        for key in ("x", "y"):
            if key not in item:
                _fail(source, "%s: missing '%s'" % (where, key))
        x = _number(source, where, "x", item["x"])
        y = _number(source, where, "y", item["y"])
        parent = item.get("parent")
        branch = item.get("branch")
        if kind == "home":
            if parent is not None or branch is not None:
                _fail(source, "%s: the home node must have no parent or branch" % where)
        else:
            if parent is None:
                _fail(source, "%s: missing 'parent'" % where)
            if not isinstance(parent, str):
                _fail(source, "%s: parent must be a node name, got %r" % (where, parent))
            if branch not in BRANCHES:
                _fail(source, "%s: bad branch %r (must be one of %s)" % (where, branch, ", ".join(BRANCHES)))
        via = item.get("via", [])
        if via is None:
            via = []
        if not isinstance(via, list):
            _fail(source, "%s: 'via' must be a list of [x, y] points" % where)
        if via and kind == "home":
            _fail(source, "%s: the home node cannot have 'via' points" % where)
        pts = []
        for j, p in enumerate(via):
            if not isinstance(p, (list, tuple)) or len(p) != 2:
                _fail(source, "%s: via point #%d must be [x, y]" % (where, j))
            pts.append((_number(source, where, "via[%d].x" % j, p[0]), _number(source, where, "via[%d].y" % j, p[1])))
        nodes.append(Node(nm, kind, x, y, parent, branch, pts))

    seen = {}
    for n in nodes:
        if n.name in seen:
            _fail(source, "node '%s': duplicate name" % n.name)
        seen[n.name] = n
    homes = [n for n in nodes if n.kind == "home"]
    if not homes:
        _fail(source, "no home node")
    if len(homes) > 1:
        _fail(source, "node '%s': a second home node (first is '%s')" % (homes[1].name, homes[0].name))
    if not any(n.kind == "destination" for n in nodes):
        _fail(source, "no destination node")
    for n in nodes:
        if n.parent is None:
            continue
        if n.parent not in seen:
            _fail(source, "node '%s': unknown parent '%s'" % (n.name, n.parent))
        if n.parent == n.name:
            _fail(source, "node '%s': is its own parent (cycle)" % n.name)
        p = seen[n.parent]
        if p.kind == "destination":
            _fail(source, "node '%s': parent '%s' is a destination; destinations are leaves" % (n.name, p.name))
        if n.branch in p.children:
            _fail(source, "node '%s': parent '%s' already has child '%s' on branch %s"
                  % (n.name, p.name, p.children[n.branch], n.branch))
        p.children[n.branch] = n.name
    # Every node must be reachable from Home through the children links (breadth first, so that
    # deep maps cost O(N)); a node that is not sits on, or hangs below, a cycle of parents.
    home = homes[0]
    home.depth = 0
    reached = {home.name}
    queue = deque([home])
    while queue:
        cur = queue.popleft()
        for child in cur.children.values():
            c = seen[child]
            if c.name not in reached:
                reached.add(c.name)
                c.depth = cur.depth + 1
                queue.append(c)
    for n in nodes:
        if n.name in reached:
            continue
        chain = [n.name]
        cur = n
        while cur.parent not in chain:
            chain.append(cur.parent)
            cur = seen[cur.parent]
        _fail(source, "node '%s': cycle through parents (%s), not reachable from '%s'"
              % (n.name, " -> ".join(chain + [cur.parent]), home.name))
    return TopoMap(name, frame_id, nodes, world, source)


def load_map(path):
    """Load and validate a map file; raises :class:`MapError` naming the file and the node."""
    try:
        with open(path, "r") as f:
            text = f.read()
    except (IOError, OSError) as exc:
        raise MapError("%s: cannot read map file (%s)" % (path, exc.strerror or exc))
    except UnicodeDecodeError:
        raise MapError("%s: not a text file" % path)
    return from_yaml(text, source=path, base_dir=os.path.dirname(os.path.abspath(path)))


def _fmt(v):
    """Short decimal text of a coordinate (millimetre resolution), always with a decimal point."""
    s = ("%.3f" % v).rstrip("0")
    s = s + "0" if s.endswith(".") else s
    return "0.0" if s == "-0.0" else s


def dump_map(name, nodes, world=None, frame_id="map", header=None, comments=None):
    """YAML text of a map. ``nodes`` are :class:`Node` objects in state order; one flow line per node.

    ``comments`` optionally maps node names to a trailing ``# ...`` comment (e.g. the room).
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
            fields += ["parent: %s" % n.parent, "branch: %s" % n.branch]
        if n.via:
            fields.append("via: [%s]" % ", ".join("[%s, %s]" % (_fmt(a), _fmt(b)) for a, b in n.via))
        line = "  - {%s}" % ", ".join(fields)
        if n.name in comments:
            line += "  # " + comments[n.name]
        lines.append(line)
    return "\n".join(lines) + "\n"


def write_atomic(path, text):
    """Write ``text`` to ``path`` through a temporary file and a rename: never a partial file."""
    write_atomic_many([(path, text)])


def write_atomic_many(files):
    """Write several (path, text) files: all temporaries first, then the renames, so that a
    failure (disk full, permissions) leaves every target untouched."""
    temps = []
    try:
        for path, text in files:
            d = os.path.dirname(os.path.abspath(path))
            tmp = os.path.join(d, ".%s.tmp%d" % (os.path.basename(path), os.getpid()))
            temps.append((tmp, path))
            with open(tmp, "w") as f:
                f.write(text)
        for tmp, path in temps:
            os.replace(tmp, path)
    finally:
        for tmp, _ in temps:
            if os.path.exists(tmp):
                os.unlink(tmp)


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

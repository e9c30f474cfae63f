"""Simulator world files of docs/world_format.md (ROS-free): loaded through the core, written, and the geometry
checks on them.

A world is a spawn pose, walls (oriented boxes given by centre, length along ``yaw``, thickness
across it) and named obstacles (centre, ``size_x``/``size_y`` in the box frame, ``yaw``). Metres,
radians, map frame. Loading and validation are the simulator's own (``lifelong_nav._core.load_world_file``, the
loader tb3_sim_node uses), so a world Python accepts is one the simulator accepts.
"""

import math

from lifelong_nav import _core
from lifelong_nav.files import check_input

WorldError = _core.WorldError  # a ValueError whose message is the core's


class Box(object):
    """An oriented rectangle: centre (x, y), full extents (sx along yaw, sy across), yaw in radians."""

    __slots__ = ("x", "y", "sx", "sy", "yaw", "name")

    def __init__(self, x, y, sx, sy, yaw=0.0, name=None):
        self.x, self.y, self.sx, self.sy = float(x), float(y), float(sx), float(sy)
        self.yaw, self.name = float(yaw), name

    def corners(self):
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        hx, hy = self.sx / 2.0, self.sy / 2.0
        local = ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))
        return [(self.x + c * u - s * v, self.y + s * u + c * v) for u, v in local]

    def to_local(self, p):
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = p[0] - self.x, p[1] - self.y
        return (c * dx + s * dy, -s * dx + c * dy)

    def __repr__(self):
        return "Box(%.3f, %.3f, %.3f x %.3f, yaw %.3f)" % (self.x, self.y, self.sx, self.sy, self.yaw)


class World(object):
    def __init__(self, frame_id="map", robot=(0.0, 0.0, 0.0), walls=(), obstacles=(), source="<world>"):
        self.frame_id = frame_id
        self.robot = tuple(float(v) for v in robot)
        self.walls = list(walls)  # Box
        self.obstacles = list(obstacles)  # Box with name
        self.source = source

    def boxes(self):
        return self.walls + self.obstacles

    def bounds(self):
        pts = [p for b in self.boxes() for p in b.corners()] + [self.robot[:2]]
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        return min(xs), min(ys), max(xs), max(ys)


def _from_spec(spec):
    return World(spec.frame_id, spec.robot, [Box(b.x, b.y, b.size_x, b.size_y, b.yaw) for b in spec.walls],
                 [Box(o.x, o.y, o.size_x, o.size_y, o.yaw, o.name) for o in spec.obstacles], spec.source)


def world_from_yaml(text, source="<world>"):
    """Parse and validate world YAML text (the core's parseWorldYaml); ``source`` names it in errors."""
    return _from_spec(_core.parse_world_yaml(text, source))


def load_world(path):
    """Load and validate a world file as the simulator does; raises :class:`WorldError` naming the file and the key."""
    check_input(path, "world file", WorldError)
    return _from_spec(_core.load_world_file(path))


def _f(v):
    s = ("%.4f" % v).rstrip("0")
    s = s + "0" if s.endswith(".") else s
    return "0.0" if s == "-0.0" else s


def dump_world(world, header=None):
    """YAML text of a world in the docs/world_format.md format (keys exactly frame_id/robot/walls/obstacles)."""
    lines = [("# " + h).rstrip() for h in (header or "").strip("\n").splitlines()]
    lines.append("frame_id: %s" % world.frame_id)
    x, y, yaw = world.robot
    lines.append("robot: {x: %s, y: %s, yaw: %s}" % (_f(x), _f(y), _f(yaw)))
    lines.append("walls:" if world.walls else "walls: []")
    for w in world.walls:
        lines.append("  - {x: %s, y: %s, length: %s, thickness: %s, yaw: %s}"
                     % (_f(w.x), _f(w.y), _f(w.sx), _f(w.sy), _f(w.yaw)))
    lines.append("obstacles:" if world.obstacles else "obstacles: []")
    for o in world.obstacles:
        lines.append("  - {name: %s, x: %s, y: %s, size_x: %s, size_y: %s, yaw: %s}"
                     % (o.name, _f(o.x), _f(o.y), _f(o.sx), _f(o.sy), _f(o.yaw)))
    return "\n".join(lines) + "\n"


# -- geometry ---------------------------------------------------------------------------------------

def _point_segment(p, a, b):
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L2))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def _segments_cross(a, b, c, d):
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    d1, d2, d3, d4 = orient(c, d, a), orient(c, d, b), orient(a, b, c), orient(a, b, d)
    return ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and d1 != 0 and d2 != 0 and d3 != 0 and d4 != 0


def _point_box(p, box):
    u, v = box.to_local(p)
    du = max(abs(u) - box.sx / 2.0, 0.0)
    dv = max(abs(v) - box.sy / 2.0, 0.0)
    return math.hypot(du, dv)


def segment_box_distance(a, b, box):
    """Shortest distance (m) between segment a-b and the box; 0 when they touch or overlap."""
    if _point_box(a, box) == 0.0 or _point_box(b, box) == 0.0:
        return 0.0
    cs = box.corners()
    for i in range(4):
        if _segments_cross(a, b, cs[i], cs[(i + 1) % 4]):
            return 0.0
    # Two disjoint convex shapes: the minimum is reached at a vertex of one of them.
    return min([_point_box(a, box), _point_box(b, box)] + [_point_segment(c, a, b) for c in cs])


def polyline_clearance(points, boxes):
    """Smallest distance from the polyline to any box, with the box that attains it."""
    best, arg = float("inf"), None
    for a, b in zip(points[:-1], points[1:]):
        for box in boxes:
            d = segment_box_distance(a, b, box)
            if d < best:
                best, arg = d, box
    return best, arg


def edge_clearances(topo, world, include_obstacles=True):
    """Per edge (parent, child): the clearance of its polyline (via points included) to the world."""
    boxes = world.walls + (world.obstacles if include_obstacles else [])
    return {(p, c): polyline_clearance(topo.edge_polyline(c), boxes) for p, c in topo.edges()}


def boxes_from_grid(blocked, x0, y0, res, min_thickness=0.0):
    """Merge the blocked cells of a boolean grid into few axis-aligned wall boxes.

    ``blocked[r][c]``: row r=0 is the lowest (smallest y). Cell (r, c) spans
    [x0 + c*res, x0 + (c+1)*res] x [y0 + r*res, y0 + (r+1)*res]. Horizontal runs of each row are
    merged with identical runs of the following rows (greedy rectangles). Thin boxes are widened
    symmetrically to ``min_thickness``. Long side becomes ``length`` with yaw 0 or pi/2.
    """
    rows = len(blocked)
    cols = len(blocked[0]) if rows else 0
    open_runs = {}  # (c0, c1) -> first row
    rects = []
    for r in range(rows + 1):
        runs = set()
        if r < rows:
            line = blocked[r]
            c = 0
            while c < cols:
                if line[c]:
                    s = c
                    while c < cols and line[c]:
                        c += 1
                    runs.add((s, c))
                else:
                    c += 1
        for run in list(open_runs):
            if run not in runs:
                rects.append((run[0], open_runs.pop(run), run[1], r))
        for run in runs:
            if run not in open_runs:
                open_runs[run] = r
    boxes = []
    for c0, r0, c1, r1 in sorted(rects, key=lambda t: (t[1], t[0])):
        w, h = (c1 - c0) * res, (r1 - r0) * res
        cx, cy = x0 + (c0 + c1) * res / 2.0, y0 + (r0 + r1) * res / 2.0
        w, h = max(w, min_thickness), max(h, min_thickness)
        if h > w:
            boxes.append(Box(cx, cy, h, w, math.pi / 2.0))
        else:
            boxes.append(Box(cx, cy, w, h, 0.0))
    return boxes

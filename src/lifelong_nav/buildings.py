"""The hand-designed buildings shipped in maps/: house, house_obstacle, house_loop and hospital.

Each building is drawn as free-space rectangles (room interiors, corridors, door openings) on a
0.1 m raster; walls are the blocked cells that touch free space, merged into few boxes. Room
interiors that should be separated by a wall are kept one raster cell (0.1 m) apart, and a door
is a small rectangle bridging that gap. The topological nodes sit on corridor centre lines and
in rooms, so every edge runs through corridors and doors; test_maps.py checks the clearance.

Regenerate the files with ``scripts/build_maps`` (writes maps/*.yaml atomically).
"""

from lifelong_nav.topomap import Node, dump_map
from lifelong_nav.world import Box, World, boxes_from_grid, dump_world

RES = 0.1  # m, raster cell = wall thickness


class FloorPlan(object):
    def __init__(self):
        self.free = []  # (x0, y0, x1, y1), metres
        self.rooms = []  # (label, x0, y0, x1, y1) for documentation

    def room(self, x0, y0, x1, y1, label=None):
        self.free.append((x0, y0, x1, y1))
        if label:
            self.rooms.append((label, x0, y0, x1, y1))

    def door(self, x0, y0, x1, y1):
        self.free.append((x0, y0, x1, y1))

    def walls(self):
        xs = [v for r in self.free for v in (r[0], r[2])]
        ys = [v for r in self.free for v in (r[1], r[3])]
        ox, oy = min(xs) - 2 * RES, min(ys) - 2 * RES
        cols = int(round((max(xs) - ox) / RES)) + 2
        rows = int(round((max(ys) - oy) / RES)) + 2
        free = [[False] * cols for _ in range(rows)]
        for x0, y0, x1, y1 in self.free:
            c0, c1 = int(round((x0 - ox) / RES)), int(round((x1 - ox) / RES))
            r0, r1 = int(round((y0 - oy) / RES)), int(round((y1 - oy) / RES))
            for r in range(r0, r1):
                for c in range(c0, c1):
                    free[r][c] = True
        blocked = [[False] * cols for _ in range(rows)]
        for r in range(rows):
            for c in range(cols):
                if free[r][c]:
                    continue
                blocked[r][c] = any(0 <= r + dr < rows and 0 <= c + dc < cols and free[r + dr][c + dc]
                                    for dr in (-1, 0, 1) for dc in (-1, 0, 1))
        return boxes_from_grid(blocked, ox, oy, RES)


def _nodes(spec):
    """spec rows: (name, kind, x, y, parent, branch[, via])."""
    out = []
    for row in spec:
        name, kind, x, y, parent, branch = row[:6]
        via = row[6] if len(row) > 6 else None
        out.append(Node(name, kind, x, y, parent, branch, via))
    return out


# --------------------------------------------------------------------------------------------------
# House: a single-storey family house, 14.5 m x 14 m. Entrance hall (Home) at the west end of a
# 1.6 m hall running east; living room and study off the hall, a north corridor to the kitchen and
# dining room, a south corridor to the bathroom and two bedrooms, the utility room at the hall's
# east end. A back passage (boot room) south of the hall links two doors of the hall; the house map
# does not use it, the house_obstacle map detours through it when the hall is blocked.
# --------------------------------------------------------------------------------------------------

HOUSE_ROOMS = {
    "Home": "entrance hall (front door)",
    "V1": "hall, at the living-room and study doors",
    "V2": "hall crossing with the north and south corridors",
    "V3": "north corridor, kitchen and dining doors",
    "V4": "south corridor, bathroom door",
    "V5": "south corridor end, bedroom doors",
    "D1": "living room",
    "D2": "study",
    "D3": "utility room / back door",
    "D4": "kitchen",
    "D5": "dining room",
    "D6": "bathroom",
    "D7": "bedroom 2",
    "D8": "master bedroom",
    "X1": "hall, at the boot-room door (detour)",
    "X2": "boot room, south end (detour)",
    "X3": "boot room, east end (detour)",
    "X4": "hall, east boot-room door (detour)",
}


def house_plan():
    fp = FloorPlan()
    fp.room(-1.5, -0.8, 11.0, 0.8, "hall")
    fp.room(-1.5, 0.9, 4.4, 6.0, "living room")
    fp.door(2.5, 0.8, 3.5, 0.9)
    fp.room(4.5, 0.9, 7.2, 6.0, "dining room")
    fp.door(7.2, 3.0, 7.3, 4.0)
    fp.room(7.3, 0.8, 8.7, 4.6, "north corridor")
    fp.room(8.8, 0.9, 13.0, 6.0, "kitchen")
    fp.door(8.7, 3.0, 8.8, 4.0)
    fp.room(11.1, -2.4, 13.0, 0.8, "utility")
    fp.door(11.0, -0.5, 11.1, 0.5)
    fp.room(-1.5, -3.6, 3.9, -0.9, "study")
    fp.door(2.5, -0.9, 3.5, -0.8)
    # boot room: a U-shaped back passage between two hall doors around a linen cupboard
    fp.room(4.0, -3.2, 5.0, -0.8, "boot room")
    fp.room(4.0, -3.2, 7.1, -2.0)
    fp.room(6.1, -3.2, 7.1, -0.8)
    fp.room(7.3, -6.2, 8.7, -0.8, "south corridor")
    fp.room(8.8, -4.2, 13.0, -2.5, "bathroom")
    fp.door(8.7, -3.8, 8.8, -2.8)
    fp.room(8.8, -8.0, 13.0, -4.3, "master bedroom")
    fp.door(8.7, -5.9, 8.8, -4.9)
    fp.room(7.3, -8.0, 8.7, -6.3, "en-suite")
    fp.door(8.7, -7.7, 8.8, -6.7)
    fp.room(8.8, -2.4, 11.0, -0.9, "WC")
    fp.door(8.7, -2.1, 8.8, -1.3)
    fp.room(7.3, 4.7, 8.7, 6.0, "pantry")
    fp.door(8.7, 4.9, 8.8, 5.8)
    fp.room(4.0, -8.0, 7.2, -3.3, "bedroom 2")
    fp.door(7.2, -5.9, 7.3, -4.9)
    return fp


HOUSE_NODES = [
    ("Home", "home", 0.0, 0.0, None, None),
    ("V1", "waypoint", 3.0, 0.0, "Home", "forward"),
    ("D1", "destination", 3.0, 3.4, "V1", "left"),
    ("D2", "destination", 3.0, -2.3, "V1", "right"),
    ("V2", "waypoint", 8.0, 0.0, "V1", "forward"),
    ("V3", "waypoint", 8.0, 3.5, "V2", "left"),
    ("V4", "waypoint", 8.0, -3.3, "V2", "right"),
    ("D3", "destination", 12.0, 0.0, "V2", "forward"),
    ("D4", "destination", 10.9, 3.5, "V3", "right"),
    ("D5", "destination", 5.85, 3.5, "V3", "left"),
    ("D6", "destination", 10.9, -3.3, "V4", "left"),
    ("V5", "waypoint", 8.0, -5.4, "V4", "forward"),
    ("D7", "destination", 5.6, -5.4, "V5", "right"),
    ("D8", "destination", 10.9, -5.4, "V5", "left"),
]

# The hall between V1 and V2 is blocked by a cuboid at x = 5.5: V1 now leads forward to X1 at
# the boot-room door, the detour runs X1 -> X2 -> X3 -> X4 through the boot room and rejoins the
# hall at X4, whose right branch is V2. The 14 house names are kept: beta0 = 15/19.
HOUSE_OBSTACLE_DETOUR = [
    ("X1", "waypoint", 4.5, 0.0, "V1", "forward"),
    ("X2", "waypoint", 4.5, -2.6, "X1", "right"),
    ("X3", "waypoint", 6.6, -2.6, "X2", "left"),
    ("X4", "waypoint", 6.6, 0.0, "X3", "left"),
]
HOUSE_CUBOID = Box(5.5, 0.0, 0.6, 1.5, 0.0, "cuboid")

HOUSE_HEADER = """\
House: a single-storey family house (14.5 m x 14 m). Home is the entrance hall at the west end
of a 1.6 m hall; off the hall: living room (D1), study (D2), utility room / back door (D3).
North corridor (V3): kitchen (D4), dining room (D5). South corridor (V4, V5): bathroom (D6),
bedroom 2 (D7), master bedroom (D8). 14 nodes + U = 15 states, 8 destinations, 5 waypoints.
Generated by scripts/build_maps (src/lifelong_nav/buildings.py); walls in house_world.yaml."""

HOUSE_OBSTACLE_HEADER = """\
House with the hall blocked: the same house as house.yaml, with a cuboid (stack of boxes) in
the hall between V1 and V2. The 14 house nodes keep their names; V1 now leads forward to the
boot-room door X1 and the robot detours X1 -> X2 -> X3 -> X4 through the boot room back into
the hall, where V2 is X4's right branch. 18 nodes + U = 19 states, 8 destinations, 9 waypoints;
beta0 = 15/19 = 0.789. Generated by scripts/build_maps; walls in house_obstacle_world.yaml."""


# The house with its loop: the boot room's second door makes the hall and the back passage a ring. X1 and X4 are
# the hall at the two boot-room doors; the short side of the loop is the hall X1 - X4 (2.1 m), the long side the
# boot room X1 - X2 - X3 - X4 (7.3 m). A graph map (docs/map_format.md, "Graph maps"): the 14 house names are kept.
HOUSE_LOOP_LINKS = [
    ("Home", "V1"), ("V1", "D1"), ("V1", "D2"), ("V1", "X1"), ("X1", "X4"), ("X4", "V2"),
    ("X1", "X2"), ("X2", "X3"), ("X3", "X4"),
    ("V2", "V3"), ("V2", "V4"), ("V2", "D3"), ("V3", "D4"), ("V3", "D5"), ("V4", "D6"), ("V4", "V5"),
    ("V5", "D7"), ("V5", "D8"),
]

HOUSE_LOOP_HEADER = """\
House with a loop: the same house and world as house.yaml, with the boot room (the back passage
between two hall doors) as the long side of a ring whose short side is the hall between its doors
X1 and X4. A graph map (docs/map_format.md, "Graph maps"): 18 nodes + U = 19 states, 8
destinations, 9 waypoints, 18 edges, 1 cycle. Generated by scripts/build_maps
(src/lifelong_nav/buildings.py); walls in house_loop_world.yaml."""


def house_loop():
    """(nodes, links, world, floor plan) of the house with the boot-room loop."""
    fp = house_plan()
    rows = [r[:4] + (None, None) for r in HOUSE_NODES]
    i = [r[0] for r in rows].index("V2")
    rows = rows[:i] + [r[:4] + (None, None) for r in HOUSE_OBSTACLE_DETOUR] + rows[i:]
    nodes = _nodes(rows)
    world = World("map", (0.0, 0.0, 0.0), fp.walls(), [])
    return nodes, [(a, b, []) for a, b in HOUSE_LOOP_LINKS], world, fp


def house():
    fp = house_plan()
    nodes = _nodes(HOUSE_NODES)
    world = World("map", (0.0, 0.0, 0.0), fp.walls(), [])
    return nodes, world, fp


def house_obstacle():
    fp = house_plan()
    rows = list(HOUSE_NODES)
    i = [r[0] for r in rows].index("V2")
    rows[i] = ("V2", "waypoint", 8.0, 0.0, "X4", "right")
    rows = rows[:i] + HOUSE_OBSTACLE_DETOUR + rows[i:]
    nodes = _nodes(rows)
    world = World("map", (0.0, 0.0, 0.0), fp.walls(), [HOUSE_CUBOID])
    return nodes, world, fp


def building_files(name):
    """(map_yaml_text, world_yaml_text) of a shipped building."""
    links = None
    if name == "house_loop":
        nodes, links, world, _ = house_loop()
        header = HOUSE_LOOP_HEADER
    elif name == "house":
        nodes, world, _ = house()
        header = HOUSE_HEADER
    elif name == "house_obstacle":
        nodes, world, _ = house_obstacle()
        header = HOUSE_OBSTACLE_HEADER
    elif name == "hospital":
        nodes, world, _ = hospital()
        header = HOSPITAL_HEADER
    else:
        raise ValueError("unknown building '%s'" % name)
    wname = "%s_world.yaml" % name
    whead = "World of %s.yaml (docs/world_format.md): walls are 0.1 m boxes around the rooms and corridors." % name
    return (dump_map(name, nodes, wname, header=header, comments=room_names(name), links=links),
            dump_world(world, header=whead))


# --------------------------------------------------------------------------------------------------
# Hospital: a single-storey general hospital, 82 m x 32 m. Home is the main entrance lobby at the
# west end of a 2.4 m main corridor running east; five corridor crossings (V1..V5) each lead to a
# department wing north (left) and south (right); the corridor ends at V6 between the cafeteria
# and the kitchen. Wing corridors are 2 m wide with rooms either side behind 1 m doors; rooms
# that the robot does not serve (offices, stores, WCs) are drawn too but carry no node.
# --------------------------------------------------------------------------------------------------

HOSPITAL_JUNCTIONS = (8.0, 21.0, 34.0, 47.0, 60.0)  # x of V1..V5 on the main corridor (y = 0)
HOSPITAL_END = 70.0  # x of V6
# One wing per (junction, side): department, rooms at the first wing waypoint and at the second
# (None: a one-waypoint wing). A room entry is (branch side, label, mapped); branch side is the
# robot's left/right when driving into the wing. Unmapped rooms get walls and doors but no node.
HOSPITAL_WINGS = [
    (0, "north", "outpatients", [("left", "outpatient clinic", True), ("right", "consulting rooms", False)],
     [("left", "physiotherapy", True), ("right", "dialysis unit", True)]),
    (0, "south", "pharmacy and admissions", [("left", "pharmacy", True), ("right", "admissions office", True)], None),
    (1, "north", "imaging", [("right", "X-ray", True), ("left", "imaging reception", False)],
     [("left", "MRI", True), ("right", "CT scanner", True)]),
    (1, "south", "emergency department", [("right", "triage", True), ("left", "ambulance bay office", False)],
     [("left", "resuscitation", True), ("right", "majors", True)]),
    (2, "north", "theatres", [("left", "sterile services", True), ("right", "theatre changing rooms", False)],
     [("left", "theatre 1", True), ("right", "theatre 2", True)]),
    (2, "south", "lifts", [("left", "lift 1", True), ("right", "lift 2", True)], None),
    (3, "north", "critical care", [("right", "recovery", True), ("left", "relatives room", False)],
     [("left", "intensive care unit", True), ("right", "high dependency unit", True)]),
    (3, "south", "laboratories", [("left", "pathology lab", True), ("right", "blood bank", True)], None),
    (4, "north", "wards", [("left", "linen store", False), ("right", "staff room", False)],
     [("left", "ward A", True), ("right", "ward B", True)]),
    (4, "south", "women and children", [("left", "maternity", True), ("right", "WC", False)],
     [("left", "paediatrics", True), ("right", "neonatal unit", True)]),
]
HOSPITAL_END_ROOMS = ("cafeteria", "kitchen")  # V6 left (north) and right (south)

HOSPITAL_HEADER = """\
Hospital: a single-storey general hospital (82 m x 32 m). Home is the main entrance lobby at the
west end of a 2.4 m main corridor; corridor crossings V1..V5 lead to department wings north (left)
and south (right): outpatients / pharmacy + admissions, imaging / emergency, theatres / lifts,
critical care / laboratories, wards / women + children; the corridor ends at V6 between the
cafeteria and the kitchen. Rooms behind 1 m doors off 2 m wing corridors. 52 nodes + U = 53
states, 28 destinations, 23 waypoints. Generated by scripts/build_maps (src/lifelong_nav/
buildings.py); walls in hospital_world.yaml. The comment on each node names its place."""

HOSPITAL_ROOMS = {}  # filled by hospital(): node name -> place


def hospital():
    fp = FloorPlan()
    fp.room(-5.0, -3.0, 1.4, 3.0, "entrance")
    fp.room(-5.0, -1.2, 72.0, 1.2)
    rows = [("Home", "home", 0.0, 0.0, None, None)]
    rooms = {"Home": "main entrance lobby"}
    wp = iter(range(1, 100))
    dn = iter(range(1, 100))
    main = []
    prev = "Home"
    for x in HOSPITAL_JUNCTIONS + (HOSPITAL_END,):
        name = "V%d" % next(wp)
        rows.append((name, "waypoint", x, 0.0, prev, "forward"))
        rooms[name] = "main corridor crossing" if x != HOSPITAL_END else "main corridor, east end"
        main.append(name)
        prev = name
    for j, side, dept, first, second in HOSPITAL_WINGS:
        X = HOSPITAL_JUNCTIONS[j]
        sgn = 1.0 if side == "north" else -1.0
        # Driving north, left is west (-x); driving south, left is east (+x).
        side_x = {"left": -sgn, "right": sgn}
        corridor_end = 16.0 if second else 9.0
        _rect(fp, X - 1.0, sgn * 1.2, X + 1.0, sgn * corridor_end)
        levels = [(5.5, 1.3, 9.0 if second else corridor_end, first)]
        if second:
            levels.append((12.5, 9.1, 16.0, second))
        parent, branch = main[j], ("left" if side == "north" else "right")
        for k, (yc, y0, y1, rlist) in enumerate(levels):
            wname = "V%d" % next(wp)
            rows.append((wname, "waypoint", X, sgn * yc, parent, branch))
            rooms[wname] = "%s corridor" % dept if any(r[2] for r in rlist) else "%s corridor, fire doors" % dept
            for rside, label, mapped in rlist:
                sx = side_x[rside]
                _rect(fp, X + sx * 1.1, sgn * y0, X + sx * 6.4, sgn * y1, label)
                _rect(fp, X + sx * 1.0, sgn * (yc - 0.5), X + sx * 1.1, sgn * (yc + 0.5))  # door
                if mapped:
                    dname = "D%d" % next(dn)
                    rows.append((dname, "destination", X + sx * 3.75, sgn * yc, wname, rside))
                    rooms[dname] = label
            parent, branch = wname, "forward"
    for rside, label, sgn in (("left", HOSPITAL_END_ROOMS[0], 1.0), ("right", HOSPITAL_END_ROOMS[1], -1.0)):
        _rect(fp, 66.5, sgn * 1.3, 76.0, sgn * 10.0, label)
        _rect(fp, HOSPITAL_END - 0.5, sgn * 1.2, HOSPITAL_END + 0.5, sgn * 1.3)
        dname = "D%d" % next(dn)
        rows.append((dname, "destination", HOSPITAL_END, sgn * 5.0, main[-1], rside))
        rooms[dname] = label
    HOSPITAL_ROOMS.clear()
    HOSPITAL_ROOMS.update(rooms)
    nodes = _nodes(rows)
    world = World("map", (0.0, 0.0, 0.0), fp.walls(), [])
    return nodes, world, fp


def _rect(fp, xa, ya, xb, yb, label=None):
    """A free rectangle given by any two opposite corners."""
    fp.room(min(xa, xb), min(ya, yb), max(xa, xb), max(ya, yb), label)


BUILDINGS = ("house", "house_obstacle", "house_loop", "hospital")


def room_names(name):
    """Node name -> place, for the comments in the YAML and the docs."""
    if name == "hospital":
        hospital()
        return dict(HOSPITAL_ROOMS)
    return dict(HOUSE_ROOMS)

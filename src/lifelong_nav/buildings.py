"""The hand-designed buildings shipped in maps/: house, house_obstacle and hospital.

Each building is drawn as free-space rectangles (room interiors, corridors, door openings) on a
0.1 m raster; walls are the blocked cells that touch free space, merged into few boxes. Room
interiors that should be separated by a wall are kept one raster cell (0.1 m) apart, and a door
is a small rectangle bridging that gap. The topological nodes sit on corridor centre lines and
in rooms, so every edge runs through corridors and doors; test_maps.py checks the clearance.

Regenerate the files with ``scripts/build_maps`` (writes maps/*.yaml atomically).
"""

import math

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
    if name == "house":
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
    whead = "World of %s.yaml (SPEC section 8): walls are 0.1 m boxes around the rooms and corridors." % name
    return dump_map(name, nodes, wname, header=header), dump_world(world, header=whead)


def hospital():
    raise NotImplementedError("hospital not designed yet")


HOSPITAL_HEADER = ""
BUILDINGS = ("house", "house_obstacle", "hospital")
_ = math

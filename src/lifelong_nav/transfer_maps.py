"""Changed hospitals for the transfer experiments, derived from the shipped hospital
(src/lifelong_nav/buildings.py): the same floor plan with an obstacle, a detour, a new wing, a
closed wing or a new room, so that every map keeps drivable corridors in its world file.

* ``hospital_blocked``: a trolley park blocks the main corridor between V3 and V4. The robot now
  reaches the east half of the hospital through the lifts corridor (V16), a service corridor along
  the back of the lifts and laboratories (new waypoints Y1, Y2) and up the laboratories corridor
  (V19) to V4. Entering V19 and V4 from the south turns their branch labels: at V19 the pathology
  lab (D20) is now on the right and the blood bank (D21) on the left, at V4 critical care (V17) is
  forward and V5 is on the right. 54 nodes + U = 55 states, beta0 = 53/55.
* ``hospital_wing``: a new rehabilitation wing east of the cafeteria: the main corridor goes on
  from V6 to V24 and V25 with four new destinations D29..D32. 58 nodes + U = 59 states,
  32 destinations, beta0 = 53/59.
* ``lifelong/hospital_1..5``: five successive changes of one hospital: 1 blocked corridor,
  2 + the new wing, 3 + the imaging wing's second level closed for renovation (V11, D7, D8 gone),
  4 + the corridor reopened (the detour nodes gone, V4 back under V3), 5 + a vaccination clinic
  (D33) at the end of the pharmacy corridor.

Regenerate with ``scripts/build_transfer_maps`` (writes atomically; a second run changes nothing).
"""

import copy

from lifelong_nav import buildings
from lifelong_nav.topomap import Node, dump_map
from lifelong_nav.world import Box, World, dump_world

TROLLEYS = Box(40.5, 0.0, 0.6, 2.3, 0.0, "trolley_park")          # main corridor, between V3 and V4
IMAGING_FIRE_DOOR = Box(21.0, 9.05, 2.0, 0.3, 0.0, "imaging_closed")  # imaging corridor, below V11

ROOMS = {
    "Y1": "lifts corridor, service door (detour)",
    "Y2": "service corridor, behind the laboratories (detour)",
    "V24": "rehabilitation wing corridor",
    "V25": "rehabilitation wing corridor, east end",
    "D29": "rehabilitation gym",
    "D30": "day surgery",
    "D31": "oncology day unit",
    "D32": "hydrotherapy pool",
    "D33": "vaccination clinic",
}


def _plan_blocked(fp):
    # Service corridor y in [-11.0, -9.1] from the lifts corridor (x 33..35) to the laboratories corridor
    # (x 46..48); both wing corridors end at y = -9.0, so a 0.1 m strip joins them (the rooms beside them end at
    # -9.0 too and keep their wall).
    fp.room(33.0, -11.0, 48.0, -9.1, "service corridor")
    fp.door(33.0, -9.1, 35.0, -9.0)
    fp.door(46.0, -9.1, 48.0, -9.0)


def _plan_wing(fp):
    fp.room(72.0, -1.2, 90.0, 1.2, "rehabilitation wing corridor")
    for sgn, first, second in ((1.0, "rehabilitation gym", "oncology day unit"),
                               (-1.0, "day surgery", "hydrotherapy pool")):
        buildings._rect(fp, 76.1, sgn * 1.3, 83.4, sgn * 9.0, first)
        buildings._rect(fp, 79.5, sgn * 1.2, 80.5, sgn * 1.3)
        buildings._rect(fp, 83.5, sgn * 1.3, 90.0, sgn * 9.0, second)
        buildings._rect(fp, 86.5, sgn * 1.2, 87.5, sgn * 1.3)


def _plan_vaccination(fp):
    fp.room(5.0, -14.0, 11.0, -9.1, "vaccination clinic")
    fp.door(7.5, -9.1, 8.5, -9.0)


def _find(nodes, name):
    for n in nodes:
        if n.name == name:
            return n
    raise KeyError(name)


def _block(nodes):
    """Main corridor blocked between V3 and V4: detour V16 -> Y1 -> Y2 -> V19 -> V4."""
    nodes.append(Node("Y1", "waypoint", 34.0, -10.0, "V16", "forward"))
    nodes.append(Node("Y2", "waypoint", 47.0, -10.0, "Y1", "left"))
    v19 = _find(nodes, "V19")
    v19.parent, v19.branch = "Y2", "left"
    v4 = _find(nodes, "V4")
    v4.parent, v4.branch = "V19", "forward"
    _find(nodes, "D20").branch = "right"
    _find(nodes, "D21").branch = "left"
    _find(nodes, "V17").branch = "forward"
    _find(nodes, "V5").branch = "right"


def _unblock(nodes):
    """Undo _block: the detour nodes go, every label returns to the original hospital's."""
    original = {n.name: n for n in buildings.hospital()[0]}
    nodes[:] = [n for n in nodes if n.name not in ("Y1", "Y2")]
    for name in ("V19", "V4", "D20", "D21", "V17", "V5"):
        n, o = _find(nodes, name), original[name]
        n.parent, n.branch = o.parent, o.branch


def _wing(nodes):
    nodes.append(Node("V24", "waypoint", 80.0, 0.0, "V6", "forward"))
    nodes.append(Node("D29", "destination", 80.0, 5.5, "V24", "left"))
    nodes.append(Node("D30", "destination", 80.0, -5.5, "V24", "right"))
    nodes.append(Node("V25", "waypoint", 87.0, 0.0, "V24", "forward"))
    nodes.append(Node("D31", "destination", 87.0, 5.5, "V25", "left"))
    nodes.append(Node("D32", "destination", 87.0, -5.5, "V25", "right"))


def _close_imaging(nodes):
    nodes[:] = [n for n in nodes if n.name not in ("V11", "D7", "D8")]


def _vaccination(nodes):
    nodes.append(Node("D33", "destination", 8.0, -11.5, "V9", "forward"))


# name -> (description, [node edits], [floor-plan edits], [obstacles])
CHANGES = {
    "blocked": ("main corridor blocked between V3 and V4, detour through the lifts and laboratories",
                _block, _plan_blocked, [TROLLEYS]),
    "wing": ("new rehabilitation wing (V24, V25, D29..D32) beyond V6", _wing, _plan_wing, []),
    "imaging_closed": ("imaging wing second level closed (V11, D7 MRI, D8 CT gone)", _close_imaging, None,
                       [IMAGING_FIRE_DOOR]),
    "reopened": ("main corridor reopened (Y1, Y2 gone, V4 back under V3)", _unblock, None, []),
    "vaccination": ("new vaccination clinic D33 at the end of the pharmacy corridor", _vaccination,
                    _plan_vaccination, []),
}

# file stem -> the changes applied to the shipped hospital, in order
MAPS = {
    "hospital_blocked": ["blocked"],
    "hospital_wing": ["wing"],
    "lifelong/hospital_1_blocked": ["blocked"],
    "lifelong/hospital_2_wing": ["blocked", "wing"],
    "lifelong/hospital_3_imaging_closed": ["blocked", "wing", "imaging_closed"],
    "lifelong/hospital_4_reopened": ["blocked", "wing", "imaging_closed", "reopened"],
    "lifelong/hospital_5_vaccination": ["blocked", "wing", "imaging_closed", "reopened", "vaccination"],
}
LIFELONG = ["lifelong/hospital_%s" % s for s in ("1_blocked", "2_wing", "3_imaging_closed", "4_reopened",
                                                 "5_vaccination")]


def changed_hospital(changes):
    """(nodes, world) of the shipped hospital after `changes` (names in CHANGES), in order."""
    nodes, _, fp = buildings.hospital()
    nodes = copy.deepcopy(nodes)
    obstacles = {}
    for c in changes:
        _, edit_nodes, edit_plan, obs = CHANGES[c]
        edit_nodes(nodes)
        if edit_plan:
            edit_plan(fp)
        for o in obs:
            obstacles[o.name] = o
        if c == "reopened":
            obstacles.pop(TROLLEYS.name, None)
    world = World("map", (0.0, 0.0, 0.0), fp.walls(), list(obstacles.values()))
    return nodes, world


def map_files(stem):
    """(map_yaml_text, world_file_name, world_yaml_text) of one changed hospital."""
    changes = MAPS[stem]
    nodes, world = changed_hospital(changes)
    name = stem.split("/")[-1]
    wname = "%s_world.yaml" % name
    n_goals = sum(1 for n in nodes if n.kind == "destination")
    header = ["%s: the shipped hospital (maps/hospital.yaml) after %s:" % (name, " + ".join(changes))]
    header += ["- " + CHANGES[c][0] for c in changes]
    header += ["%d nodes + U = %d states, %d destinations. Generated by scripts/build_transfer_maps "
               "(src/lifelong_nav/transfer_maps.py); walls in %s." % (len(nodes), len(nodes) + 1, n_goals, wname)]
    comments = buildings.room_names("hospital")
    comments.update(ROOMS)
    text = dump_map(name, nodes, wname, header="\n".join(header), comments=comments)
    whead = "World of %s.yaml (docs/world_format.md), derived from hospital_world.yaml." % name
    return text, wname, dump_world(world, header=whead)

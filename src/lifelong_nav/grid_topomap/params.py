"""grid_to_topomap's tuned defaults and the map format's limits; the numbers and why are in docs/grid_topomap.md."""

import re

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

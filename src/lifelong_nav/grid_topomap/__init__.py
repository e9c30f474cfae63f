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
   whose straight line has the clearance and is much shorter than the graph route between them; before them the
   graph is tightened: junctions move toward the geometric median of their edges' first corners and corners toward
   their neighbours' line or along their segments, only where that shortens and keeps the clearance.
7. Places are joined by the cheapest path in the free space to the nearest edge (split there) or node, straightened
   the same way. Without places, Home is the free point nearest the map origin in the largest free part and
   destinations are dead ends / room centres picked by seeded farthest-point sampling.
8. The world: boxes covering every occupied cell, merged greedily into large axis-aligned rectangles that may also
   cover unknown space and free space far from the kept part (never space the robot uses); the spawn at Home.

Coordinates: pixel (row i, column j) has its centre at map point origin + R(yaw) * ((j + 0.5) res, (H - i - 0.5) res),
row 0 being the top row of the image (map_server's convention).

One job a module (step numbers as in the pipeline above):
  params     the tuned defaults and the map format's limits
  grid       reading: the map_server grid as a Grid (step 1) and the places file; GridError
  field      the clearance field F, straight-segment checks and the straightening (steps 2, 6)
  skeleton   the skeleton of the kept free space as a graph (step 3)
  cleanup    pruning, contraction and loops (step 4), doorways (step 5)
  extractor  Extractor: the pipeline from a Grid to a TopoResult (steps 2-7), shortcuts, the degree limit
  tighten    the tightening of the straightened graph before the shortcuts (step 6)
  places     the places snapped into Home's part and joined to the graph (step 7)
  result     destinations, node order and names, links, spawn: the TopoResult (step 7)
  walls      the world's boxes (step 8)
  output     the map and world YAML texts, the picture and the JSON summary
This package keeps the names the tool (scripts/grid_to_topomap), the ROS glue (grid_topomap_ros.py) and the
benches (bench/grid_route_ratio.py) import from lifelong_nav.grid_topomap.
"""

from lifelong_nav.grid_topomap.cleanup import cleanup, split_doorways
from lifelong_nav.grid_topomap.extractor import Extractor
from lifelong_nav.grid_topomap.field import Field
from lifelong_nav.grid_topomap.grid import Grid, GridError, grid_from_values, load_grid, load_places
from lifelong_nav.grid_topomap.output import map_text, picture, summary_json, world_text
from lifelong_nav.grid_topomap.params import (HOLE, LOOP_KEEP, MARGIN, MAX_DEGREE, MERGE, MIN_PLACE_GAP, NAME_RE,
                                              PLACE_SHORTCUT, ROBOT_RADIUS, SAMPLE, SHORTCUT, SPECK, SPUR, TIP)
from lifelong_nav.grid_topomap.places import Place
from lifelong_nav.grid_topomap.result import TopoResult
from lifelong_nav.grid_topomap.skeleton import skeleton_graph
from lifelong_nav.grid_topomap.walls import wall_boxes

__all__ = [
    "GridError", "Grid", "grid_from_values", "load_grid", "load_places",
    "Field", "skeleton_graph", "cleanup", "split_doorways",
    "Place", "TopoResult", "Extractor", "wall_boxes",
    "map_text", "world_text", "picture", "summary_json",
    "NAME_RE", "MIN_PLACE_GAP", "MAX_DEGREE", "ROBOT_RADIUS", "MARGIN", "SPUR", "TIP", "MERGE", "LOOP_KEEP", "HOLE",
    "SPECK", "SHORTCUT", "PLACE_SHORTCUT", "SAMPLE",
]

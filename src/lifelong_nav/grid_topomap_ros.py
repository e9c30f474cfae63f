"""ROS glue of grid_to_topomap (docs/grid_topomap.md): one nav_msgs/OccupancyGrid from a topic as a Grid.

The cells are classified as map_saver writes them (its default thresholds): 0 <= value <= 25 free, value >= 65
occupied, anything else (-1, or between) unknown; data row 0 is the lowest row of the map (y = origin y), so the
rows are flipped into the image order grid_topomap.Grid uses.
"""
import math

import numpy as np

from lifelong_nav.grid_topomap import Grid, GridError
from lifelong_nav.stack_client_ros import yaw_of

FREE_MAX = 25  # map_saver's threshold_free
OCCUPIED_MIN = 65  # map_saver's threshold_occupied


def grid_from_message(msg, source):
    info = msg.info
    w, h, res = int(info.width), int(info.height), float(info.resolution)
    if w < 2 or h < 2:
        raise GridError("%s: the occupancy grid is %d x %d cells, too small for a map" % (source, w, h))
    if not (math.isfinite(res) and res > 0):
        raise GridError("%s: resolution must be a finite number > 0, got %r" % (source, res))
    if len(msg.data) != w * h:
        raise GridError("%s: %d cells of data for a %d x %d grid" % (source, len(msg.data), w, h))
    v = np.asarray(msg.data, dtype=np.int16).reshape(h, w)[::-1]
    origin = (float(info.origin.position.x), float(info.origin.position.y), yaw_of(info.origin.orientation))
    if not all(math.isfinite(o) for o in origin):
        raise GridError("%s: the grid's origin is not finite" % source)
    free = (v >= 0) & (v <= FREE_MAX)
    occ = v >= OCCUPIED_MIN
    g = Grid(free, occ, res, origin, source)
    if not free.any():
        raise GridError("%s: no free space (no cell with a value in [0, %d])" % (source, FREE_MAX))
    return g


def grid_from_topic(topic, timeout=10.0):
    """Wait for one OccupancyGrid on ``topic`` (as map_saver does) and return it as a Grid."""
    import rospy
    from nav_msgs.msg import OccupancyGrid
    rospy.init_node("grid_to_topomap", anonymous=True, disable_signals=True)
    try:
        msg = rospy.wait_for_message(topic, OccupancyGrid, timeout=timeout)
    except rospy.ROSException as exc:
        raise GridError("%s: no nav_msgs/OccupancyGrid within %g s (%s)" % (topic, timeout, exc))
    return grid_from_message(msg, topic)

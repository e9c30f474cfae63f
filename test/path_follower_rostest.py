#!/usr/bin/python3
"""rostest for path_follower_node with tb3_sim_node (test/path_follower.test).

The test computes the metric path Home -> D5 from maps/house.yaml itself (tree search over the parent
links, through the `via` corners when present), drives it, and checks arrival within 0.1 m of D5
with zero contacts; then a new path replaces the old one, an empty path stops the robot, and a path
through an obstacle ends BLOCKED.
"""
import math
import pkgutil
import sys
import threading
import time
import unittest
from collections import deque

import lifelong_nav
import rospy

# When src/ comes first on PYTHONPATH the source package hides the generated msg/srv modules of the
# devel space; let the package span both (what catkin's generated __init__.py does).
lifelong_nav.__path__ = pkgutil.extend_path(lifelong_nav.__path__, "lifelong_nav")
import rostest
import yaml
from geometry_msgs.msg import PoseStamped
from lifelong_nav.msg import FollowerStatus
from lifelong_nav.srv import AddObstacle, RemoveObstacle
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import UInt32

ARRIVAL_TOLERANCE = 0.1  # m, the acceptance bound


def load_nodes(map_path):
    with open(map_path) as f:
        doc = yaml.safe_load(f)
    return {n["name"]: n for n in doc["nodes"]}


def node_route(nodes, start, goal):
    """Node names from start to goal through the tree (breadth-first over parent links, both ways)."""
    neighbours = {name: [] for name in nodes}
    for name, n in nodes.items():
        if n.get("parent"):
            neighbours[name].append(n["parent"])
            neighbours[n["parent"]].append(name)
    came_from = {start: None}
    queue = deque([start])
    while queue:
        cur = queue.popleft()
        if cur == goal:
            break
        for nxt in neighbours[cur]:
            if nxt not in came_from:
                came_from[nxt] = cur
                queue.append(nxt)
    route, cur = [], goal
    while cur is not None:
        route.append(cur)
        cur = came_from[cur]
    return route[::-1]


def metric_points(nodes, route):
    """(x, y) points along a node route, inserting the `via` corners of every edge in travel order."""
    points = [(nodes[route[0]]["x"], nodes[route[0]]["y"])]
    for a, b in zip(route, route[1:]):
        if nodes[b].get("parent") == a:  # down the tree: parent -> child, via as written
            via = [tuple(p) for p in nodes[b].get("via", [])]
        else:  # up the tree: child -> parent, via reversed
            via = [tuple(p) for p in reversed(nodes[a].get("via", []))]
        points.extend(via)
        points.append((nodes[b]["x"], nodes[b]["y"]))
    return points


def make_path(points):
    path = Path()
    path.header.frame_id = "map"
    path.header.stamp = rospy.Time.now()
    for i, (x, y) in enumerate(points):
        ps = PoseStamped()
        ps.header.frame_id = "map"
        ps.pose.position.x, ps.pose.position.y = x, y
        nx, ny = points[min(i + 1, len(points) - 1)]
        px, py = points[max(i - 1, 0)]
        yaw = math.atan2(ny - py, nx - px)
        ps.pose.orientation.z, ps.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        path.poses.append(ps)
    return path


def wait_for(predicate, wall_timeout):
    deadline = time.time() + wall_timeout
    while time.time() < deadline and not rospy.is_shutdown():
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


class PathFollowerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("path_follower_rostest")
        cls.nodes = load_nodes(rospy.get_param("~map"))
        cls.lock = threading.Lock()
        cls.status = None
        cls.statuses = []
        cls.odom = None
        cls.collisions = None
        rospy.Subscriber("/path_follower/status", FollowerStatus, cls._on_status, queue_size=100)
        rospy.Subscriber("/odom", Odometry, cls._on_odom, queue_size=10)
        rospy.Subscriber("/tb3_sim/collisions", UInt32, cls._on_collisions)
        cls.path_pub = rospy.Publisher("/path_follower/path", Path, queue_size=1, latch=True)
        rospy.wait_for_service("/tb3_sim/add_obstacle", timeout=20.0)
        cls.add_obstacle = rospy.ServiceProxy("/tb3_sim/add_obstacle", AddObstacle)
        cls.remove_obstacle = rospy.ServiceProxy("/tb3_sim/remove_obstacle", RemoveObstacle)
        assert wait_for(lambda: cls.path_pub.get_num_connections() > 0 and cls.odom is not None
                        and cls.status is not None and cls.collisions is not None, 20.0), "nodes not up"

    @classmethod
    def _on_status(cls, msg):
        with cls.lock:
            cls.status = msg
            cls.statuses.append(msg)

    @classmethod
    def _on_odom(cls, msg):
        cls.odom = msg

    @classmethod
    def _on_collisions(cls, msg):
        cls.collisions = msg.data

    def robot_xy(self):
        p = self.odom.pose.pose.position  # map -> odom is the identity in the simulator
        return p.x, p.y

    def distance_to(self, name):
        x, y = self.robot_xy()
        return math.hypot(x - self.nodes[name]["x"], y - self.nodes[name]["y"])

    def send(self, points):
        with self.lock:
            del self.statuses[:]
        self.path_pub.publish(make_path(points))

    def wait_state(self, state, wall_timeout):
        return wait_for(lambda: self.status is not None and self.status.state == state, wall_timeout)

    def test_1_drives_home_to_d5(self):
        route = node_route(self.nodes, "Home", "D5")
        self.assertEqual(route[0], "Home")
        self.assertEqual(route[-1], "D5")
        points = metric_points(self.nodes, route)
        self.assertLess(self.distance_to("Home"), 0.05, "the robot does not start at Home")
        self.send(points)
        self.assertTrue(wait_for(lambda: any(s.state == FollowerStatus.FOLLOWING for s in self.statuses), 10.0))
        self.assertTrue(self.wait_state(FollowerStatus.ARRIVED, 60.0),
                        "not arrived: %s, robot at %s" % (self.status, self.robot_xy()))
        self.assertEqual(self.status.num_poses, len(points))
        self.assertLess(self.distance_to("D5"), ARRIVAL_TOLERANCE)
        rospy.sleep(0.5)
        self.assertEqual(self.collisions, 0, "the robot touched a wall on the way")
        # Progress was reported: distance remaining fell from the whole path length to ~0.
        with self.lock:
            remaining = [s.distance_remaining for s in self.statuses if s.state == FollowerStatus.FOLLOWING]
        self.assertGreater(remaining[0], 10.0)
        self.assertLess(self.status.distance_remaining, 0.1)

    def test_2_new_path_replaces_the_old(self):
        """Heading D5 -> V3 -> V2, the path is replaced by D5 -> V3 -> D4: the robot ends at D4."""
        here = self.robot_xy()
        self.send([here] + metric_points(self.nodes, ["V3", "V2"]))
        self.assertTrue(self.wait_state(FollowerStatus.FOLLOWING, 10.0))
        rospy.sleep(3.0)
        self.send([self.robot_xy()] + metric_points(self.nodes, ["V3", "D4"]))
        self.assertTrue(self.wait_state(FollowerStatus.ARRIVED, 60.0), "not arrived: %s" % self.status)
        self.assertLess(self.distance_to("D4"), ARRIVAL_TOLERANCE)
        self.assertGreater(self.distance_to("V2"), 3.0)
        self.assertEqual(self.collisions, 0)

    def test_3_empty_path_stops(self):
        self.send([self.robot_xy()] + metric_points(self.nodes, ["D4", "V3"]))
        self.assertTrue(self.wait_state(FollowerStatus.FOLLOWING, 10.0))
        rospy.sleep(3.0)
        self.send([])
        self.assertTrue(self.wait_state(FollowerStatus.IDLE, 10.0))
        rospy.sleep(1.0)  # sim time: deceleration is well within this
        x, y = self.robot_xy()
        self.assertAlmostEqual(self.odom.twist.twist.linear.x, 0.0, delta=1e-3)
        self.assertAlmostEqual(self.odom.twist.twist.angular.z, 0.0, delta=1e-3)
        rospy.sleep(1.0)
        self.assertLess(math.hypot(self.robot_xy()[0] - x, self.robot_xy()[1] - y), 1e-3)

    def test_4_blocked_by_an_obstacle(self):
        """An obstacle across the north corridor: the follower stops and reports BLOCKED."""
        here = self.robot_xy()
        v3 = (self.nodes["V3"]["x"], self.nodes["V3"]["y"])
        res = self.add_obstacle("blocker", v3[0], v3[1] - 1.5, 1.6, 0.3, 0.0)
        self.assertTrue(res.success, res.message)
        self.send([here] + metric_points(self.nodes, ["V3", "V2"]))
        self.assertTrue(self.wait_state(FollowerStatus.BLOCKED, 60.0), "not blocked: %s" % self.status)
        self.assertIn("blocked", self.status.message)
        rospy.sleep(1.0)
        self.assertAlmostEqual(self.odom.twist.twist.linear.x, 0.0, delta=1e-3)
        self.assertEqual(self.collisions, 0, "the blocked robot touched the obstacle")
        self.assertTrue(self.remove_obstacle("blocker").success)


if __name__ == "__main__":
    # Always write the JUnit XML (rostest.rosrun skips it under --text, and tools/run_tests.py reads it).
    rostest.rosrun("lifelong_nav", "path_follower_rostest", PathFollowerTest, [a for a in sys.argv if a != "--text"])

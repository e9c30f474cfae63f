#!/usr/bin/python3
"""rostest of the planner stack on a graph map (test/planner_loop.test, maps/house_loop.yaml): the hall X1 - X4 is the
short side of a loop whose long side is the boot room X1 - X2 - X3 - X4. Goals across the loop, from either side,
are driven along the short side, arrive within 0.1 m with zero contacts, and the markers draw all 18 edges."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes, state_name, wait_until  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m


class PlannerLoop(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_loop_rostest")
        cls.map_path = rospy.get_param("~map")
        cls.nodes = load_nodes(cls.map_path)
        cls.stack = StackClient()
        cls.markers = []
        rospy.Subscriber("/dqn_planner/topo_markers", MarkerArray, cls.markers.append)

    def drive(self, goal, start=""):
        contacts = self.stack.collisions
        state, result, _ = self.stack.navigate(goal, start)
        self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s %s" % (goal, state_name(state), result.message))
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3, what="the robot to stand still")
        x, y = self.stack.position()
        d = math.hypot(x - self.nodes[goal]["x"], y - self.nodes[goal]["y"])
        self.assertLess(d, ARRIVAL_TOLERANCE, "%s: stopped %.3f m from the goal" % (goal, d))
        self.assertEqual(self.stack.collisions, contacts, "%s: contacts while driving" % goal)
        return list(result.node_path), result

    def test_goals_across_the_loop_take_the_short_side(self):
        # The fewest-edges and the shortest route agree here; what matters is that the boot room is not taken.
        route, _ = self.drive("D3", "Home")
        self.assertEqual(route, ["Home", "V1", "X1", "X4", "V2", "D3"])
        route, _ = self.drive("D2", "D3")
        self.assertEqual(route, ["D3", "V2", "X4", "X1", "V1", "D2"])
        # Home by the shortest route (no parent chain on a graph map).
        route, result = self.drive("Home", "D2")
        self.assertEqual(route, ["D2", "V1", "Home"])
        self.assertIn("shortest route", result.message)
        # The plan service agrees for a pair the robot does not drive: Home -> D6 (bathroom) along the hall.
        plan = self.stack.plan("Home", "D6")
        self.assertTrue(plan.success, plan.message)
        self.assertEqual(list(plan.node_path), ["Home", "V1", "X1", "X4", "V2", "V4", "D6"])

    def test_markers_draw_every_edge_of_the_loop(self):
        wait_until(lambda: self.markers, 60, "the topo markers")
        edges = [m for m in self.markers[-1].markers if m.ns == "edges" and m.type == Marker.LINE_LIST]
        self.assertEqual(len(edges), 1)
        # Every edge of house_loop is one straight segment (no via corners): two points each.
        self.assertEqual(len(edges[0].points), 2 * 18)
        ends = {(round(p.x, 2), round(p.y, 2)) for p in edges[0].points}
        for name in ("X1", "X2", "X3", "X4"):
            self.assertIn((self.nodes[name]["x"], self.nodes[name]["y"]), ends, name)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_loop_rostest", PlannerLoop)

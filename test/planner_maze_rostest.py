#!/usr/bin/python3
"""rostest of the stack on an unseen maze (test/planner_maze.test): every destination in turn, then Home, each
arriving within 0.1 m, with zero contacts."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes, state_name  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m


class PlannerMaze(unittest.TestCase):
    def test_every_destination_arrives(self):
        rospy.init_node("planner_maze_rostest")
        nodes = load_nodes(rospy.get_param("~map"))
        stack = StackClient()
        goals = [n for n, v in nodes.items() if v["kind"] == "destination"] + ["Home"]
        for g in goals:
            state, result, _ = stack.navigate(g)
            self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s %s" % (g, state_name(state), result.message))
            x, y = stack.position()
            self.assertLess(math.hypot(x - nodes[g]["x"], y - nodes[g]["y"]), ARRIVAL_TOLERANCE, g)
            self.assertEqual(stack.collisions, 0, "contact on the way to %s" % g)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_maze_rostest", PlannerMaze, sys.argv)

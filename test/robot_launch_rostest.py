#!/usr/bin/python3
"""rostest of launch/robot.launch driven by tb3_sim in wall time (test/robot_launch.test)."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes  # noqa: E402

import rosgraph  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402


class RobotLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robot_launch_rostest")
        cls.nodes = load_nodes(rospy.get_param("~map"))
        cls.stack = StackClient()

    def test_1_wall_time_and_no_clock(self):
        self.assertFalse(rospy.get_param("/use_sim_time"))
        state = rosgraph.Master("/robot_launch_rostest").getSystemState()
        # Only the stand-in for the robot advertises /clock (in wall time it sends nothing): nothing robot.launch starts.
        clock = [ns for topic, ns in state[0] if topic == "/clock"]
        self.assertLessEqual(set(clock[0]) if clock else set(), {"/tb3_sim"})
        nodes = {n for _, ns in state[0] + state[1] for n in ns}
        for node in ("/path_follower", "/dqn_planner", "/transfer_manager", "/robot_state_publisher"):
            self.assertIn(node, nodes)

    def test_2_a_goal_arrives(self):
        state, result, _ = self.stack.navigate("D2", timeout=90.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message if result else "no result")
        x, y = self.stack.position()
        self.assertLess(math.hypot(x - self.nodes["D2"]["x"], y - self.nodes["D2"]["y"]), 0.1)
        self.assertEqual(self.stack.collisions, 0)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "robot_launch_rostest", RobotLaunch, sys.argv)

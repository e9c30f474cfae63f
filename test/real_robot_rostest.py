#!/usr/bin/python3
"""rostest of robot.launch with drifting odometry and stepwise map -> odom corrections (test/real_robot.test)."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes, wait_until  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m, on the ground truth


class RealRobot(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("real_robot_rostest")
        cls.nodes = load_nodes(rospy.get_param("~map"))
        cls.truth = None
        rospy.Subscriber("/tb3_sim/ground_truth", Odometry, cls._on_truth, queue_size=5)
        cls.stack = StackClient()
        wait_until(lambda: cls.truth is not None, 30, "the simulator's ground truth")

    @classmethod
    def _on_truth(cls, msg):
        cls.truth = msg

    def arrive(self, goal):
        state, result, _ = self.stack.navigate(goal, timeout=90.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message if result else "no result")
        rospy.sleep(0.5)  # the truth newer than the end of the goal
        p = self.truth.pose.pose.position
        error = math.hypot(p.x - self.nodes[goal]["x"], p.y - self.nodes[goal]["y"])
        print("real_robot: %s reached %.3f m from it on the ground truth" % (goal, error), flush=True)
        self.assertLess(error, ARRIVAL_TOLERANCE, "%s: %.3f m from it on the ground truth" % (goal, error))
        self.assertEqual(self.stack.collisions, 0)
        return p

    def test_goals_arrive_though_odometry_drifts(self):
        p = self.arrive("D2")
        # Odometry has drifted well away from the truth by now: the drive relied on map -> odom.
        o = self.stack.odom.pose.pose.position
        drift = math.hypot(o.x - p.x, o.y - p.y)
        print("real_robot: odometry %.3f m from the truth at the end" % drift, flush=True)
        self.assertGreater(drift, 0.2)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "real_robot_rostest", RealRobot, sys.argv)

#!/usr/bin/python3
"""rostest of the navigate result naming why the follower held the robot (test/planner_hold_reason.test): with the
lidar relay silent mid-drive, a cancel's result and a BLOCKED goal's result both say "no scan for ... on
/relay_scan"."""
import os
import sys
import threading
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from lifelong_nav.msg import FollowerStatus, NavigateAction, NavigateGoal
from sensor_msgs.msg import LaserScan

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stack_testing  # noqa: E402

WALL_TIMEOUT = 60.0  # s of wall time for a wait here


def wait_until(predicate, timeout=WALL_TIMEOUT, what="condition"):
    stack_testing.wait_until(predicate, timeout, what)


class PlannerHoldReason(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_hold_reason_rostest")
        cls.relaying = threading.Event()
        cls.relaying.set()
        cls.status = None
        cls.pub = rospy.Publisher("/relay_scan", LaserScan, queue_size=5)
        rospy.Subscriber("/scan", LaserScan, cls._on_scan, queue_size=5)
        rospy.Subscriber("/path_follower/status", FollowerStatus, cls._on_status, queue_size=50)
        cls.nav = actionlib.SimpleActionClient("/dqn_planner/navigate", NavigateAction)
        wait_until(lambda: cls.nav.wait_for_server(rospy.Duration(0.5)), 120, "dqn_planner/navigate")

    @classmethod
    def _on_scan(cls, msg):
        if cls.relaying.is_set():
            cls.pub.publish(msg)

    @classmethod
    def _on_status(cls, msg):
        cls.status = msg

    def held(self):
        s = self.status
        return s is not None and s.state == FollowerStatus.FOLLOWING and s.stop_reason.startswith("no scan for")

    def test_a_cancel_and_a_block_while_held_name_the_silent_lidar(self):
        progress = []
        self.nav.send_goal(NavigateGoal(goal="D3"), feedback_cb=lambda f: progress.append(f.progress))
        wait_until(lambda: progress and progress[-1] > 0.05, what="the drive to be under way")
        self.relaying.clear()
        wait_until(self.held, what="the follower to hold the robot for want of a scan")
        self.nav.cancel_goal()
        wait_until(lambda: self.nav.get_state() == GoalStatus.PREEMPTED, what="the cancel")
        message = stack_testing.result_of(self.nav).message
        self.assertIn("cancelled", message)
        self.assertIn("the follower was holding the robot: no scan for", message)
        self.assertIn("/relay_scan", message)
        # The way back to Home while the lidar stays silent: held, then BLOCKED after the follower's 3 s.
        self.nav.send_goal(NavigateGoal(goal="Home"))
        wait_until(lambda: self.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), what="the block")
        self.assertEqual(self.nav.get_state(), GoalStatus.ABORTED)
        message = stack_testing.result_of(self.nav).message
        self.assertIn("blocked", message)
        self.assertIn("no scan for", message)
        self.assertIn("/relay_scan", message)
        # Scans back: the robot drives Home.
        self.relaying.set()
        self.nav.send_goal(NavigateGoal(goal="Home"))
        wait_until(lambda: self.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), what="Home")
        self.assertEqual(self.nav.get_state(), GoalStatus.SUCCEEDED, stack_testing.result_of(self.nav).message)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_hold_reason_rostest", PlannerHoldReason, sys.argv)

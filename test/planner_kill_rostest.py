#!/usr/bin/python3
"""rostest: SIGKILL of dqn_planner mid-drive stops the robot (test/planner_kill.test).

Each try sends a navigate goal from Home, waits until the robot drives, kills the planner at a seeded random moment
of the first leg and checks from odometry that the robot is at rest 0.5 s of sim time later and stays so, that the follower's
status names the publisher that is gone, and that the respawned planner is back before the next try."""
import os
import random
import signal
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, wait_until  # noqa: E402
from planner_faults_rostest import pid_of  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from lifelong_nav.msg import FollowerStatus, NavigateGoal  # noqa: E402
from lifelong_nav.srv import ResetPose  # noqa: E402

REST_WITHIN = 0.5  # s of sim time after the kill (the target)
GOALS = ["D5", "D7", "D4", "D3"]  # each from Home


class PlannerKill(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_kill_rostest")
        cls.stack = StackClient()
        cls.status = None
        rospy.Subscriber("/path_follower/status", FollowerStatus, cls._on_status, queue_size=10)
        rospy.wait_for_service("/tb3_sim/reset_pose", 30.0)
        cls.reset_pose = rospy.ServiceProxy("/tb3_sim/reset_pose", ResetPose)

    @classmethod
    def _on_status(cls, msg):
        cls.status = msg

    def test_killed_planner_stops_the_robot(self):
        tries = int(rospy.get_param("~tries", 2))
        rng = random.Random(26)
        stops = []
        for i in range(tries):
            pid = pid_of("/dqn_planner")
            self.assertIsNotNone(pid)
            wait_until(lambda: self.stack.nav.wait_for_server(rospy.Duration(0.2)), 60, "navigate")
            # A respawned planner does not know where a robot stopped between nodes is: each try starts at Home.
            self.assertTrue(self.reset_pose(0.0, 0.0, 0.0).success)
            sent = rospy.Time.now().to_sec()  # this client's clock, at or behind the planner's
            self.stack.nav.send_goal(NavigateGoal(goal=GOALS[i % len(GOALS)]))
            # The follower's status can come before the action's (ACTIVE): either shows the goal under way.
            wait_until(lambda: (self.status.state == FollowerStatus.FOLLOWING and self.status.path_stamp.to_sec() >= sent)
                       or self.stack.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE),
                       what="the drive to start")
            self.assertIn(self.stack.nav.get_state(), (GoalStatus.PENDING, GoalStatus.ACTIVE), "try %d: %s" % (
                i, self.stack.nav.get_goal_status_text()))
            started = rospy.Time.now().to_sec()
            # A seeded random moment of the first leg (3 m straight at full speed). In a turn the simulated base's
            # angular deceleration alone (3.2 rad/s^2 from up to 2.0 rad/s) takes up to 0.63 s: docs/ros_api.md.
            delay = rng.uniform(0.5, 4.0)
            wait_until(lambda: rospy.Time.now().to_sec() > started + delay, what="%.1f s of the drive" % delay)
            self.assertEqual(self.status.state, FollowerStatus.FOLLOWING, "the drive ended before the kill")
            speed = self.stack.odom_log[-1][3]  # hypot(m/s, rad/s)
            killed_at = rospy.Time.now().to_sec()  # this client's clock: at or before the kill
            os.kill(pid, signal.SIGKILL)
            why = self.stack.moving_after(killed_at + REST_WITHIN, killed_at + REST_WITHIN + 1.0)
            with self.stack.lock:
                moving = [e[0] for e in self.stack.odom_log if e[0] >= killed_at and e[3] > 1e-3]
            # Sim seconds from the kill (on this client's clock, at or before it) to the last odometry still moving.
            stops.append((round(delay, 2), round(speed, 3), round(max(moving) - killed_at, 3) if moving else 0.0, why))
            wait_until(lambda: self.status.state == FollowerStatus.IDLE, 10, "the follower's stop status")
            self.assertIn("/dqn_planner is gone", self.status.stop_reason)
            # The follower's clock when it stopped the robot (it runs in lockstep with the simulator, this client lags).
            stopped_at = self.status.header.stamp.to_sec()
            stops[-1] += (round(max(moving) - stopped_at, 3) if moving else 0.0, round(stopped_at - killed_at, 3))
            self.assertEqual(self.stack.collisions, 0)
            wait_until(lambda: pid_of("/dqn_planner") not in (None, pid), 60, "the respawned planner")
        print("planner_kill: %d/%d tries at rest within %.1f s; (s into the drive, speed, s to rest, why "
              "not, s to rest from the follower's stop, its stop after the kill on this client's clock): %s"
              % (sum(1 for s in stops if s[3] is None), tries, REST_WITHIN, stops), flush=True)
        self.assertEqual([s for s in stops if s[3] is not None], [],
                         "tries where the robot did not stop within %.1f s of the planner's death" % REST_WITHIN)
        # The respawned planner drives again (a full drive is robot_launch's and the stack tests' to check).
        wait_until(lambda: self.stack.nav.wait_for_server(rospy.Duration(0.2)), 60, "navigate after the respawn")
        self.assertTrue(self.reset_pose(0.0, 0.0, 0.0).success)
        sent = rospy.Time.now().to_sec()
        self.stack.nav.send_goal(NavigateGoal(goal="D2"))
        wait_until(lambda: self.status.state == FollowerStatus.FOLLOWING and self.status.path_stamp.to_sec() >= sent,
                   60, "the respawned planner's drive")
        wait_until(lambda: self.stack.odom_log[-1][3] > 0.1, 30, "the robot moving")
        self.stack.nav.cancel_all_goals()
        wait_until(lambda: self.stack.nav.get_state() == GoalStatus.PREEMPTED, 30, "the cancel")
        self.assertEqual(self.stack.collisions, 0)

if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_kill_rostest", PlannerKill, sys.argv)

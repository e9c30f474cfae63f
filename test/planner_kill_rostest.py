#!/usr/bin/python3
"""rostest: SIGKILL of dqn_planner mid-drive stops the robot (test/planner_kill.test).

Each try sends a navigate goal, waits until the robot drives, kills the planner at a seeded random moment of the
drive and checks from odometry that the robot is at rest 0.5 s of sim time later and stays so, that the follower's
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
            self.stack.nav.send_goal(NavigateGoal(goal=GOALS[i % len(GOALS)]))
            wait_until(lambda: (self.status is not None and self.status.state == FollowerStatus.FOLLOWING)
                       or self.stack.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE),
                       what="the drive to start")
            self.assertEqual(self.stack.nav.get_state(), GoalStatus.ACTIVE, "try %d: %s" % (
                i, self.stack.nav.get_goal_status_text()))
            started = rospy.Time.now().to_sec()
            delay = rng.uniform(0.5, 4.0)  # s of sim time into the drive: straight runs and turns alike
            wait_until(lambda: rospy.Time.now().to_sec() > started + delay, what="%.1f s of the drive" % delay)
            self.assertEqual(self.status.state, FollowerStatus.FOLLOWING, "the drive ended before the kill")
            speed = self.stack.odom_log[-1][3]
            killed_at = rospy.Time.now().to_sec()  # this client's clock: at or before the kill
            os.kill(pid, signal.SIGKILL)
            why = self.stack.moving_after(killed_at + REST_WITHIN, killed_at + REST_WITHIN + 1.0)
            with self.stack.lock:
                moving = [e[0] for e in self.stack.odom_log if e[0] >= killed_at and e[3] > 1e-3]
            # Sim seconds from the kill (on this client's clock, at or before it) to the last odometry still moving.
            stops.append((round(delay, 2), round(speed, 3), round(max(moving) - killed_at, 3) if moving else 0.0, why))
            self.assertIsNone(why, "try %d: the robot did not stop within %.1f s of the planner's death "
                              "(killed %.1f s into the drive at speed %.2f)" % (i, REST_WITHIN, delay, speed))
            wait_until(lambda: self.status.state == FollowerStatus.IDLE, 10, "the follower's stop status")
            self.assertIn("/dqn_planner is gone", self.status.stop_reason)
            self.assertEqual(self.stack.collisions, 0)
            wait_until(lambda: pid_of("/dqn_planner") not in (None, pid), 60, "the respawned planner")
        print("planner_kill: %d/%d tries at rest within %.1f s; (s into the drive, speed, s to rest, why not): %s"
              % (sum(1 for s in stops if s[3] is None), tries, REST_WITHIN, stops), flush=True)
        # The respawned planner drives again.
        wait_until(lambda: self.stack.nav.wait_for_server(rospy.Duration(0.2)), 60, "navigate after the respawn")
        self.assertTrue(self.reset_pose(0.0, 0.0, 0.0).success)
        state, result, _ = self.stack.navigate("D4")
        self.assertEqual(self.stack.collisions, 0)
        self.assertTrue(result.success, result.message)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_kill_rostest", PlannerKill, sys.argv)

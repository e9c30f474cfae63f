#!/usr/bin/python3
"""rostest of faults in the running stack (test/planner_faults.test)."""
import math
import os
import signal
import sys
import time
import unittest
import xmlrpc.client

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes, result_of, wait_until  # noqa: E402

import rosgraph  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from lifelong_nav.msg import NavigateGoal  # noqa: E402
from std_srvs.srv import SetBool  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m


def pid_of(node):
    """The process id of a running node, from the node itself (None while it is down)."""
    try:
        uri = rosgraph.Master("/planner_faults_rostest").lookupNode(node)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/planner_faults_rostest")
        return pid if code == 1 else None
    except Exception:  # noqa: BLE001 -- a node that is down has no URI or does not answer
        return None


class PlannerFaults(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_faults_rostest")
        cls.nodes = load_nodes(rospy.get_param("~map"))
        cls.stack = StackClient()

    def arrive(self, goal):
        state, result, _ = self.stack.navigate(goal)
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message if result else "no result")
        x, y = self.stack.position()
        self.assertLess(math.hypot(x - self.nodes[goal]["x"], y - self.nodes[goal]["y"]), ARRIVAL_TOLERANCE)
        return result

    def test_1_a_killed_planner_serves_the_model_swapped_in_last(self):
        r = self.stack.update_map(map_name="house_obstacle")
        self.assertTrue(r.swapped, r.message)
        wait_until(lambda: self.stack.served_map.endswith("house_obstacle.yaml"), 30, "the swap")
        pid = pid_of("/dqn_planner")
        self.assertIsNotNone(pid)
        os.kill(pid, signal.SIGKILL)
        self.stack.served_map = None
        wait_until(lambda: pid_of("/dqn_planner") not in (None, pid), 60, "the respawned planner")
        wait_until(lambda: self.stack.served_map, 60, "the respawned planner's served map")
        self.assertTrue(self.stack.served_map.endswith("house_obstacle.yaml"), self.stack.served_map)
        wait_until(lambda: self.stack.nav.wait_for_server(rospy.Duration(0.2)), 60, "navigate after the respawn")
        plan = self.stack.plan("Home", "D5")
        self.assertTrue(plan.success, plan.message)
        self.assertIn("X1", list(plan.node_path))
        self.assertIn("X1", list(self.arrive("D5").node_path))
        self.arrive("Home")

    def test_2_goals_arrive_after_the_simulator_restarts(self):
        pid = pid_of("/tb3_sim")
        self.assertIsNotNone(pid)
        seen = len(self.stack.odom_log)
        os.kill(pid, signal.SIGKILL)
        wait_until(lambda: pid_of("/tb3_sim") not in (None, pid), 60, "the respawned simulator")
        # By now the killed simulator's last odometry has been read (the respawn takes a second of wall time): a
        # second of sim time past the newest stamp is the new simulator's.
        respawned_at = self.stack.odom_log[-1][0]
        wait_until(lambda: self.stack.odom_log[-1][0] > respawned_at + 1.0, 60, "odometry of the new simulator")
        stamps = [e[0] for e in self.stack.odom_log[seen - 1:]]
        self.assertEqual(stamps, sorted(stamps), "sim time jumped back when the simulator restarted")
        self.arrive("D4")
        self.assertEqual(self.stack.collisions, 0)
        self.arrive("Home")

    def test_3_losing_tf_for_two_seconds_stops_the_robot_and_it_recovers(self):
        rospy.wait_for_service("/tb3_sim/suspend_tf", 30)
        suspend = rospy.ServiceProxy("/tb3_sim/suspend_tf", SetBool)
        progress = []
        self.stack.nav.send_goal(NavigateGoal(goal="D7"), feedback_cb=lambda f: progress.append(f.progress))
        wait_until(lambda: progress and progress[-1] > 0.2, what="the drive to be under way")
        robot_tf = []  # stamps of odom -> base_footprint, what the follower steers by
        sub = rospy.Subscriber("/tf", TFMessage, lambda m: robot_tf.extend(
            t.header.stamp.to_sec() for t in m.transforms if t.child_frame_id == "base_footprint"), queue_size=10)
        wait_until(lambda: robot_tf, 30, "the robot's transform on /tf")
        self.assertTrue(suspend(True).success)
        lost_at = rospy.Time.now().to_sec()  # this client's clock: at or before the suspension
        wait_until(lambda: self.stack.odom_log[-1][0] > lost_at + 2.0, what="2 s of sim time without tf")
        # A short queue drops the oldest: once it has drained (no stamp added for half a second of wall time), the
        # newest stamp read is the last one sent.
        read, deadline = -1, time.time() + 30.0
        while read != len(robot_tf) and time.time() < deadline:
            read = len(robot_tf)
            time.sleep(0.5)
        sub.unregister()
        self.assertEqual(read, len(robot_tf), "robot transforms still arriving with tf suspended")
        # The follower trusts a transform for transform_tolerance (0.5 s) after its stamp, then commands zero; a
        # turn at up to 2.84 rad/s takes 0.9 s to brake at 3.2 rad/s^2: 1.5 s after the last stamp it must have
        # stopped. (This client's clock may lag the simulator's by tenths of a second, the last stamp does not.)
        last_tf = max(robot_tf)
        self.assertGreaterEqual(last_tf, lost_at - 1.0)
        self.assertIsNone(self.stack.moving_after(last_tf + 1.5, last_tf + 2.0), "the robot kept moving without tf")
        self.assertTrue(suspend(False).success)
        wait_until(lambda: self.stack.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE),
                   what="the goal after tf came back")
        self.assertEqual(self.stack.nav.get_state(), GoalStatus.SUCCEEDED, result_of(self.stack.nav).message)
        x, y = self.stack.position()
        self.assertLess(math.hypot(x - self.nodes["D7"]["x"], y - self.nodes["D7"]["y"]), ARRIVAL_TOLERANCE)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_faults_rostest", PlannerFaults, sys.argv)

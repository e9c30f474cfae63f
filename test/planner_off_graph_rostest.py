#!/usr/bin/python3
"""rostest of goals from off the graph and goals a user sends (test/planner_off_graph.test), on the house:
- teleported 3 m from D1 in the open living room, a goal of D5 drives straight to D1 (Home is nearer but behind a
  wall) and on to D5 with no contact;
- shut in the closet of the hall, a goal is refused, the message naming how far the robot is from which node (D2,
  2.70 m, beyond a wall), and the robot does not move;
- a waypoint goal arrives; a goal with a final yaw ends turned to it; a pose clicked in the robot's own frame
  (base_footprint) is transformed by tf2 and reached with its yaw; /diagnostics reports the planner."""
import math
import os
import sys
import threading
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes, result_of, state_name, wait_until  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402
from lifelong_nav.msg import NavigateActionResult, NavigateGoal  # noqa: E402
from lifelong_nav.srv import ResetPose  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m
YAW_TOLERANCE = 0.15     # rad (the follower's yaw_tolerance is 0.1)


class PlannerOffGraph(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_off_graph_rostest")
        cls.nodes = load_nodes(rospy.get_param("~map"))
        cls.stack = StackClient()
        rospy.wait_for_service("/tb3_sim/reset_pose", 30)
        cls.reset = rospy.ServiceProxy("/tb3_sim/reset_pose", ResetPose)
        cls.lock = threading.Lock()
        cls.diagnostics = {}
        cls.results = []
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls._on_diagnostics, queue_size=10)
        rospy.Subscriber("/dqn_planner/navigate/result", NavigateActionResult, cls._on_result, queue_size=10)

    @classmethod
    def _on_diagnostics(cls, msg):
        with cls.lock:
            for s in msg.status:
                cls.diagnostics[s.name] = s

    @classmethod
    def _on_result(cls, msg):
        with cls.lock:
            cls.results.append(msg)

    def teleport(self, x, y, yaw, node):
        self.assertTrue(self.reset(x=x, y=y, yaw=yaw).success)
        wait_until(lambda: self.stack.current_node == node, 60, "current_node %s after the teleport" % node)
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3 and
                   math.hypot(self.stack.odom_log[-1][1] - x, self.stack.odom_log[-1][2] - y) < 0.05,
                   60, "odometry at the teleported pose")

    def at(self, node):
        x, y = self.stack.position()
        return math.hypot(x - self.nodes[node]["x"], y - self.nodes[node]["y"])

    def test_1_off_the_graph_in_an_open_room_it_drives_straight_to_the_nearest_reachable_node(self):
        # Living room: D1 (3.0, 3.4) is 3.0 m east in the open; Home (0, 0) is 3.4 m south, behind the hall's wall.
        self.teleport(0.0, 3.4, 0.0, "none")
        contacts = self.stack.collisions
        state, result, _ = self.stack.navigate("D5")
        self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s" % (state_name(state), result.message))
        self.assertIn("off the graph", result.message)
        self.assertIn("first straight to D1", result.message)
        # D1 twice: the straight drive onto the graph is a leg of its own, no edge of the map.
        self.assertEqual(list(result.node_path), ["D1", "D1", "V1", "V2", "V3", "D5"])
        first, second = result.path.poses[0].pose.position, result.path.poses[1].pose.position
        self.assertLess(math.hypot(first.x - 0.0, first.y - 3.4), 0.05, "the path starts where the robot is")
        self.assertAlmostEqual(second.x, self.nodes["D1"]["x"])
        self.assertAlmostEqual(second.y, self.nodes["D1"]["y"])
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3, what="the robot to stand still")
        self.assertLess(self.at("D5"), ARRIVAL_TOLERANCE)
        self.assertEqual(self.stack.collisions, contacts, "contacts on the way from off the graph")

    def test_2_shut_in_a_closet_the_goal_is_refused_naming_the_distance_and_node(self):
        # The closet of the hall (x 5.1-6.0, y -1.9 to -0.9, walls all round): D2 (3, -2.3), in the study beyond
        # its west wall, is the nearest node, hypot(2.55, 0.9) = 2.70 m away; V2 (8, 0) is 2.82 m.
        self.teleport(5.55, -1.4, 0.0, "none")
        x0, y0 = self.stack.position()
        state, result, _ = self.stack.navigate("D5")
        self.assertEqual(state, GoalStatus.ABORTED, result.message)
        self.assertIn("off the graph", result.message)
        self.assertIn("2.70 m from the nearest node D2", result.message)
        self.assertIn("V2 at 2.82 m: blocked", result.message)
        self.assertIn("no node", result.message)
        self.assertEqual(len(result.path.poses), 0)
        # It never routes from the node it last reached (D5): nothing was driven.
        self.assertIsNone(self.stack.moving_after(self.stack.ended_at, self.stack.ended_at + 1.0))
        x1, y1 = self.stack.position()
        self.assertLess(math.hypot(x1 - x0, y1 - y0), 1e-3)
        plan = self.stack.plan("", "D5")
        self.assertFalse(plan.success)
        self.assertIn("2.70 m from the nearest node D2", plan.message)

        def robot_status():
            with self.lock:
                s = self.diagnostics.get("dqn_planner: robot")
            return s if s is not None and "off the graph" in s.message else None
        wait_until(robot_status, 30, "dqn_planner: robot on /diagnostics off the graph")
        self.assertIn("2.70 m from D2", robot_status().message)
        with self.lock:
            model = self.diagnostics.get("dqn_planner: model")
        self.assertIsNotNone(model, "dqn_planner: model on /diagnostics")
        self.assertIn("test success", model.message)

    def test_3_goals_a_user_sends(self):
        self.teleport(0.0, 0.0, 0.0, "Home")
        contacts = self.stack.collisions
        # A waypoint.
        state, result, _ = self.stack.navigate("V1")
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        self.assertEqual(list(result.node_path), ["Home", "V1"])
        self.assertIn("the model's route", result.message)
        self.assertLess(self.at("V1"), ARRIVAL_TOLERANCE)
        plan = self.stack.plan("Home", "V2")
        self.assertTrue(plan.success, plan.message)
        self.assertEqual(list(plan.node_path), ["Home", "V1", "V2"])
        # A destination with a final yaw: D2 is reached heading south; it must end facing north.
        self.stack.nav.send_goal(NavigateGoal(goal="D2", use_yaw=True, yaw=math.pi / 2))
        wait_until(lambda: self.stack.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), what="D2")
        self.assertEqual(self.stack.nav.get_state(), GoalStatus.SUCCEEDED, result_of(self.stack.nav).message)
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3, what="the robot to stand still")
        self.assertLess(self.at("D2"), ARRIVAL_TOLERANCE)
        yaw = self.stack.odom_log[-1][4]
        self.assertLess(abs(math.remainder(yaw - math.pi / 2, 2 * math.pi)), YAW_TOLERANCE, "yaw %.3f" % yaw)
        # A pose clicked in the robot's own frame: 0.6 m ahead, 0.5 m to the left, facing its right.
        _, rx, ry, _, ryaw = self.stack.odom_log[-1]
        want_x = rx + 0.6 * math.cos(ryaw) - 0.5 * math.sin(ryaw)
        want_y = ry + 0.6 * math.sin(ryaw) + 0.5 * math.cos(ryaw)
        want_yaw = ryaw - math.pi / 2
        pub = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
        wait_until(lambda: pub.get_num_connections() > 0, 30, "dqn_planner to subscribe to move_base_simple/goal")
        with self.lock:
            seen = len(self.results)
        click = PoseStamped()
        click.header.frame_id = "base_footprint"
        click.header.stamp = rospy.Time(0)
        click.pose.position.x, click.pose.position.y = 0.6, 0.5
        click.pose.orientation.z, click.pose.orientation.w = math.sin(-math.pi / 4), math.cos(-math.pi / 4)
        pub.publish(click)

        def ended():
            with self.lock:
                return self.results[seen:]
        wait_until(ended, what="the clicked goal's result")
        end = ended()[0]
        self.assertEqual(end.status.status, GoalStatus.SUCCEEDED, end.result.message)
        self.assertIn("pose goal", end.result.message)
        self.assertEqual(list(end.result.node_path)[-1], "D2")
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3, what="the robot to stand still")
        _, x, y, _, yaw = self.stack.odom_log[-1]
        self.assertLess(math.hypot(x - want_x, y - want_y), ARRIVAL_TOLERANCE,
                        "at (%.3f, %.3f), the pose is (%.3f, %.3f)" % (x, y, want_x, want_y))
        self.assertLess(abs(math.remainder(yaw - want_yaw, 2 * math.pi)), YAW_TOLERANCE,
                        "yaw %.3f, the pose's %.3f" % (yaw, want_yaw))
        self.assertEqual(self.stack.collisions, contacts)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_off_graph_rostest", PlannerOffGraph, sys.argv)

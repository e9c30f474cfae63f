#!/usr/bin/python3
"""rostest of the planner stack on the house (test/planner_navigate.test): Home->D5 and Home->D4 arrive within
0.1 m with zero contacts; unknown goals and unknown starts are refused naming the culprit (a waypoint is a goal:
test/planner_off_graph.test); a cancel
mid-route stops the robot within 1 s of sim time; the plan service agrees with plan_route on every pair."""
import json
import math
import os
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes, result_of, state_name, wait_until  # noqa: E402

import roslib.packages  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from lifelong_nav.msg import NavigateGoal  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m


class PlannerNavigate(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_navigate_rostest")
        cls.map_path = rospy.get_param("~map")
        cls.model = rospy.get_param("~model")
        cls.nodes = load_nodes(cls.map_path)
        cls.stack = StackClient()

    def setUp(self):
        # Every test starts with the robot at Home, whatever an earlier test left: each one also runs alone.
        self.stack.back_to("Home", (self.nodes["Home"]["x"], self.nodes["Home"]["y"]), ARRIVAL_TOLERANCE)

    def drive(self, goal, expected_route):
        contacts = self.stack.collisions
        state, result, feedback = self.stack.navigate(goal)
        self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s %s" % (goal, state_name(state), result.message))
        self.assertTrue(result.success)
        self.assertEqual(list(result.node_path), expected_route)
        self.assertEqual(len(result.path.poses) > 0, True)
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3, what="the robot to stand still")
        x, y = self.stack.position()
        d = math.hypot(x - self.nodes[goal]["x"], y - self.nodes[goal]["y"])
        self.assertLess(d, ARRIVAL_TOLERANCE, "%s: stopped %.3f m from the goal" % (goal, d))
        self.assertEqual(self.stack.collisions, contacts, "%s: contacts while driving" % goal)
        self.assertTrue(feedback, "no feedback")
        self.assertTrue(all(0.0 <= f.progress <= 1.0 for f in feedback))
        self.assertEqual(feedback[0].next_node, expected_route[1])
        wait_until(lambda: self.stack.current_node == goal, 30, "current_node %s" % goal)
        return result

    def test_1_home_to_d5_and_back_home_then_d4(self):
        self.drive("D5", ["Home", "V1", "V2", "V3", "D5"])
        result = self.drive("Home", ["D5", "V3", "V2", "V1", "Home"])
        self.assertIn("parent chain", result.message)
        self.drive("D4", ["Home", "V1", "V2", "V3", "D4"])
        self.drive("Home", ["D4", "V3", "V2", "V1", "Home"])
        self.assertEqual(self.stack.collisions, 0)

    def test_2_bad_goals_name_the_culprit(self):
        for goal, start, words in (("Garage7", "", ["unknown goal", "Garage7"]),
                                   ("D5", "Cellar", ["unknown start", "Cellar"]),
                                   ("U", "", ["'U'"])):
            state, result, _ = self.stack.navigate(goal, start)
            self.assertEqual(state, GoalStatus.ABORTED, goal)
            self.assertFalse(result.success)
            for w in words:
                self.assertIn(w, result.message)
            plan = self.stack.plan(start or "Home", goal)
            self.assertFalse(plan.success)
            for w in words:
                self.assertIn(w, plan.message)

    def test_3_cancel_mid_route_stops_the_robot(self):
        started = []
        self.stack.nav.send_goal(NavigateGoal(goal="D7"), feedback_cb=lambda f: started.append(f.progress))
        wait_until(lambda: started and started[-1] > 0.3, what="the drive to be under way")
        cancel_at = rospy.Time.now().to_sec()
        self.stack.nav.cancel_goal()
        wait_until(lambda: self.stack.nav.get_state() == GoalStatus.PREEMPTED, 30, "the goal to be preempted")
        self.assertIn("cancel", result_of(self.stack.nav).message)
        # The planner stops the robot through the follower (an empty path). At real_time_factor 0 the simulator
        # runs in lockstep with the follower alone, so the sim time the cancel takes to reach the follower is wall
        # latency times the speed-up (this client's clock can lag the simulator's by tenths of a second); from
        # the follower on, lockstep bounds it: its stop command is on the wire before its status says idle.
        # (Statuses during the drive all have a path; the half second allows for the follower's clock lagging this
        # client's, which it does not in practice.)
        stopped = lambda: [e for e in self.stack.follower_log if e[0] >= cancel_at - 0.5 and e[2] == 0]  # noqa: E731
        wait_until(stopped, 30, "the follower to report the empty path")
        heard_at = stopped()[0][0]
        self.assertIsNone(self.stack.moving_after(heard_at + 0.5, heard_at + 2.0),
                          "0.5 s (sim) after the follower had the empty path")

    def test_4_plan_agrees_with_plan_route_on_every_pair(self):
        # This workspace's, whatever its layout; found once (rosrun would crawl the packages on each of 64 calls).
        tool = roslib.packages.find_node("lifelong_nav", "plan_route")[:1]
        self.assertTrue(tool, "plan_route not found in the lifelong_nav package")
        starts = ["Home"] + [n for n, v in self.nodes.items() if v["kind"] == "destination"]
        goals = starts[1:]
        pairs = 0
        for s in starts:
            for g in goals:
                if s == g:
                    continue
                plan = self.stack.plan(s, g)
                out = subprocess.run(tool + ["--map", self.map_path, "--model", self.model, "--start", s, "--goal", g],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
                self.assertTrue(out.stdout.strip(), "plan_route %s %s exited %d: %s" % (s, g, out.returncode, out.stderr))
                ref = json.loads(out.stdout.strip().splitlines()[-1])
                self.assertEqual(plan.success, ref["success"], (s, g))
                self.assertEqual(list(plan.node_path), ref["node_path"] if ref["success"] else [], (s, g))
                if ref["success"]:
                    pts = [[p.pose.position.x, p.pose.position.y] for p in plan.path.poses]
                    self.assertEqual(len(pts), len(ref["poses"]), (s, g))
                    for a, b in zip(pts, ref["poses"]):
                        self.assertAlmostEqual(a[0], b[0], places=9)
                        self.assertAlmostEqual(a[1], b[1], places=9)
                pairs += 1
        self.assertEqual(pairs, 64)  # (1 + 8 destinations) x 8 goals, minus start == goal


    def test_5_a_pose_clicked_in_rviz_goes_to_its_nearest_node_then_to_the_pose(self):
        from geometry_msgs.msg import PoseStamped
        pub = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
        wait_until(lambda: pub.get_num_connections() > 0, 30, "dqn_planner to subscribe to move_base_simple/goal")
        contacts = self.stack.collisions
        click = PoseStamped()
        click.header.frame_id = "map"
        click.pose.position.x = self.nodes["D5"]["x"] + 0.4  # near D5, not on it
        click.pose.position.y = self.nodes["D5"]["y"] - 0.3
        click.pose.orientation.w = 1.0  # facing +x
        passed = len(self.stack.node_log)
        pub.publish(click)
        # current_node turns D5 within the node tolerance (0.3 m) on the way: the route ends at D5, the nearest node.
        wait_until(lambda: "D5" in self.stack.node_log[passed:], what="the robot at D5")

        def at_the_pose():
            e = self.stack.odom_log[-1]
            return e[3] < 1e-3 and math.hypot(e[1] - click.pose.position.x, e[2] - click.pose.position.y) < \
                ARRIVAL_TOLERANCE and abs(math.remainder(e[4], 2 * math.pi)) < 0.15
        wait_until(at_the_pose, 60, "the robot at rest within %.2f m of the clicked pose, facing +x" % ARRIVAL_TOLERANCE)
        self.assertEqual(self.stack.collisions, contacts)

    def test_6_a_goal_of_the_node_just_left_drives_back_to_it(self):
        state, result, _ = self.stack.navigate("Home")
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        fb = []
        self.stack.nav.send_goal(NavigateGoal(goal="D1"), feedback_cb=fb.append)
        # Off Home, on the first leg: Home is still the last node passed.
        wait_until(lambda: fb and fb[-1].progress > 0.1 and fb[-1].next_node == "V1", what="the robot off Home")
        self.stack.nav.cancel_goal()
        wait_until(lambda: self.stack.nav.get_state() == GoalStatus.PREEMPTED, 30, "the goal to be preempted")
        x, y = self.stack.position()
        self.assertGreater(math.hypot(x - self.nodes["Home"]["x"], y - self.nodes["Home"]["y"]), 0.3)
        state, result, _ = self.stack.navigate("Home")
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        self.assertIn("back to Home", result.message)
        x, y = self.stack.position()
        self.assertLess(math.hypot(x - self.nodes["Home"]["x"], y - self.nodes["Home"]["y"]), ARRIVAL_TOLERANCE)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_navigate_rostest", PlannerNavigate, sys.argv)

#!/usr/bin/python3
"""rostest of blocked corridors (test/planner_blocked.test, docs/lifelong.md "Blocked corridors") on house_loop: a box
across the hall X1 - X4 while the robot drives there ends in one goal that arrives by the boot room (relearned by
transfer, recorded in the history, no call from outside); reopening brings the short side back; a goal sent during
a relearn is held and arrives; a box on the tree edge V2 - D3 aborts naming the edge and the goal, also on a drive
back the way the robot came; a respawned planner lists the blocked edges it had. Each test starts with no box, nothing
blocked and the robot at Home (setUp)."""
import glob
import json
import math
import os
import signal
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from planner_faults_rostest import pid_of  # noqa: E402
from stack_testing import StackClient, load_nodes, result_of, state_name, wait_until  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402
from lifelong_nav.msg import BlockedEdge, BlockedEdges, NavigateGoal  # noqa: E402
from lifelong_nav.srv import RemoveObstacle, Reopen  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m
HALL_BOX = dict(name="hall_box", x=5.55, y=0.0, size_x=0.4, size_y=1.6, yaw=0.0)   # across X1 - X4
D3_BOX = dict(name="d3_box", x=10.0, y=0.0, size_x=0.4, size_y=1.6, yaw=0.0)       # across V2 - D3
# A pose goal at D4, facing north: whether a pose off a node is driven on to depends on a fresh scan at the time of
# the goal (in lockstep on a loaded machine it may be stale, and the goal then ends at the node), the yaw does not.
HELD_POSE, HELD_YAW = (10.9, 3.5), math.pi / 2
CHANGE_RULE = ("/transfer_manager/change_options", "/transfer_manager/change_options_min_states")
D3_NEAR_BOX = dict(name="d3_near_box", x=11.45, y=0.0, size_x=0.3, size_y=1.2, yaw=0.0)


def crosses(route, a, b):
    return any({route[i], route[i + 1]} == {a, b} for i in range(len(route) - 1))


class PlannerBlocked(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_blocked_rostest")
        cls.nodes = load_nodes(rospy.get_param("~map"))
        cls.state_dir = rospy.get_param("~state_dir")
        cls.stack = StackClient()
        cls.blocked = []
        cls.markers = []
        rospy.Subscriber("/dqn_planner/blocked_edges", BlockedEdges, cls.blocked.append)
        rospy.Subscriber("/dqn_planner/topo_markers", MarkerArray, cls.markers.append)
        cls.reopen = rospy.ServiceProxy("/dqn_planner/reopen", Reopen)
        cls.remove = rospy.ServiceProxy("/tb3_sim/remove_obstacle", RemoveObstacle)
        wait_until(lambda: cls.blocked, 60, "dqn_planner/blocked_edges (latched)")
        cls.change_rule = [rospy.get_param(name) for name in CHANGE_RULE]

    def setUp(self):
        # Every test starts from the same place: no box, nothing blocked (a reopen relearns the whole map), the robot
        # at Home; whatever an earlier test left, passed or not.
        rospy.wait_for_service("/tb3_sim/remove_obstacle", 30.0)
        for box in (HALL_BOX, D3_BOX, D3_NEAR_BOX):
            self.remove(name=box["name"])  # fails harmlessly where there is no such box
        if self.edges():
            self.assertTrue(self.reopen(**{"from_node": "", "to_node": ""}).success)
        wait_until(lambda: not self.edges(), 120, "nothing blocked before the test")
        self.stack.back_to("Home", (self.nodes["Home"]["x"], self.nodes["Home"]["y"]), ARRIVAL_TOLERANCE)

    def tearDown(self):
        for name, value in zip(CHANGE_RULE, self.change_rule):
            rospy.set_param(name, value)

    def block_the_hall_on_the_way_to_d3(self):
        """Home -> D3 with the box put across the hall X1-X4 while the robot drives towards it: (state, result,
        feedback) of the goal."""
        plan = self.stack.plan("Home", "D3")
        self.assertEqual(list(plan.node_path), ["Home", "V1", "X1", "X4", "V2", "D3"], plan.message)
        added = []

        def box_once_driving(f):
            # The box goes across the hall while the robot drives towards it (on the leg to V1 or X1).
            if not added and f.next_node in ("V1", "X1"):
                added.append(self.stack.add_obstacle(**HALL_BOX))

        state, result, feedback = self.go("D3", box_once_driving)
        self.assertTrue(added and added[0].success, "the box was placed while driving")
        return state, result, feedback

    def edges(self):
        return {(e.from_node, e.to_node): e for e in self.blocked[-1].edges} if self.blocked else {}

    def add_box(self, box):
        r = self.stack.add_obstacle(**box)
        self.assertTrue(r.success, r.message)

    def remove_box(self, name):
        rospy.wait_for_service("/tb3_sim/remove_obstacle", 30.0)
        self.assertTrue(self.remove(name=name).success)

    def go(self, goal, on_feedback=None, timeout=300.0):
        """Send a goal; `on_feedback(f)` may act while it runs. (state, result, feedback list)."""
        return self.stack.navigate(goal, timeout=timeout, on_feedback=on_feedback)

    def assert_at(self, goal):
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3, what="the robot to stand still")
        x, y = self.stack.position()
        d = math.hypot(x - self.nodes[goal]["x"], y - self.nodes[goal]["y"])
        self.assertLess(d, ARRIVAL_TOLERANCE, "stopped %.3f m from %s" % (d, goal))

    def test_1_blocked_hall_is_relearned_and_driven_around(self):
        contacts = self.stack.collisions
        pattern = os.path.join(self.state_dir, "history", "*_house_loop_blocked_X1_X4", "summary.json")
        before = set(glob.glob(pattern))
        state, result, feedback = self.block_the_hall_on_the_way_to_d3()
        self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s" % (state_name(state), result.message))
        self.assertIn("detour around blocked X1-X4", result.message)
        route = list(result.node_path)
        self.assertFalse(crosses(route, "X1", "X4"), route)
        self.assertTrue(crosses(route, "X2", "X3"), "by the boot room: %s" % route)
        self.assert_at("D3")
        self.assertEqual(self.stack.collisions, contacts, "contacts while driving")
        statuses = [f.status for f in feedback if f.status]
        self.assertTrue(any("blocked X1-X4" in s and "relearning" in s for s in statuses), statuses)
        # What is blocked now: X1-X4, learned (the served map is cut there), with where and when it was found.
        wait_until(lambda: ("X1", "X4") in self.edges() and self.edges()[("X1", "X4")].state == BlockedEdge.CUT, 30,
                   "X1-X4 listed as cut")
        e = self.edges()[("X1", "X4")]
        self.assertTrue(4.5 < e.pose.x < 5.55 and abs(e.pose.y) < 0.3, "found at (%.2f, %.2f)" % (e.pose.x, e.pose.y))
        self.assertLess(e.obstacle_range, 0.5)
        self.assertGreater(e.stamp.to_sec(), 0.0)
        self.assertTrue(any(m.ns == "blocked" and len(m.points) == 2 for m in self.markers[-1].markers),
                        "the markers draw the blocked edge")
        # The next plan past the same spot avoids it.
        plan = self.stack.plan("Home", "D3")
        self.assertTrue(plan.success, plan.message)
        self.assertFalse(crosses(list(plan.node_path), "X1", "X4"), list(plan.node_path))
        # The change is in the history as one of its own, with the curves of the transfer.
        # The manager writes the record after the planner has swapped the model in, so wait for it.
        wait_until(lambda: set(glob.glob(pattern)) - before, 60, "the history record of blocked X1-X4")
        folders = [os.path.dirname(p) for p in set(glob.glob(pattern)) - before]
        self.assertEqual(len(folders), 1, os.listdir(os.path.join(self.state_dir, "history")))
        with open(os.path.join(folders[0], "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual(summary["change"], "blocked X1-X4")
        self.assertEqual(summary["variant"], "beta-decay")
        self.assertTrue(summary["swapped"])
        for name in ("episodes.csv", "evaluations.csv", "curves.png"):
            self.assertTrue(os.path.getsize(os.path.join(folders[0], name)) > 0, name)

    def test_2_reopen_brings_the_short_side_back(self):
        state, result, _ = self.block_the_hall_on_the_way_to_d3()
        self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s" % (state_name(state), result.message))
        wait_until(lambda: ("X1", "X4") in self.edges() and self.edges()[("X1", "X4")].state == BlockedEdge.CUT, 30,
                   "X1-X4 listed as cut")
        self.remove_box("hall_box")
        r = self.reopen(**{"from_node": "X4", "to_node": "X1"})
        self.assertTrue(r.success, r.message)
        self.assertIn("relearning", r.message)
        wait_until(lambda: not self.edges(), 120, "blocked_edges empty after the relearn")
        wait_until(lambda: crosses(list(self.stack.plan("Home", "D3").node_path), "X1", "X4"), 60,
                   "the plan to D3 by the hall again")
        self.assertFalse(self.reopen(**{"from_node": "X1", "to_node": "X4"}).success, "nothing is blocked any more")
        contacts = self.stack.collisions
        state, result, _ = self.go("Home")
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        self.assertTrue(crosses(list(result.node_path), "X4", "X1"), list(result.node_path))
        self.assert_at("Home")
        self.assertEqual(self.stack.collisions, contacts)

    def test_3_a_goal_sent_during_the_relearn_is_held_and_arrives(self):
        contacts = self.stack.collisions
        # A relearn of house_loop stops at 100 % optimal after about 600 episodes, 1-2 s of wall time: too short to be
        # sure the second goal reaches the planner before the swap. This one runs a fixed 20000 episodes (the manager
        # reads ~change_options at every change); tearDown puts the rule back.
        rospy.set_param(CHANGE_RULE[0], ["stop-when-optimal=0", "episodes=20000"])
        rospy.set_param(CHANGE_RULE[1], 0)
        self.add_box(HALL_BOX)
        first, held = [], []
        self.stack.nav.send_goal(NavigateGoal(goal="D3"), feedback_cb=first.append)
        # The moment the relearn starts, another goal across the hall replaces the first: a pose at D4 facing north,
        # which the detour must still end at, turned to its yaw.
        wait_until(lambda: any("relearning" in f.status for f in first), 240, "the relearn to start")
        target = PoseStamped()
        target.header.frame_id = "map"
        target.pose.position.x, target.pose.position.y = HELD_POSE
        target.pose.orientation.z, target.pose.orientation.w = math.sin(HELD_YAW / 2), math.cos(HELD_YAW / 2)
        self.stack.nav.send_goal(NavigateGoal(use_pose=True, pose=target), feedback_cb=held.append)
        wait_until(lambda: self.stack.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), 240,
                   "the held goal D4")
        result = result_of(self.stack.nav)
        self.stack.ended_at = self.stack.nav.gh.comm_state_machine.latest_result.header.stamp.to_sec()
        self.assertEqual(self.stack.nav.get_state(), GoalStatus.SUCCEEDED, result.message)
        self.assertTrue(any(f.status.startswith("held: the route crosses blocked X1-X4") for f in held),
                        [f.status for f in held])
        self.assertIn("detour around blocked X1-X4", result.message)
        self.assertFalse(crosses(list(result.node_path), "X1", "X4"), list(result.node_path))
        self.assertEqual(result.node_path[-1], "D4", list(result.node_path))
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3, what="the robot to stand still")
        x, y = self.stack.position()
        d = math.hypot(x - HELD_POSE[0], y - HELD_POSE[1])
        self.assertLess(d, ARRIVAL_TOLERANCE, "stopped %.3f m from the held pose: %s" % (d, result.message))
        turn = abs(math.remainder(self.stack.odom_log[-1][4] - HELD_YAW, 2.0 * math.pi))
        self.assertLess(turn, 0.3, "ended %.2f rad off the held pose's yaw (the last leg heads east, 1.57 rad off)" % turn)
        self.assertEqual(self.stack.collisions, contacts)
        self.remove_box("hall_box")
        self.assertTrue(self.reopen(**{"from_node": "", "to_node": ""}).success)
        wait_until(lambda: not self.edges(), 120, "blocked_edges empty after reopening all")

    def test_4_a_tree_edge_aborts_naming_the_edge_and_the_goal(self):
        contacts = self.stack.collisions
        self.add_box(D3_BOX)
        state, result, _ = self.go("D3")
        self.assertEqual(state, GoalStatus.ABORTED, result.message)
        self.assertIn("V2-D3", result.message)
        self.assertIn("no detour", result.message)
        self.assertIn("goal D3", result.message)
        self.assertEqual(self.edges()[("V2", "D3")].state, BlockedEdge.NO_DETOUR)
        self.assertEqual(self.stack.collisions, contacts)
        # The next goal across it is refused at once, naming it and how to reopen it.
        state, result, _ = self.go("D3")
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertIn("crosses blocked V2-D3", result.message)
        self.assertIn("reopen", result.message)
        self.remove_box("d3_box")
        self.assertTrue(self.reopen(**{"from_node": "D3", "to_node": "V2"}).success)
        wait_until(lambda: not self.edges(), 30, "blocked_edges empty")

    def test_5_a_blockage_on_a_drive_back_names_the_corridor(self):
        # Leave D3 for Home, cancel on the way to V2, then ask for D3 again: the robot drives back the way it came
        # (a retrace), and a box put behind it on that way blocks the retrace. V2-D3 has no detour: abort naming it.
        state, result, _ = self.go("D3")
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        self.stack.nav.send_goal(NavigateGoal(goal="Home"))
        wait_until(lambda: self.stack.odom_log[-1][1] < 11.0, 120, "the robot 1 m on its way from D3")
        self.stack.nav.cancel_goal()
        wait_until(lambda: self.stack.nav.get_state() == GoalStatus.PREEMPTED, 30, "the cancel")
        wait_until(lambda: self.stack.odom_log[-1][3] < 1e-3, what="the robot to stand still")
        contacts = self.stack.collisions
        self.add_box(D3_NEAR_BOX)
        state, result, _ = self.go("D3")
        self.assertEqual(state, GoalStatus.ABORTED, result.message)
        self.assertIn("V2-D3", result.message)
        self.assertIn("no detour", result.message)
        self.assertEqual(self.stack.collisions, contacts)
        self.remove_box("d3_near_box")

    def test_6_a_respawned_planner_keeps_the_blocked_edges(self):
        state, result, _ = self.block_the_hall_on_the_way_to_d3()
        self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s" % (state_name(state), result.message))
        wait_until(lambda: ("X1", "X4") in self.edges() and self.edges()[("X1", "X4")].state == BlockedEdge.CUT, 30,
                   "X1-X4 listed as cut")
        pid = pid_of("/dqn_planner")
        self.assertIsNotNone(pid)
        seen = len(self.blocked)
        os.kill(pid, signal.SIGKILL)
        # The respawned planner serves the relearned model again (the served record) and lists X1-X4 as before.
        wait_until(lambda: pid_of("/dqn_planner") not in (None, pid), 60, "dqn_planner to respawn")
        wait_until(lambda: len(self.blocked) > seen, 60, "blocked_edges from the respawned planner")
        edges = {(e.from_node, e.to_node): e for e in self.blocked[-1].edges}
        self.assertIn(("X1", "X4"), edges, list(edges))
        self.assertEqual(edges[("X1", "X4")].state, BlockedEdge.CUT)
        rospy.wait_for_service("/dqn_planner/plan", 30.0)
        plan = self.stack.plan("Home", "D3")
        self.assertTrue(plan.success, plan.message)
        self.assertFalse(crosses(list(plan.node_path), "X1", "X4"), list(plan.node_path))
        self.remove_box("hall_box")


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_blocked_rostest", PlannerBlocked)

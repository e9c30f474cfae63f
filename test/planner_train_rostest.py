#!/usr/bin/python3
"""rostest of the planner's train action beside navigation (test/planner_train.test)."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes, result_of, state_name, wait_until  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from lifelong_nav.msg import TrainGoal  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m
# A long run: the paper profile on the house for many episodes (tens of seconds), so that a drive fits inside it.
LONG = dict(map="", profile="paper", episodes=400000, seed=3)


class PlannerTrain(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_train_rostest")
        cls.nodes = load_nodes(rospy.get_param("~map"))
        cls.stack = StackClient()

    def test_1_a_goal_during_training_is_served_and_arrives(self):
        feedback = []
        contacts = self.stack.collisions
        self.stack.train_client.send_goal(TrainGoal(**LONG), feedback_cb=feedback.append)
        wait_until(lambda: feedback, what="train feedback")
        state, result, _ = self.stack.navigate("D5")
        self.assertEqual(state, GoalStatus.SUCCEEDED, "%s: %s" % (state_name(state), result and result.message))
        x, y = self.stack.position()
        self.assertLess(math.hypot(x - self.nodes["D5"]["x"], y - self.nodes["D5"]["y"]), ARRIVAL_TOLERANCE)
        self.assertEqual(self.stack.collisions, contacts)
        self.assertEqual(self.stack.train_client.get_state(), GoalStatus.ACTIVE, "training ended before the drive did")
        self.assertTrue(all(f.episodes == LONG["episodes"] for f in feedback))
        self.assertTrue(all(f.episode % 50 == 0 for f in feedback))
        plan = self.stack.plan("", "Home")  # the plan service answers too, from the robot's node
        self.assertTrue(plan.success, plan.message)
        self.assertEqual(list(plan.node_path)[0], "D5")

    def test_2_cancel_leaves_the_served_model(self):
        routes = {g: list(self.stack.plan("Home", g).node_path) for g in ("D1", "D5", "D8")}
        served = self.stack.served_map
        if self.stack.train_client.get_state() != GoalStatus.ACTIVE:
            self.stack.train(wait=False, **LONG)
            wait_until(lambda: self.stack.train_client.get_state() == GoalStatus.ACTIVE, what="an active train goal")
        self.stack.train_client.cancel_goal()
        wait_until(lambda: self.stack.train_client.get_state() == GoalStatus.PREEMPTED, what="the cancel")
        result = result_of(self.stack.train_client)
        self.assertFalse(result.swapped)
        self.assertIn("unchanged", result.message)
        self.assertEqual(self.stack.served_map, served)
        self.assertEqual({g: list(self.stack.plan("Home", g).node_path) for g in routes}, routes)

    def test_3_a_finished_run_reports_and_swaps(self):
        state, result = self.stack.train(map="house", profile="fast", seed=7)
        self.assertEqual(state, GoalStatus.SUCCEEDED, "%s %s" % (state_name(state), result.message))
        self.assertTrue(result.success)
        self.assertEqual(result.test_success_rate, 1.0)
        self.assertEqual(result.served_success_rate, 1.0)
        self.assertTrue(result.swapped)  # ties swap: at least as good
        self.assertTrue(os.path.getsize(result.model_path) > 0)
        self.assertTrue(os.path.getsize(result.episodes_csv) > 0)
        bad_state, bad = self.stack.train(map="../../etc/passwd")
        self.assertEqual(bad_state, GoalStatus.ABORTED)
        self.assertIn("leaves the maps folder", bad.message)
        bad_state, bad = self.stack.train(map="", options=["turbo=1"])
        self.assertEqual(bad_state, GoalStatus.ABORTED)
        self.assertIn("turbo", bad.message)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_train_rostest", PlannerTrain, sys.argv)

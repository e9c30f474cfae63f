#!/usr/bin/python3
"""rostest of hostile train and update_map requests (test/planner_hostile.test, test/hostile/requests.yaml)."""
import hashlib
import os
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import state_name, wait_until  # noqa: E402

import actionlib  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402
import yaml  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from lifelong_nav.msg import TrainAction, TrainGoal  # noqa: E402
from lifelong_nav.srv import UpdateMap  # noqa: E402
from std_msgs.msg import String  # noqa: E402

CANCEL_WALL_S = 1.0  # docs/ros_api.md, "Bounded work"
REFUSAL_WALL_S = 5.0
LONG = dict(map="", profile="paper", episodes=400000, seed=3)  # tens of seconds of training at least


def chain_text(nodes, name=None):
    lines = ["name: %s" % (name or "chain%d" % nodes), "nodes:", "  - {name: Home, kind: home, x: 0.0, y: 0.0}"]
    parent = "Home"
    for i in range(1, nodes):
        child = "D" if i + 1 == nodes else "W%d" % i
        lines.append("  - {name: %s, kind: %s, x: %d.0, y: 0.0, parent: %s, branch: forward}"
                     % (child, "destination" if child == "D" else "waypoint", i, parent))
        parent = child
    return "\n".join(lines) + "\n"


def tree_digest(folder):
    """sha256 of every file under `folder` by relative path: what a refused request must leave as it was."""
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, folder)] = hashlib.sha256(fh.read()).hexdigest()
    return out


class PlannerHostile(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_hostile_rostest")
        cls.state = rospy.get_param("~state_dir")
        with open(rospy.get_param("~requests")) as f:
            cls.requests = yaml.safe_load(f)
        cls.served = []
        rospy.Subscriber("/dqn_planner/served_map", String, lambda m: cls.served.append(m.data), queue_size=10)
        cls.train = actionlib.SimpleActionClient("/dqn_planner/train", TrainAction)
        wait_until(lambda: cls.train.wait_for_server(rospy.Duration(0.5)), what="dqn_planner/train")
        wait_until(lambda: cls.served, what="dqn_planner/served_map")
        rospy.wait_for_service("/transfer_manager/update_map", 60.0)
        cls.update = rospy.ServiceProxy("/transfer_manager/update_map", UpdateMap)
        cls.maps = os.path.join(cls.state, "maps")
        os.makedirs(cls.maps, exist_ok=True)

    def fill(self, value):
        if isinstance(value, str) and value.startswith("{chain "):
            words = value.strip("{}").split()
            if words[-1] == "text":
                return chain_text(int(words[1]), name="bigmap")
            path = os.path.join(self.maps, "chain%s.yaml" % words[1])
            with open(path, "w") as f:
                f.write(chain_text(int(words[1])))
            return path
        return value

    def send(self, **goal):
        """Send a train goal and wait for its end; (state, result, wall seconds)."""
        t0 = time.time()
        self.train.send_goal(TrainGoal(**goal))
        wait_until(lambda: self.train.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), 120.0,
                   "the train goal %s" % goal)
        wait_until(lambda: self.train.get_result() is not None, 10.0, "its result")
        return self.train.get_state(), self.train.get_result(), time.time() - t0

    def test_hostile_train_goals_are_refused_quickly_and_change_nothing(self):
        before, served = tree_digest(self.state), self.served[-1]
        for case in self.requests["train"]:
            goal = {k: self.fill(v) for k, v in case["goal"].items()}
            state, result, wall = self.send(**goal)
            self.assertEqual(state, GoalStatus.ABORTED, "%s: %s %s" % (goal, state_name(state), result.message))
            self.assertFalse(result.swapped, goal)
            self.assertLess(wall, REFUSAL_WALL_S, "%s took %.1f s" % (goal, wall))
            for w in case["words"]:
                self.assertIn(w, result.message, goal)
        after = tree_digest(self.state)
        self.assertEqual({k: v for k, v in after.items() if not k.startswith("maps/chain")},
                         {k: v for k, v in before.items() if not k.startswith("maps/chain")})
        self.assertEqual(self.served[-1], served)

    def test_a_cancel_is_honoured_within_a_second(self):
        self.train.send_goal(TrainGoal(**LONG))
        wait_until(lambda: self.train.get_state() == GoalStatus.ACTIVE, 60.0, "an active train goal")
        t0 = time.time()
        self.train.cancel_goal()
        wait_until(lambda: self.train.get_state() == GoalStatus.PREEMPTED, 10.0, "the cancel")
        self.assertLess(time.time() - t0, CANCEL_WALL_S)
        # The next goal runs once the stopped job has ended: a refusal comes back within its bound plus that.
        state, result, _ = self.send(options=["replay=1000000000"])
        self.assertEqual(state, GoalStatus.ABORTED, result.message)

    def test_one_episode_onto_another_map_is_not_swapped(self):
        served = self.served[-1]
        state, result, _ = self.send(map="hospital", episodes=1)
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        self.assertFalse(result.swapped, result.message)
        self.assertIn("swap floor", result.message)
        self.assertEqual(self.served[-1], served)

    def test_hostile_update_map_requests_change_no_file(self):
        before, served = tree_digest(self.state), self.served[-1]
        for case in self.requests["update_map"]:
            req = {k: self.fill(v) for k, v in case["request"].items()}
            t0 = time.time()
            r = self.update(**req)
            self.assertFalse(r.success, r.message)
            self.assertFalse(r.swapped, r.message)
            self.assertLess(time.time() - t0, REFUSAL_WALL_S + 30.0, r.message)  # beta0 of a large map included
            for w in case["words"]:
                self.assertIn(w, r.message, str(req)[:200])
        after = tree_digest(self.state)
        self.assertEqual({k: v for k, v in after.items() if not k.startswith("maps/chain")},
                         {k: v for k, v in before.items() if not k.startswith("maps/chain")})
        self.assertEqual(self.served[-1], served)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_hostile_rostest", PlannerHostile, sys.argv)

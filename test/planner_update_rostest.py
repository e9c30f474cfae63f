#!/usr/bin/python3
"""rostest of a map change through the stack (test/planner_update.test)."""
import json
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import StackClient, load_nodes, state_name  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
import yaml  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402

ARRIVAL_TOLERANCE = 0.1  # m

MAP_WITH_U = """name: sneaky
nodes:
  - {name: Home, kind: home, x: 0.0, y: 0.0}
  - {name: U, kind: destination, x: 1.0, y: 0.0, parent: Home, branch: forward}
"""


class PlannerUpdate(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("planner_update_rostest")
        cls.nodes = load_nodes(rospy.get_param("~map"))
        with open(rospy.get_param("~obstacle_world")) as f:
            cls.cuboid = [b for b in yaml.safe_load(f)["obstacles"] if b["name"] == "cuboid"][0]
        cls.stack = StackClient()

    def routes(self):
        """The served model's node paths from Home to every destination (what would be driven)."""
        return {g: list(self.stack.plan("Home", g).node_path) for g in ("D1", "D4", "D5", "D8")}

    def test_1_hostile_requests_change_nothing(self):
        served, before = self.stack.served_map, self.routes()
        cases = [
            (dict(map_name="../x"), "../x"),
            (dict(map_name="/etc/passwd"), "/etc/passwd"),
            (dict(map_name="no_such_map"), "no_such_map"),
            (dict(yaml_text="name: [unclosed"), "yaml"),
            (dict(yaml_text="nodes: " + "x" * (2 << 20)), "bytes"),
            (dict(yaml_text=MAP_WITH_U), "'U'"),
            (dict(map_name="house_obstacle", yaml_text="name: x"), "exactly one"),
            (dict(), "exactly one"),
        ]
        for req, word in cases:
            r = self.stack.update_map(**req)
            self.assertFalse(r.success, req)
            self.assertFalse(r.swapped, req)
            self.assertIn(word.lower(), r.message.lower(), (req, r.message))
        self.assertEqual(self.stack.served_map, served)
        self.assertEqual(self.routes(), before)

    def test_2_blocked_then_update_map_then_around(self):
        c = self.cuboid
        self.assertTrue(self.stack.add_obstacle(name="cuboid", x=c["x"], y=c["y"], size_x=c["size_x"],
                                                size_y=c["size_y"], yaw=c.get("yaw", 0.0)).success)
        contacts = self.stack.collisions
        state, result, _ = self.stack.navigate("D5")
        self.assertEqual(state, GoalStatus.ABORTED, state_name(state))
        self.assertIn("blocked between V1 and V2", result.message)
        self.assertEqual(self.stack.collisions, contacts, "the blocked robot touched the cuboid")

        r = self.stack.update_map(map_name="house_obstacle")
        self.assertTrue(r.success, r.message)
        self.assertTrue(r.swapped, r.message)
        self.assertAlmostEqual(r.beta0, 15.0 / 19.0, places=9)
        self.assertEqual(r.test_success_rate, 1.0)
        self.assertTrue(self.stack.served_map.endswith("house_obstacle.yaml"), self.stack.served_map)

        state, result, _ = self.stack.navigate("D5")
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        path = list(result.node_path)
        for x in ("X1", "X2", "X3", "X4"):
            self.assertIn(x, path)
        self.assertEqual(path[-1], "D5")
        px, py = self.stack.position()
        d5 = self.nodes["D5"]
        self.assertLess(math.hypot(px - d5["x"], py - d5["y"]), ARRIVAL_TOLERANCE)
        self.assertEqual(self.stack.collisions, contacts)

        # The lifelong record of the change.
        history = rospy.get_param("~history_dir")
        folders = sorted(d for d in os.listdir(history) if d.endswith("_house_obstacle"))
        self.assertTrue(folders, os.listdir(history))
        folder = os.path.join(history, folders[-1])
        for f in ("episodes.csv", "evaluations.csv", "curves.png", "summary.json"):
            self.assertTrue(os.path.getsize(os.path.join(folder, f)) > 0, f)
        with open(os.path.join(folder, "summary.json")) as f:
            summary = json.load(f)
        self.assertTrue(summary["swapped"])
        self.assertTrue(summary["source_map_file"].endswith("house.yaml"), summary)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "planner_update_rostest", PlannerUpdate, sys.argv)

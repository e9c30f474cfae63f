#!/usr/bin/python3
"""rostest for the demo's drive glue (test/demo_drive.test): plan_route -> demo_drive -> path_follower_node
-> tb3_sim_node, as tools/demo.sh uses them.

1. The BFS oracle's route Home -> D2 of the house, driven with --reset: exit 0, the JSON says ARRIVED within
   0.1 m of D2 with zero contacts, and the odometry CSV runs from Home to D2.
2. demo_drive --add-obstacle cuboid --world house_obstacle_world.yaml adds the cuboid to the running simulator.
3. The old route Home -> D3 (straight through the cuboid): exit 1 and the JSON says BLOCKED, not arrived.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

PKG = "lifelong_nav"


def tool(name):
    """A built C++ tool: from LN_BUILD_DIR (tools/run_tests.py sets it) or through rosrun."""
    build = os.environ.get("LN_BUILD_DIR")
    if build:
        path = os.path.join(build, "devel", "lib", PKG, name)
        if os.access(path, os.X_OK):
            return [path]
    return ["rosrun", PKG, name]


def demo_drive():
    here = os.path.dirname(os.path.realpath(__file__))
    return ["/usr/bin/python3", os.path.join(here, "..", "scripts", "demo_drive")]


class DemoDriveTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("demo_drive_rostest")
        cls.maps = rospy.get_param("~maps")
        cls.tmp = tempfile.mkdtemp(prefix="demo_drive_rostest_")

    def plan(self, start, goal):
        p = subprocess.run(tool("plan_route") + ["--map", os.path.join(self.maps, "house.yaml"), "--oracle",
                                                 "--start", start, "--goal", goal],
                           capture_output=True, text=True, timeout=30, stdin=subprocess.DEVNULL)
        self.assertEqual(p.returncode, 0, p.stderr)
        path = os.path.join(self.tmp, "route_%s_%s.json" % (start, goal))
        with open(path, "w") as f:
            f.write(p.stdout)
        return path, json.loads(p.stdout.strip().splitlines()[-1])

    def drive(self, *args):
        p = subprocess.run(demo_drive() + list(args), capture_output=True, text=True, timeout=120,
                           stdin=subprocess.DEVNULL)
        return p.returncode, p.stdout, p.stderr

    def test_1_drives_the_oracle_route_home_to_d2(self):
        route, planned = self.plan("Home", "D2")
        self.assertEqual(planned["node_path"], ["Home", "V1", "D2"])
        out, odom = os.path.join(self.tmp, "d2.json"), os.path.join(self.tmp, "d2.csv")
        rc, stdout, err = self.drive("--poses", route, "--reset", "--out", out, "--odom-csv", odom)
        self.assertEqual(rc, 0, err)
        with open(out) as f:
            r = json.load(f)
        self.assertEqual(r, json.loads(stdout.strip().splitlines()[-1]))
        self.assertTrue(r["success"])
        self.assertEqual(r["outcome"], "arrived")
        self.assertLess(r["final_distance_m"], 0.1)
        self.assertEqual(r["contacts"], 0)
        self.assertEqual(r["goal"], "D2")
        self.assertGreater(r["sim_time_s"], r["path_length_m"] / 0.22)  # sim time, at most TurtleBot3 speed
        with open(odom) as f:
            rows = list(csv.DictReader(f))
        self.assertGreater(len(rows), 10)
        first, last = rows[0], rows[-1]
        self.assertLess(math.hypot(float(first["x"]), float(first["y"])), 0.02)  # starts at Home (0, 0)
        self.assertLess(math.hypot(float(last["x"]) - 3.0, float(last["y"]) + 2.3), 0.1)  # ends at D2

    def test_2_adds_the_cuboid(self):
        rc, stdout, err = self.drive("--add-obstacle", "cuboid", "--world",
                                     os.path.join(self.maps, "house_obstacle_world.yaml"))
        self.assertEqual(rc, 0, err)
        r = json.loads(stdout.strip().splitlines()[-1])
        self.assertEqual((r["obstacle"], r["x"], r["y"]), ("cuboid", 5.5, 0.0))

    def test_3_the_old_route_through_the_cuboid_fails_loudly(self):
        route, planned = self.plan("Home", "D3")
        self.assertIn("V2", planned["node_path"])
        out = os.path.join(self.tmp, "d3.json")
        rc, stdout, err = self.drive("--poses", route, "--reset", "--out", out, "--timeout", "100")
        self.assertEqual(rc, 1, err)
        with open(out) as f:
            r = json.load(f)
        self.assertFalse(r["success"])
        self.assertFalse(r["arrived"])
        self.assertEqual(r["outcome"], "blocked", r)
        self.assertLess(r["final_pose"][0], 5.5)  # stopped in front of the cuboid
        self.assertIn("FAILED", err)


if __name__ == "__main__":
    # Always write the JUnit XML (rostest.rosrun skips it under --text, and tools/run_tests.py reads it).
    rostest.rosrun(PKG, "demo_drive_rostest", DemoDriveTest, [a for a in sys.argv if a != "--text"])

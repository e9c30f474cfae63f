#!/usr/bin/python3
"""rostest of tb3_sim_node on wall time (test/tb3_sim_wall.test): with /use_sim_time false, odometry is stamped with
the wall clock and nothing is published on /clock; a second simulator asked for real_time_factor 2 refuses to start
and says why."""
import os
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import wait_until  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402


class SimWall(unittest.TestCase):
    def test_wall_stamps_no_clock_and_refusal(self):
        rospy.init_node("tb3_sim_wall_rostest")
        odom, clock = [], []
        rospy.Subscriber("/odom", Odometry, lambda m: odom.append((m.header.stamp.to_sec(), time.time())), queue_size=50)
        rospy.Subscriber("/clock", Clock, clock.append, queue_size=5)
        wait_until(lambda: len(odom) > 20, 30, "odometry")
        time.sleep(1.0)
        skew = max(abs(stamp - wall) for stamp, wall in odom[5:])
        self.assertLess(skew, 0.5, "odom stamps differ from the wall clock by up to %.3f s" % skew)
        self.assertEqual(clock, [], "a /clock message on wall time")
        node = subprocess.run(
            ["rosrun", "lifelong_nav", "tb3_sim_node", "__name:=tb3_sim_fast", "_world:=" + rospy.get_param("~world"),
             "_real_time_factor:=2"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
            timeout=60)
        self.assertNotEqual(node.returncode, 0)
        self.assertIn("real_time_factor 1", node.stdout)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "tb3_sim_wall_rostest", SimWall, sys.argv)

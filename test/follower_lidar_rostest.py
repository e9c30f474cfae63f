#!/usr/bin/python3
"""rostest of the follower's reading of the lidar (test/follower_lidar.test).

The simulator's scanner faces backwards on the base (tf's base_scan says so); this test relays /scan to the
follower's /follower_scan and can blank the beams ahead or stop relaying."""
import math
import os
import sys
import threading
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stack_testing  # noqa: E402,F401 -- lets the lifelong_nav package span the devel space's messages

import rospy  # noqa: E402
import rostest  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402
from lifelong_nav.msg import FollowerStatus  # noqa: E402
from nav_msgs.msg import Odometry, Path  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402
from std_msgs.msg import UInt32  # noqa: E402

WALL_X = 1.0  # m, the near face of wall_ahead.yaml's wall
SCAN_TIMEOUT = 0.5  # s, config/path_follower.yaml
STOP_DISTANCE = 0.24  # m from the base's origin, config/path_follower.yaml
FOOTPRINT = 0.105  # m


def wait_for(predicate, timeout=30.0, what="condition"):
    deadline = time.time() + timeout
    while time.time() < deadline and not rospy.is_shutdown():
        if predicate():
            return
        time.sleep(0.01)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))


def make_path(points):
    path = Path()
    path.header.frame_id = "map"
    path.header.stamp = rospy.Time.now()
    for x, y in points:
        ps = PoseStamped()
        ps.header.frame_id = "map"
        ps.pose.position.x, ps.pose.position.y = x, y
        ps.pose.orientation.w = 1.0
        path.poses.append(ps)
    return path


class FollowerLidar(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("follower_lidar_rostest")
        cls.lidar_yaw = rospy.get_param("~lidar_yaw")
        cls.lock = threading.Lock()
        cls.relay = True  # relay scans at all
        cls.blank_ahead = False  # replace the beams within 0.7 rad of the base's heading with 0.0 / inf / NaN
        cls.last_relayed = None  # stamp of the last scan relayed, s
        cls.status = None
        cls.odom_log = []  # (stamp, x, y, speed)
        cls.collisions = None
        cls.diagnostics = {}
        cls.scan_pub = rospy.Publisher("/follower_scan", LaserScan, queue_size=5)
        cls.path_pub = rospy.Publisher("/path_follower/path", Path, queue_size=1, latch=True)
        rospy.Subscriber("/scan", LaserScan, cls._on_scan, queue_size=5)
        rospy.Subscriber("/odom", Odometry, cls._on_odom, queue_size=50)
        rospy.Subscriber("/path_follower/status", FollowerStatus, cls._on_status, queue_size=50)
        rospy.Subscriber("/tb3_sim/collisions", UInt32, cls._on_collisions)
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls._on_diagnostics, queue_size=20)
        wait_for(lambda: cls.status is not None and cls.odom_log and cls.collisions is not None
                 and cls.path_pub.get_num_connections() > 0, 30.0, "the simulator and the follower")

    @classmethod
    def _on_scan(cls, msg):
        if not cls.relay:
            return
        if cls.blank_ahead:
            ranges = list(msg.ranges)
            for i in range(len(ranges)):
                a = msg.angle_min + i * msg.angle_increment + cls.lidar_yaw  # the beam's bearing on the base
                if abs(math.remainder(a, 2.0 * math.pi)) < 0.7:
                    ranges[i] = (0.0, float("inf"), float("nan"))[i % 3]
            msg.ranges = ranges
        cls.scan_pub.publish(msg)
        cls.last_relayed = msg.header.stamp.to_sec()

    @classmethod
    def _on_odom(cls, msg):
        p = msg.pose.pose.position
        with cls.lock:
            cls.odom_log.append((msg.header.stamp.to_sec(), p.x, p.y,
                                 math.hypot(msg.twist.twist.linear.x, msg.twist.twist.angular.z)))

    @classmethod
    def _on_status(cls, msg):
        cls.status = msg

    @classmethod
    def _on_collisions(cls, msg):
        cls.collisions = msg.data

    @classmethod
    def _on_diagnostics(cls, msg):
        for s in msg.status:
            cls.diagnostics[s.name] = s

    def xy(self):
        return self.odom_log[-1][1], self.odom_log[-1][2]

    def drive(self, points):
        stamp_before = self.status.path_stamp
        self.path_pub.publish(make_path([self.xy()] + points))
        wait_for(lambda: self.status.path_stamp != stamp_before, 10.0, "the follower to take the path")

    def wait_state(self, state, timeout=60.0):
        wait_for(lambda: self.status.state == state and self.status.path_stamp.to_sec() > 0, timeout,
                 "state %d (now %s)" % (state, self.status))

    def test_1_zeros_inf_and_nan_ahead_do_not_stop_the_robot(self):
        FollowerLidar.blank_ahead = True  # read by the class-level scan callback
        try:
            self.drive([(0.5, 0.0)])
            self.wait_state(FollowerStatus.ARRIVED, 30.0)
        finally:
            FollowerLidar.blank_ahead = False
        self.assertLess(math.hypot(self.xy()[0] - 0.5, self.xy()[1]), 0.1)

    def test_2_a_silent_lidar_stops_the_robot_and_says_so(self):
        self.drive([(0.5, -1.3)])
        # Once it drives straight at speed, the lidar falls silent.
        wait_for(lambda: self.status.state == FollowerStatus.FOLLOWING and self.odom_log[-1][3] > 0.15
                 and self.xy()[1] < -0.2, 30.0, "the robot under way")
        FollowerLidar.relay = False
        try:
            wait_for(lambda: self.status.stop_reason.startswith("no scan for"), 10.0,
                     "the follower to report the silent lidar")
            last = self.last_relayed
            self.assertIn("/follower_scan", self.status.stop_reason)
            self.assertEqual(self.status.state, FollowerStatus.FOLLOWING)  # held, not dropped
            self.assertIn("no scan for", self.status.message)
            at_rest = last + SCAN_TIMEOUT + 0.2
            wait_for(lambda: self.odom_log[-1][0] > at_rest + 1.0, 30.0, "odometry past the stop")
            with self.lock:
                after = [e for e in self.odom_log if e[0] >= at_rest]
            self.assertGreater(len(after), 5)
            moving = [(round(e[0] - last, 2), round(e[3], 3)) for e in after if e[3] >= 1e-3]
            self.assertFalse(moving, "moving (s after the last scan, speed): %s" % moving)
            self.assertLess(math.hypot(after[-1][1] - after[0][1], after[-1][2] - after[0][2]), 1e-3)
            wait_for(lambda: "path_follower: scan" in self.diagnostics
                     and self.diagnostics["path_follower: scan"].level == DiagnosticStatus.ERROR, 20.0,
                     "the scan diagnostic to turn ERROR")
        finally:
            FollowerLidar.relay = True
        # Scans back: it drives on to the end.
        self.wait_state(FollowerStatus.ARRIVED, 30.0)
        self.assertEqual(self.status.stop_reason, "")
        wait_for(lambda: self.diagnostics["path_follower: scan"].level == DiagnosticStatus.OK, 20.0,
                 "the scan diagnostic back to OK")

    def test_3_the_turned_scanner_stops_the_robot_short_of_the_wall(self):
        self.drive([(0.5, -0.3), (3.0, -0.3)])  # through the wall
        self.wait_state(FollowerStatus.BLOCKED, 60.0)
        self.assertIn("obstacle", self.status.message)
        x = self.xy()[0]
        self.assertEqual(self.collisions, 0, "the robot touched the wall")
        self.assertGreater(x, WALL_X - STOP_DISTANCE - 0.05, "stopped far short of the stop distance")
        self.assertLess(x, WALL_X - FOOTPRINT - 0.02)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "follower_lidar_rostest", FollowerLidar, sys.argv)

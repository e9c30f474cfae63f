#!/usr/bin/python3
"""rostest for tb3_sim_node (test/tb3_sim.test): what a user of the simulator notices over ROS."""
import math
import pkgutil
import sys
import threading
import time
import unittest

import lifelong_nav
import rospy

# When src/ comes first on PYTHONPATH the source package hides the generated msg/srv modules of the
# devel space; let the package span both (what catkin's generated __init__.py does).
lifelong_nav.__path__ = pkgutil.extend_path(lifelong_nav.__path__, "lifelong_nav")
import rostest
import tf2_ros
from geometry_msgs.msg import Twist
from lifelong_nav.srv import AddObstacle, RemoveObstacle, ResetPose
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import UInt32
from tf2_msgs.msg import TFMessage

SIM = "/tb3_sim"
WALL_FACE_X = 1.0     # m, near face of the wall in wall_ahead.yaml
ROBOT_RADIUS = 0.105  # m
LIDAR_X = -0.032      # m, base_scan in base_footprint (TurtleBot3 Burger)


def wait_for(predicate, wall_timeout):
    """Poll predicate() until it is true or wall_timeout (s, wall clock) passes."""
    deadline = time.time() + wall_timeout
    while time.time() < deadline and not rospy.is_shutdown():
        if predicate():
            return True
        time.sleep(0.01)
    return predicate()


class Tb3SimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("tb3_sim_rostest")
        cls.lock = threading.Lock()
        cls.odom, cls.scan, cls.clock, cls.tf_stamps = [], [], [], []
        cls.counters = {}
        rospy.Subscriber("/odom", Odometry, cls._append, "odom", queue_size=1000)
        rospy.Subscriber("/scan", LaserScan, cls._append, "scan", queue_size=100)
        rospy.Subscriber("/clock", Clock, cls._append, "clock", queue_size=10000)
        rospy.Subscriber("/tf", TFMessage, cls._on_tf, queue_size=1000)
        for name in ("collisions", "dropped_commands", "clamped_commands"):
            rospy.Subscriber(SIM + "/" + name, UInt32, cls._on_counter, name)
        cls.cmd = rospy.Publisher("/cmd_vel", Twist, queue_size=10)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        for srv in ("reset_pose", "add_obstacle", "remove_obstacle"):
            rospy.wait_for_service(SIM + "/" + srv, timeout=20.0)
        cls.reset_pose = rospy.ServiceProxy(SIM + "/reset_pose", ResetPose)
        cls.add_obstacle = rospy.ServiceProxy(SIM + "/add_obstacle", AddObstacle)
        cls.remove_obstacle = rospy.ServiceProxy(SIM + "/remove_obstacle", RemoveObstacle)
        assert wait_for(lambda: cls.cmd.get_num_connections() > 0 and len(cls.odom) > 0, 20.0)

    @classmethod
    def _append(cls, msg, kind):
        with cls.lock:
            getattr(cls, kind).append(msg)

    @classmethod
    def _on_tf(cls, msg):
        with cls.lock:
            for t in msg.transforms:
                if t.header.frame_id == "odom" and t.child_frame_id == "base_footprint":
                    cls.tf_stamps.append(t.header.stamp.to_sec())

    @classmethod
    def _on_counter(cls, msg, name):
        with cls.lock:
            cls.counters[name] = msg.data

    def latest_odom(self):
        with self.lock:
            return self.odom[-1]

    def drive(self, v, w, sim_seconds):
        """Publish (v, w) at 20 Hz of sim time for sim_seconds."""
        end = rospy.Time.now().to_sec() + sim_seconds
        msg = Twist()
        msg.linear.x, msg.angular.z = v, w
        wall_deadline = time.time() + 10.0 * sim_seconds + 5.0
        while rospy.Time.now().to_sec() < end and time.time() < wall_deadline:
            self.cmd.publish(msg)
            rospy.sleep(0.05)

    def test_1_rates(self):
        """odom, tf odom->base_footprint and /clock at their rates, scan at 5 Hz, all in sim time."""
        with self.lock:
            del self.odom[:], self.scan[:], self.clock[:], self.tf_stamps[:]
        start = rospy.Time.now().to_sec()
        self.assertTrue(wait_for(lambda: rospy.Time.now().to_sec() - start >= 4.0, 20.0), "sim time does not advance")
        with self.lock:
            odom = [m.header.stamp.to_sec() for m in self.odom]
            scan = [m.header.stamp.to_sec() for m in self.scan]
            clock = [m.clock.to_sec() for m in self.clock]
            tf = list(self.tf_stamps)
        for name, stamps, rate in (("odom", odom, 50.0), ("scan", scan, 5.0), ("tf", tf, 50.0),
                                   ("/clock", clock, 200.0)):
            self.assertGreater(len(stamps), 5, name)
            span = stamps[-1] - stamps[0]
            measured = (len(stamps) - 1) / span
            self.assertAlmostEqual(measured, rate, delta=0.1 * rate, msg="%s at %.1f Hz" % (name, measured))
            self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])), name + " stamps not increasing")
        # Sim time runs at the requested real-time factor (2) give or take scheduling.
        t0, w0 = rospy.Time.now().to_sec(), time.time()
        time.sleep(2.0)
        rtf = (rospy.Time.now().to_sec() - t0) / (time.time() - w0)
        self.assertAlmostEqual(rtf, 2.0, delta=0.5)

    def test_2_scan_and_frames(self):
        """A 360-beam scan that sees the wall 1 m ahead; REP 105 frames map -> odom -> base_footprint -> base_scan."""
        with self.lock:
            scan = self.scan[-1]
        self.assertEqual(len(scan.ranges), 360)
        self.assertEqual(scan.header.frame_id, "base_scan")
        self.assertAlmostEqual(scan.range_min, 0.12, places=5)
        self.assertAlmostEqual(scan.range_max, 3.5, places=5)
        self.assertAlmostEqual(scan.angle_increment, 2 * math.pi / 360, places=5)
        self.assertAlmostEqual(scan.ranges[0], WALL_FACE_X - LIDAR_X, delta=0.01)
        self.assertTrue(math.isinf(scan.ranges[180]))
        t = self.tf_buffer.lookup_transform("map", "base_scan", rospy.Time(0), rospy.Duration(5.0))
        self.assertAlmostEqual(t.transform.translation.x, LIDAR_X, delta=1e-3)
        self.assertAlmostEqual(t.transform.translation.z, 0.182, delta=1e-3)
        odom = self.latest_odom()
        self.assertEqual(odom.header.frame_id, "odom")
        self.assertEqual(odom.child_frame_id, "base_footprint")
        self.assertGreater(odom.pose.covariance[0], 0.0)
        self.assertGreater(odom.pose.covariance[35], 0.0)

    def test_3_nan_and_out_of_range_commands(self):
        """NaN/inf commands are dropped and counted, the node keeps running; big ones are clamped."""
        x0 = self.latest_odom().pose.pose.position.x
        bad = Twist()
        bad.linear.x = float("nan")
        bad.angular.z = float("inf")
        for _ in range(10):
            self.cmd.publish(bad)
            rospy.sleep(0.05)
        self.assertTrue(wait_for(lambda: self.counters.get("dropped_commands", 0) >= 10, 10.0),
                        "dropped commands not counted: %s" % self.counters)
        n = len(self.odom)
        self.assertTrue(wait_for(lambda: len(self.odom) > n + 10, 10.0), "odom stopped after a NaN command")
        odom = self.latest_odom()
        self.assertAlmostEqual(odom.pose.pose.position.x, x0, delta=1e-3)
        self.assertTrue(all(math.isfinite(v) for v in (odom.pose.pose.position.x, odom.twist.twist.linear.x)))
        # A valid command still drives it, an excessive one is clamped to 0.22 m/s.
        self.drive(5.0, 0.0, 0.5)
        self.assertTrue(wait_for(lambda: self.counters.get("clamped_commands", 0) > 0, 5.0))
        speed = self.latest_odom().twist.twist.linear.x
        self.assertAlmostEqual(speed, 0.22, delta=0.01)

    def test_4_watchdog(self):
        """Without cmd_vel for 0.5 s the robot stops."""
        self.drive(0.1, 0.0, 0.3)
        rospy.sleep(1.0)
        odom = self.latest_odom()
        self.assertAlmostEqual(odom.twist.twist.linear.x, 0.0, delta=1e-3)
        x = odom.pose.pose.position.x
        rospy.sleep(0.5)
        self.assertAlmostEqual(self.latest_odom().pose.pose.position.x, x, delta=1e-3)

    def test_5_wall_contact(self):
        """Driving into the wall stops the robot at the wall and counts one contact on ~collisions."""
        self.assertTrue(self.reset_pose(0.0, 0.0, 0.0).success)
        self.assertTrue(wait_for(lambda: "collisions" in self.counters, 5.0))
        before = self.counters["collisions"]
        self.drive(0.22, 0.0, 7.0)
        self.assertTrue(wait_for(lambda: self.counters["collisions"] == before + 1, 5.0),
                        "collisions: %s" % self.counters)
        x = self.latest_odom().pose.pose.position.x
        self.assertAlmostEqual(x, WALL_FACE_X - ROBOT_RADIUS, delta=0.015)
        rospy.sleep(1.0)
        self.assertEqual(self.counters["collisions"], before + 1)

    def test_6_services(self):
        """reset_pose teleports (and refuses walls); obstacles are added, replaced and removed."""
        res = self.reset_pose(-1.0, 0.5, math.pi / 2)
        self.assertTrue(res.success, res.message)
        rospy.sleep(0.2)
        p = self.latest_odom().pose.pose
        self.assertAlmostEqual(p.position.x, -1.0, delta=1e-3)
        self.assertAlmostEqual(p.position.y, 0.5, delta=1e-3)
        self.assertAlmostEqual(2 * math.atan2(p.orientation.z, p.orientation.w), math.pi / 2, delta=1e-3)
        res = self.reset_pose(1.05, 0.0, 0.0)
        self.assertFalse(res.success)
        self.assertIn("overlap", res.message)
        self.assertTrue(self.reset_pose(0.0, 0.0, 0.0).success)

        res = self.add_obstacle("cuboid", 0.6, 0.0, 0.2, 0.2, 0.0)
        self.assertTrue(res.success, res.message)
        rospy.sleep(0.6)
        with self.lock:
            ahead = self.scan[-1].ranges[0]
        self.assertAlmostEqual(ahead, 0.5 - LIDAR_X, delta=0.01)
        self.assertFalse(self.add_obstacle("on_robot", 0.0, 0.0, 0.5, 0.5, 0.0).success)
        self.assertFalse(self.add_obstacle("bad name", 2.0, 2.0, 0.5, 0.5, 0.0).success)
        self.assertTrue(self.remove_obstacle("cuboid").success)
        self.assertFalse(self.remove_obstacle("cuboid").success)
        rospy.sleep(0.6)
        with self.lock:
            ahead = self.scan[-1].ranges[0]
        self.assertAlmostEqual(ahead, WALL_FACE_X - LIDAR_X, delta=0.01)


if __name__ == "__main__":
    # Always write the JUnit XML (rostest.rosrun skips it under --text, and tools/run_tests.py reads it).
    rostest.rosrun("lifelong_nav", "tb3_sim", Tb3SimTest, [a for a in sys.argv if a != "--text"])

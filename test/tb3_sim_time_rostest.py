#!/usr/bin/python3
"""rostest of tb3_sim_node at real_time_factor 0 (test/tb3_sim_time.test): lockstep with an outside controller; the
latched occupancy grid and the wheel joint states."""
import math
import os
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stack_testing import wait_until  # noqa: E402  (also makes the package's msg modules importable)

import rospy  # noqa: E402
import rostest  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from nav_msgs.msg import OccupancyGrid, Odometry  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402


class SimTime(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("tb3_sim_time_rostest")
        cls.odom = []
        cls.grid = None
        cls.joints = None
        rospy.Subscriber("/odom", Odometry, lambda m: cls.odom.append(m), queue_size=100)
        rospy.Subscriber("/map", OccupancyGrid, lambda m: setattr(cls, "grid", m), queue_size=1)
        rospy.Subscriber("/joint_states", JointState, lambda m: setattr(cls, "joints", m), queue_size=1)
        wait_until(lambda: cls.odom and cls.grid is not None and cls.joints is not None, 30, "odom, map, joints")

    def test_1_a_slow_outside_controller_moves_the_robot_as_commanded(self):
        # 0.2 m/s for 5 sim-seconds, published at 10 Hz of wall time: far slower than the free-running simulator,
        # so without lockstep the cmd_vel watchdog (0.5 s sim) would stop the robot between commands.
        pub = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
        wait_until(lambda: pub.get_num_connections() > 0, 30, "the simulator to subscribe to cmd_vel")
        for _ in range(5):  # from its first command on, the simulator waits for this controller
            pub.publish(Twist())
            time.sleep(0.1)
        cmd = Twist()
        cmd.linear.x = 0.2
        x0, t0 = self.odom[-1].pose.pose.position.x, self.odom[-1].header.stamp.to_sec()
        wall0 = time.time()
        while self.odom[-1].header.stamp.to_sec() - t0 < 5.0 and time.time() - wall0 < 60.0:
            pub.publish(cmd)
            time.sleep(0.1)
        pub.publish(Twist())
        moved = self.odom[-1].pose.pose.position.x - x0
        # 5 s at 0.2 m/s with the acceleration ramp: about 1 m (the ramp takes 0.08 s at 2.5 m/s^2).
        self.assertGreater(moved, 0.85, "moved %.3f m in 5 sim-s" % moved)
        self.assertLess(moved, 1.1, "moved %.3f m in 5 sim-s" % moved)

    def test_2_map_and_joint_states(self):
        g = self.grid
        self.assertEqual(g.header.frame_id, "map")
        self.assertAlmostEqual(g.info.resolution, 0.05, places=6)
        self.assertEqual(len(g.data), g.info.width * g.info.height)
        self.assertGreater(sum(1 for v in g.data if v == 100), 0)
        self.assertEqual(set(self.joints.name), {"wheel_left_joint", "wheel_right_joint"})


    def test_3_hostile_service_requests_change_nothing(self):
        from lifelong_nav.srv import AddObstacle, ResetPose
        rospy.wait_for_service("/tb3_sim/reset_pose", 30)
        reset = rospy.ServiceProxy("/tb3_sim/reset_pose", ResetPose)
        add = rospy.ServiceProxy("/tb3_sim/add_obstacle", AddObstacle)
        nan, inf = float("nan"), float("inf")
        for x, y, yaw in ((1e39, 0.0, 0.0), (0.0, 0.0, 1e300), (nan, 0.0, 0.0), (0.0, -inf, 0.0), (5e4, 0.0, 0.0)):
            r = reset(x, y, yaw)
            self.assertFalse(r.success, (x, y, yaw))
            self.assertTrue(r.message)
        here = self.odom[-1].pose.pose.position
        for box in (("huge", 0.0, 0.0, 1e30, 1.0, 0.0), ("far", 1e39, 0.0, 0.5, 0.5, 0.0), ("flat", 1.0, 1.0, 0.0, 0.5, 0.0),
                    ("../x", 1.0, 1.0, 0.5, 0.5, 0.0), ("nan", 1.0, 1.0, nan, 0.5, 0.0), ("on_robot", here.x, here.y, 0.5, 0.5, 0.0)):
            r = add(*box)
            self.assertFalse(r.success, box)
            self.assertTrue(r.message)
        # The simulation goes on with finite odometry.
        seen = len(self.odom)
        wait_until(lambda: len(self.odom) > seen + 10, 30, "odometry after the requests")
        p = self.odom[-1].pose.pose.position
        self.assertTrue(all(math.isfinite(v) for v in (p.x, p.y, self.odom[-1].twist.twist.linear.x)))

    def test_4_a_controller_that_stops_answering_does_not_drive_the_robot_on(self):
        # It commands 0.2 m/s, then falls silent without a stop (starved on a loaded machine, or killed). The
        # simulator waits lockstep_timeout (0.5 s wall) for it and then stops the robot: it moves at most the
        # lockstep_period (0.12 s sim) past the last command, not on until the watchdog (0.5 s sim, 0.1 m).
        pub = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
        wait_until(lambda: pub.get_num_connections() > 0, 30, "the simulator to subscribe to cmd_vel")
        cmd = Twist()
        cmd.linear.x = 0.2
        t0 = self.odom[-1].header.stamp.to_sec()
        wall0 = time.time()
        while self.odom[-1].header.stamp.to_sec() - t0 < 1.0 and time.time() - wall0 < 30.0:
            pub.publish(cmd)
            time.sleep(0.1)
        x_last = self.odom[-1].pose.pose.position.x
        pub.publish(cmd)  # the last command, never followed by another
        time.sleep(3.0)
        seen = len(self.odom)
        wait_until(lambda: len(self.odom) > seen + 5, 30, "odometry after the controller fell silent")
        after = self.odom[-1]
        moved = after.pose.pose.position.x - x_last
        self.assertLess(abs(after.twist.twist.linear.x), 1e-3, "still driving at %.3f m/s" % after.twist.twist.linear.x)
        # At most 0.2 m/s for twice the lockstep period (the odometry read lags by up to one period) and the ramp.
        self.assertLess(moved, 0.06, "moved %.3f m after the controller's last command" % moved)
        self.assertGreater(moved, 0.0)


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "tb3_sim_time_rostest", SimTime, sys.argv)

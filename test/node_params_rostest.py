#!/usr/bin/python3
"""rostest of the nodes on hostile parameters (test/node_params.test): a missing, unreadable, device or FIFO file, a
value of the wrong type, a rate that would make a step of 0 ns: each node exits with a message naming the culprit,
never with a signal, and never falls back to a default silently."""
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stack_testing  # noqa: E402,F401  (the package's msg modules)

import rospy  # noqa: E402
import rostest  # noqa: E402


RUNS = [0]


def run_node(node, *params, timeout=60, **kw):
    """Run `node` under a fresh name, so that no private parameter of an earlier run is left in its namespace."""
    RUNS[0] += 1
    args = ["rosrun", "lifelong_nav", node, "__name:=hostile_%s_%d" % (node, RUNS[0])] + list(params)
    p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True,
                       timeout=timeout, **kw)
    return p.returncode, p.stdout


class NodeParams(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("node_params_rostest")
        cls.world = rospy.get_param("~world")
        cls.map = rospy.get_param("~map")
        cls.tmp = tempfile.mkdtemp()
        cls.fifo = os.path.join(cls.tmp, "fifo.yaml")
        os.mkfifo(cls.fifo)

    def refuses(self, node, words, *params, **kw):
        code, out = run_node(node, *params, **kw)
        self.assertGreater(code, 0, "%s %s: exit %d (a signal is negative)\n%s" % (node, params, code, out))
        for w in words:
            self.assertIn(w, out, "%s %s" % (node, params))

    def test_simulator(self):
        w = "_world:=" + self.world
        self.refuses("tb3_sim_node", ["/dev/zero"], "_world:=/dev/zero")
        self.refuses("tb3_sim_node", [self.fifo], "_world:=" + self.fifo)
        self.refuses("tb3_sim_node", ["/nonexistent/w.yaml"], "_world:=/nonexistent/w.yaml")
        self.refuses("tb3_sim_node", ["physics_rate"], w, "_physics_rate:=1e10")
        self.refuses("tb3_sim_node", ["real_time_factor", "wrong type"], w, "_real_time_factor:=fast")
        self.refuses("tb3_sim_node", ["scan_beams", "wrong type"], w, "_scan_beams:=many")
        self.refuses("tb3_sim_node", ["~world", "~map"])
        self.refuses("tb3_sim_node", ["lidar_yaw", "whole number of beams"], w, "_lidar_yaw:=0.3")
        # Out of range says the range; a string YAML does not read as a number says what it got.
        self.refuses("tb3_sim_node", ["real_time_factor", "got -1", "in that range"], w, "_real_time_factor:=-1")
        self.refuses("tb3_sim_node", ["real_time_factor", "at most 10000", "got 1e+09"], w,
                     "_real_time_factor:=1.0e+9")
        # roslaunch sets real_time_factor:=1e9 as the string '1e9' (YAML 1.1 has no float without a dot)
        rospy.set_param("/hostile_tb3_sim_node_%d/real_time_factor" % (RUNS[0] + 1), "1e9")
        self.refuses("tb3_sim_node", ["real_time_factor", "the string '1e9'", "as YAML reads one"], w)
        self.refuses("tb3_sim_node", ["real_time_factor", "must be finite", "got nan"], w, "_real_time_factor:=nan")

    def test_follower(self):
        self.refuses("path_follower_node", ["control_rate"], "_control_rate:=0")
        self.refuses("path_follower_node", ["goal_tolerance", "wrong type"], "_goal_tolerance:=close")
        # Limits it cannot hold: 0.5 m/s needs more than the 0.24 m stop distance to brake in.
        self.refuses("path_follower_node", ["obstacle_stop_distance", "cannot be held"], "_max_linear_speed:=0.5")
        self.refuses("path_follower_node", ["scan_timeout"], "_scan_timeout:=0")

    def test_planner(self):
        m = "_map:=" + self.map
        self.refuses("dqn_planner_node", ["/dev/zero"], "_map:=/dev/zero")
        self.refuses("dqn_planner_node", ["~map"])
        self.refuses("dqn_planner_node", ["node_tolerance"], m, "_node_tolerance:=-1")
        self.refuses("dqn_planner_node", ["seed", "wrong type"], m, "_seed:=zero")
        bad_model = os.path.join(self.tmp, "bad.model")
        with open(bad_model, "w") as f:
            f.write("LNDQN 1\nmap=house\nend\n")
        self.refuses("dqn_planner_node", ["bad.model", "model:="], m, "_model:=" + bad_model,
                     "_train_dir:=" + self.tmp)
        self.refuses("dqn_planner_node", ["/etc/passwd", "set map:="], "_map:=/etc/passwd")
        empty = os.path.join(self.tmp, "empty.model")
        open(empty, "w").close()
        self.refuses("dqn_planner_node", ["empty.model", "model:="], m, "_model:=" + empty, "_train_dir:=" + self.tmp)
        # A FIFO or a folder named as the model is refused, never taken as "missing: training one".
        self.refuses("dqn_planner_node", ["a FIFO", "model:="], m, "_model:=" + self.fifo, "_train_dir:=" + self.tmp)
        self.refuses("dqn_planner_node", ["a folder", "model:="], m, "_model:=" + self.tmp, "_train_dir:=" + self.tmp)

    def test_planner_under_a_file_size_limit_fails_with_a_message_and_no_temporary(self):
        import resource
        out_dir = tempfile.mkdtemp()
        model_out = os.path.join(out_dir, "m.model")

        def limit():
            resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
        self.refuses("dqn_planner_node", ["m.model"], "_map:=" + self.map, "_model_out:=" + model_out,
                     "_train_dir:=" + out_dir, preexec_fn=limit)
        self.assertEqual([f for f in os.listdir(out_dir) if "tmp" in f], [])
        self.assertFalse(os.path.exists(model_out))

    def test_a_node_that_cannot_start_backs_off_longer_each_time(self):
        import time
        home = tempfile.mkdtemp()
        env = dict(os.environ, ROS_HOME=home)
        for delay in (1, 2, 4):  # respawn_backoff.h: the delay doubles with each failure in a row
            t0 = time.time()
            p = subprocess.run(
                ["rosrun", "lifelong_nav", "dqn_planner_node", "__name:=backoff_planner", "_map:=/etc/passwd",
                 "_respawn_backoff:=true"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                universal_newlines=True, timeout=60, env=env)
            self.assertGreater(p.returncode, 0, p.stdout)
            self.assertIn("waiting %d s before exiting" % delay, p.stdout)
            self.assertIn("set map:=", p.stdout)
            self.assertGreaterEqual(time.time() - t0, delay)  # it cannot exit before the wait is over
        with open(os.path.join(home, "lifelong_nav", "backoff", "_backoff_planner")) as f:
            self.assertTrue(f.read().startswith("failures 3 "))


if __name__ == "__main__":
    rostest.rosrun("lifelong_nav", "node_params_rostest", NodeParams, sys.argv)

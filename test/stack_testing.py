"""What the planner-stack rostests share: a client of dqn_planner, tb3_sim and transfer_manager that waits in wall
time (the stack runs on sim time, faster than real time) and records what a user would look at."""
import math
import pkgutil
import threading
import time

import lifelong_nav

# When src/ comes first on PYTHONPATH the source package hides the generated msg/srv modules of the devel space;
# let the package span both (what catkin's generated __init__.py does).
lifelong_nav.__path__ = pkgutil.extend_path(lifelong_nav.__path__, "lifelong_nav")
import actionlib  # noqa: E402
import rospy  # noqa: E402
import yaml  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from lifelong_nav.msg import FollowerStatus, NavigateAction, NavigateGoal, TrainAction, TrainGoal  # noqa: E402
from lifelong_nav.srv import AddObstacle, Plan, UpdateMap  # noqa: E402
from lifelong_nav.stack_client_ros import yaw_of  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from std_msgs.msg import String, UInt32  # noqa: E402

WALL_TIMEOUT = 240.0  # s of wall time for any one wait


def state_name(state):
    return actionlib.get_name_of_constant(GoalStatus, state)


def wait_until(predicate, timeout=WALL_TIMEOUT, what="condition"):
    deadline = time.time() + timeout
    while time.time() < deadline and not rospy.is_shutdown():
        if predicate():
            return
        time.sleep(0.02)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))


def load_nodes(map_path):
    with open(map_path) as f:
        return {n["name"]: n for n in yaml.safe_load(f)["nodes"]}


def result_of(client):
    """An action client's result once the goal has ended: the terminal status can arrive before the result."""
    wait_until(lambda: client.get_result() is not None, 10.0, "the result of the goal")
    return client.get_result()


class StackClient(object):
    """Actions, services and topics of the stack; every wait is bounded in wall time."""

    def __init__(self):
        self.lock = threading.Lock()
        self.odom = None
        self.odom_log = []  # (sim time, x, y, hypot(linear, angular speed), yaw) of the messages read
        self.follower_log = []  # (sim time of the follower's clock, state, num_poses) of path_follower/status
        self.collisions = None
        self.current_node = None
        self.served_map = None
        self.ended_at = 0.0  # sim time at which the planner ended the last navigate goal
        # A short queue keeps this client's odometry current when it lags behind a simulator running faster than
        # real time (a deep one fell seconds behind on a loaded machine); moving_after() allows for what it skips.
        rospy.Subscriber("/odom", Odometry, self._on_odom, queue_size=5)
        rospy.Subscriber("/path_follower/status", FollowerStatus, self._on_follower, queue_size=1000)
        rospy.Subscriber("/tb3_sim/collisions", UInt32, self._on_collisions, queue_size=1)
        # Every name current_node takes, in order: the robot may pass a node in a few wall milliseconds in lockstep.
        self.node_log = []
        rospy.Subscriber("/dqn_planner/current_node", String, self._on_node, queue_size=1000)
        rospy.Subscriber("/dqn_planner/served_map", String, self._on_served, queue_size=1)
        self.nav = actionlib.SimpleActionClient("/dqn_planner/navigate", NavigateAction)
        self.train_client = actionlib.SimpleActionClient("/dqn_planner/train", TrainAction)
        wait_until(lambda: self.nav.wait_for_server(rospy.Duration(0.5)), what="dqn_planner/navigate")
        wait_until(lambda: self.train_client.wait_for_server(rospy.Duration(0.5)), what="dqn_planner/train")
        wait_until(lambda: self.odom is not None and self.collisions is not None and self.served_map,
                   what="odom, tb3_sim/collisions and dqn_planner/served_map")
        self.plan_srv = rospy.ServiceProxy("/dqn_planner/plan", Plan)
        self.add_obstacle_srv = rospy.ServiceProxy("/tb3_sim/add_obstacle", AddObstacle)

    def _on_odom(self, msg):
        with self.lock:
            p = msg.pose.pose.position
            self.odom = msg
            self.odom_log.append((msg.header.stamp.to_sec(), p.x, p.y,
                                  math.hypot(msg.twist.twist.linear.x, msg.twist.twist.angular.z),
                                  yaw_of(msg.pose.pose.orientation)))

    def _on_follower(self, msg):
        with self.lock:
            self.follower_log.append((msg.header.stamp.to_sec(), msg.state, msg.num_poses))

    def _on_collisions(self, msg):
        self.collisions = msg.data

    def _on_node(self, msg):
        self.current_node = msg.data
        self.node_log.append(msg.data)

    def _on_served(self, msg):
        self.served_map = msg.data

    def position(self):
        """The robot's position from an odom message stamped after now and after the end of the last navigate goal.
        This client's subscribers may lag seconds behind the simulator on a loaded machine (a socket's buffers hold
        that much odometry), and so may its clock, which comes through a subscriber too: the result's stamp, set
        by the planner when the goal ended, is what the odometry must have reached."""
        since = max(rospy.Time.now().to_sec(), self.ended_at)
        wait_until(lambda: self.odom_log[-1][0] >= since, what="odometry newer than %.2f s" % since)
        with self.lock:
            p = self.odom.pose.pose.position
            return p.x, p.y

    def moving_after(self, since, until):
        """Why odometry does not show the robot at rest from sim time `since` on, or None when it does: read up to
        `until` (or later), every message reports zero speed and the pose did not change from the first message at or
        after `since` to the newest one. This client reads only some of the messages when it lags, so the pose
        comparison covers what it skipped; the robot must be left without commands meanwhile."""
        wait_until(lambda: self.odom_log[-1][0] > until, what="odometry past %.2f s" % until)
        with self.lock:
            window = [e for e in self.odom_log if e[0] >= since]
        if len(window) < 2:
            return "fewer than two odometry messages after %.2f s" % since
        moving = [e[0] - since for e in window if e[3] > 1e-3]
        if moving:
            return "moving %.2f s (sim) after %.2f s" % (moving[-1], since)
        (t0, x0, y0, _, a0), (t1, x1, y1, _, a1) = window[0], window[-1]
        shift, turn = math.hypot(x1 - x0, y1 - y0), abs(math.remainder(a1 - a0, 2.0 * math.pi))
        if shift > 1e-3 or turn > 1e-3:
            return "moved %.4f m and turned %.4f rad between %.2f s and %.2f s" % (shift, turn, t0, t1)
        return None

    def navigate(self, goal, start="", timeout=WALL_TIMEOUT, on_feedback=None):
        """(final state, result, feedback messages) of one navigate goal."""
        feedback = []

        def fb(f):
            feedback.append(f)
            if on_feedback:
                on_feedback(f)

        self.nav.send_goal(NavigateGoal(goal=goal, start=start), feedback_cb=fb)
        wait_until(lambda: self.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), timeout,
                   "the navigate goal %s" % goal)
        result = result_of(self.nav)
        self.ended_at = max(self.ended_at, self.nav.gh.comm_state_machine.latest_result.header.stamp.to_sec())
        return self.nav.get_state(), result, feedback

    def back_to(self, node, p, tolerance):
        """Drive to `node` (at p, an (x, y) pair) unless the robot already stands within `tolerance` (m) of it, then
        wait for it to stand still: where a test starts, whatever an earlier one left."""
        x, y = self.position()
        if math.hypot(x - p[0], y - p[1]) <= tolerance:
            return
        state, result, _ = self.navigate(node)
        if state != GoalStatus.SUCCEEDED:
            raise AssertionError("back to %s before the test: %s" % (node, result.message))
        wait_until(lambda: self.odom_log[-1][3] < 1e-3, what="the robot to stand still")

    def plan(self, start, goal):
        rospy.wait_for_service("/dqn_planner/plan", 30.0)
        return self.plan_srv(start=start, goal=goal)

    def update_map(self, **request):
        rospy.wait_for_service("/transfer_manager/update_map", 60.0)
        return rospy.ServiceProxy("/transfer_manager/update_map", UpdateMap)(**request)

    def add_obstacle(self, **box):
        rospy.wait_for_service("/tb3_sim/add_obstacle", 30.0)
        return self.add_obstacle_srv(**box)

    def train(self, wait=True, **goal):
        self.train_client.send_goal(TrainGoal(**goal))
        if wait:
            wait_until(lambda: self.train_client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE),
                       what="the train goal")
            result_of(self.train_client)
        return self.train_client.get_state(), self.train_client.get_result()

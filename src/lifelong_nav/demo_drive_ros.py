"""rospy glue of the demo: drive a planned route through tb3_sim_node + path_follower_node and measure it.

:func:`main` (``scripts/demo_drive``) optionally adds an obstacle of a world file to the running simulator,
optionally teleports the robot to the route's first pose, sends the route's poses as a nav_msgs/Path in the
map frame to the follower, waits in sim time for ARRIVED (BLOCKED or a timeout fail), records /odom all the
way, and writes one JSON result: arrival, final distance to the goal, the sim node's ``~collisions`` before
and after, sim and wall time, path and driven length. The trajectory goes to a CSV (t, x, y, yaw).
"""

import argparse
import json
import math
import os
import sys
import threading
import time

NAME = "demo_drive"


class DriveError(Exception):
    """A bad argument or input file (exit 2)."""


def _quaternion_z(yaw):
    return math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def load_route(path):
    """(poses [(x, y)], info dict) from a plan_route JSON result, or from a bare JSON list of [x, y]."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        raise DriveError("cannot read route file %s: %s" % (path, e.strerror))
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    if not lines:
        raise DriveError("route file %s is empty" % path)
    try:
        doc = json.loads(lines[-1]) if len(lines) > 1 else json.loads(text)
    except ValueError as e:
        raise DriveError("route file %s is not JSON: %s" % (path, e))
    info = doc if isinstance(doc, dict) else {}
    poses = doc.get("poses") if isinstance(doc, dict) else doc
    if not isinstance(poses, list) or len(poses) < 2:
        raise DriveError("route file %s: 'poses' must be a list of at least two [x, y] points" % path)
    out = []
    for i, p in enumerate(poses):
        if (not isinstance(p, (list, tuple)) or len(p) != 2
                or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in p)):
            raise DriveError("route file %s: poses[%d] = %r is not a finite [x, y]" % (path, i, p))
        out.append((float(p[0]), float(p[1])))
    if isinstance(doc, dict) and doc.get("success") is False:
        raise DriveError("route file %s: the planned route does not reach its goal (%s)"
                         % (path, " ".join(doc.get("node_path", []))))
    return out, info


def polyline_length(points):
    return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:]))


def parse_args(argv):
    class _Parser(argparse.ArgumentParser):
        def error(self, message):
            raise DriveError(message)

    ap = _Parser(prog=NAME, description=__doc__.split("\n\n")[0])
    ap.add_argument("--poses", help="route JSON (plan_route's last stdout line, or a list of [x, y])")
    ap.add_argument("--out", help="result JSON file (also printed as the last stdout line)")
    ap.add_argument("--odom-csv", help="write the /odom trajectory of the drive here (t, x, y, yaw)")
    ap.add_argument("--reset", action="store_true",
                    help="teleport the robot to the route's first pose, facing its first segment, before driving")
    ap.add_argument("--add-obstacle", metavar="NAME", help="add obstacle NAME of --world to the running simulator")
    ap.add_argument("--world", help="world file that holds --add-obstacle's pose and size")
    ap.add_argument("--timeout", type=float, default=0.0,
                    help="sim seconds to wait for ARRIVED (default: 60 + 4 x path length / 0.22 m/s)")
    ap.add_argument("--wall-timeout", type=float, default=600.0, help="wall seconds before giving up (default 600)")
    ap.add_argument("--tolerance", type=float, default=0.1, help="arrival distance to the last pose, m (default 0.1)")
    ap.add_argument("--sim", default="/tb3_sim", help="namespace of tb3_sim_node (default /tb3_sim)")
    ap.add_argument("--follower", default="/path_follower", help="namespace of path_follower_node")
    ap.add_argument("--odom", default="/odom", help="odometry topic (default /odom)")
    ap.add_argument("--label", default="", help="name of this drive in messages and the result")
    args = ap.parse_args(argv)
    if not args.poses and not args.add_obstacle:
        raise DriveError("nothing to do: give --poses and/or --add-obstacle")
    if args.add_obstacle and not args.world:
        raise DriveError("--add-obstacle needs --world FILE")
    if args.timeout < 0 or args.wall_timeout <= 0 or args.tolerance <= 0:
        raise DriveError("--timeout must be >= 0, --wall-timeout and --tolerance > 0")
    return args


def obstacle_from_world(world_path, name):
    from lifelong_nav.world import WorldError, load_world
    try:
        world = load_world(world_path)
    except WorldError as e:
        raise DriveError(str(e))
    for b in world.obstacles:
        if b.name == name:
            return b
    raise DriveError("world %s has no obstacle named '%s' (it has: %s)"
                     % (world_path, name, ", ".join(b.name for b in world.obstacles) or "none"))


def wait_for_sim_time(wall_timeout):
    """Wait for the master and /use_sim_time = true *before* rospy.init_node, which reads it once: a node
    started before the launch file set it would run on wall time and mis-measure every timeout."""
    import rosgraph
    master = rosgraph.Master("/" + NAME)
    deadline = time.time() + wall_timeout
    while True:
        try:
            if master.hasParam("/use_sim_time") and master.getParam("/use_sim_time") is True:
                return
            problem = "/use_sim_time is not true (start the simulator with sim.launch)"
        except Exception as e:  # noqa: BLE001 -- socket errors of any kind while the master starts
            problem = "no ROS master at %s (%s)" % (rosgraph.get_master_uri(), e)
        if time.time() > deadline:
            raise RuntimeError("%s: %s after %.0f s" % (NAME, problem, wall_timeout))
        time.sleep(0.1)


class Driver(object):
    """Subscriptions and clients on the simulator and the follower; thread-safe snapshots of what they say."""

    def __init__(self, args):
        import rospy
        from lifelong_nav.msg import FollowerStatus
        from nav_msgs.msg import Odometry, Path
        from std_msgs.msg import UInt32
        self.rospy = rospy
        self.FollowerStatus = FollowerStatus
        self.args = args
        self.lock = threading.Lock()
        self.status = None
        self.statuses = []
        self.odom = None
        self.trajectory = None  # list of (t, x, y, yaw) while recording
        self.collisions = None
        rospy.Subscriber(args.follower + "/status", FollowerStatus, self._on_status, queue_size=200)
        rospy.Subscriber(args.odom, Odometry, self._on_odom, queue_size=200)
        rospy.Subscriber(args.sim + "/collisions", UInt32, self._on_collisions, queue_size=10)
        self.path_pub = rospy.Publisher(args.follower + "/path", Path, queue_size=1, latch=True)

    def _on_status(self, msg):
        with self.lock:
            self.status = msg
            self.statuses.append(msg)

    def _on_odom(self, msg):
        p = msg.pose.pose.position
        q = msg.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        with self.lock:
            self.odom = (msg.header.stamp.to_sec(), p.x, p.y, yaw)
            if self.trajectory is not None:
                self.trajectory.append(self.odom)

    def _on_collisions(self, msg):
        with self.lock:
            self.collisions = msg.data

    def wait(self, predicate, wall_timeout, what):
        deadline = time.time() + wall_timeout
        while not self.rospy.is_shutdown():
            with self.lock:
                if predicate():
                    return
            if time.time() > deadline:
                raise RuntimeError("%s: timed out after %.0f s (wall) waiting for %s" % (NAME, wall_timeout, what))
            time.sleep(0.01)
        raise RuntimeError("%s: ROS shut down while waiting for %s" % (NAME, what))

    def wait_up(self, need_follower):
        """Wait for /clock, odom, the collision counter and (for a drive) the follower's status and subscription."""
        rospy = self.rospy
        self.wait(lambda: rospy.get_time() > 0.0, 30.0, "/clock (is tb3_sim_node running?)")
        self.wait(lambda: self.odom is not None, 30.0, self.args.odom)
        self.wait(lambda: self.collisions is not None, 30.0, self.args.sim + "/collisions")
        if need_follower:
            self.wait(lambda: self.status is not None, 30.0, self.args.follower + "/status")
            self.wait(lambda: self.path_pub.get_num_connections() > 0, 30.0,
                      "path_follower_node to subscribe to " + self.args.follower + "/path")

    def call(self, service, srv_type, *request):
        rospy = self.rospy
        name = self.args.sim + "/" + service
        try:
            rospy.wait_for_service(name, timeout=30.0)
            res = rospy.ServiceProxy(name, srv_type)(*request)
        except (rospy.ROSException, rospy.ServiceException) as e:
            raise RuntimeError("%s: service %s failed: %s" % (NAME, name, e))
        if not res.success:
            raise RuntimeError("%s: %s refused: %s" % (NAME, name, res.message))
        return res.message

    def add_obstacle(self, box):
        from lifelong_nav.srv import AddObstacle
        return self.call("add_obstacle", AddObstacle, box.name, box.x, box.y, box.sx, box.sy, box.yaw)

    def reset(self, x, y, yaw):
        from lifelong_nav.srv import ResetPose
        msg = self.call("reset_pose", ResetPose, x, y, yaw)
        # Wait until odometry shows the new pose, so the trajectory starts there.
        self.wait(lambda: math.hypot(self.odom[1] - x, self.odom[2] - y) < 0.01, 30.0, "odometry after the reset")
        return msg

    def make_path(self, points):
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Path
        path = Path()
        path.header.frame_id = "map"
        path.header.stamp = self.rospy.Time.now()
        for i, (x, y) in enumerate(points):
            ps = PoseStamped()
            ps.header = path.header
            ps.pose.position.x, ps.pose.position.y = x, y
            nx, ny = points[min(i + 1, len(points) - 1)]
            px, py = points[max(i - 1, 0)]
            ps.pose.orientation.z, ps.pose.orientation.w = _quaternion_z(math.atan2(ny - py, nx - px))
            path.poses.append(ps)
        return path

    def drive(self, points, sim_timeout, wall_timeout):
        """Send the path and wait for the outcome. Returns a dict; never raises for a failed drive."""
        rospy, FS = self.rospy, self.FollowerStatus
        with self.lock:
            del self.statuses[:]
            self.trajectory = [self.odom]
            collisions_before = self.collisions
        t_sim0, t_wall0 = rospy.get_time(), time.time()
        self.path_pub.publish(self.make_path(points))
        outcome, message = "timeout", ""
        following = False
        last_report = 0.0
        while not rospy.is_shutdown():
            with self.lock:
                for s in self.statuses:
                    if s.state == FS.FOLLOWING and s.num_poses == len(points):
                        following = True
                    elif following and s.state in (FS.ARRIVED, FS.BLOCKED, FS.IDLE):
                        outcome = {FS.ARRIVED: "arrived", FS.BLOCKED: "blocked", FS.IDLE: "stopped"}[s.state]
                        message = s.message
                        break
                del self.statuses[:]
                status = self.status
            if outcome != "timeout":
                break
            sim_elapsed, wall_elapsed = rospy.get_time() - t_sim0, time.time() - t_wall0
            if sim_elapsed > sim_timeout or wall_elapsed > wall_timeout:
                message = "no ARRIVED within %.0f s sim / %.0f s wall (%.1f s sim, %.1f s wall elapsed)" % (
                    sim_timeout, wall_timeout, sim_elapsed, wall_elapsed)
                break
            if wall_elapsed - last_report >= 2.0 and status is not None:
                last_report = wall_elapsed
                sys.stderr.write("%s: %s t=%.1f s sim: pose %d/%d, %.2f m to go\n" % (
                    NAME, self.args.label, sim_elapsed, status.target_index + 1, status.num_poses,
                    status.distance_remaining))
            time.sleep(0.01)
        if outcome == "arrived":
            rospy.sleep(0.5)  # sim time: let a last contact, if any, reach us
        with self.lock:
            trajectory, self.trajectory = self.trajectory, None
            collisions_after = self.collisions
        if outcome == "timeout":
            self.path_pub.publish(self.make_path([]))  # stop the robot
        return {
            "outcome": outcome,
            "message": message,
            "sim_time_s": rospy.get_time() - t_sim0,
            "wall_time_s": time.time() - t_wall0,
            "collisions_before": collisions_before,
            "collisions_after": collisions_after,
            "trajectory": trajectory,
        }


def write_csv(path, trajectory):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("t,x,y,yaw\n")
        for t, x, y, yaw in trajectory:
            f.write("%.3f,%.4f,%.4f,%.4f\n" % (t, x, y, yaw))
    os.replace(tmp, path)


def write_json(path, doc):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def main(argv=None):
    try:
        args = parse_args(sys.argv[1:] if argv is None else argv)
        points, info = load_route(args.poses) if args.poses else (None, {})
        box = obstacle_from_world(args.world, args.add_obstacle) if args.add_obstacle else None
    except DriveError as e:
        sys.stderr.write("%s: %s\n" % (NAME, e))
        return 2

    try:
        wait_for_sim_time(60.0)
        import rospy
        rospy.init_node(NAME, anonymous=True)
        driver = Driver(args)
        driver.wait_up(need_follower=points is not None)
        if box is not None:
            msg = driver.add_obstacle(box)
            sys.stderr.write("%s: %s at (%.2f, %.2f), %.2f x %.2f m, yaw %.2f (from %s)\n" % (
                NAME, msg, box.x, box.y, box.sx, box.sy, box.yaw, args.world))
            if points is None:
                print(json.dumps({"obstacle": box.name, "x": box.x, "y": box.y, "size_x": box.sx,
                                  "size_y": box.sy, "yaw": box.yaw, "world": args.world, "success": True}))
                return 0
        if args.reset:
            yaw = math.atan2(points[1][1] - points[0][1], points[1][0] - points[0][0])
            driver.reset(points[0][0], points[0][1], yaw)
        length = polyline_length(points)
        sim_timeout = args.timeout or 60.0 + 4.0 * length / 0.22
        label = args.label or "%s->%s" % (info.get("start", "start"), info.get("goal", "goal"))
        args.label = label
        sys.stderr.write("%s: %s: %d poses, %.2f m (%s); timeout %.0f s sim\n" % (
            NAME, label, len(points), length, " ".join(info.get("node_path", [])) or "poses", sim_timeout))
        r = driver.drive(points, sim_timeout, args.wall_timeout)
    except RuntimeError as e:
        sys.stderr.write("%s\n" % e)
        return 1

    traj = r.pop("trajectory")
    final = traj[-1] if traj else None
    goal = points[-1]
    final_distance = math.hypot(final[1] - goal[0], final[2] - goal[1]) if final else float("nan")
    contacts = (r["collisions_after"] - r["collisions_before"]
                if r["collisions_after"] is not None and r["collisions_before"] is not None else None)
    driven = polyline_length([(p[1], p[2]) for p in traj])
    success = r["outcome"] == "arrived" and final_distance <= args.tolerance and contacts == 0
    result = {
        "success": success,
        "label": label,
        "arrived": r["outcome"] == "arrived",
        "outcome": r["outcome"],
        "message": r["message"],
        "start": info.get("start"),
        "goal": info.get("goal"),
        "map": info.get("map"),
        "node_path": info.get("node_path"),
        "num_poses": len(points),
        "goal_pose": list(goal),
        "final_pose": [final[1], final[2], final[3]] if final else None,
        "final_distance_m": final_distance,
        "tolerance_m": args.tolerance,
        "contacts": contacts,
        "collisions_total": r["collisions_after"],
        "path_length_m": polyline_length(points),
        "driven_length_m": driven,
        "sim_time_s": r["sim_time_s"],
        "wall_time_s": r["wall_time_s"],
        "odom_samples": len(traj),
        "odom_csv": os.path.abspath(args.odom_csv) if args.odom_csv else None,
    }
    if args.odom_csv:
        write_csv(args.odom_csv, traj)
    if args.out:
        write_json(args.out, result)
    sys.stderr.write("%s: %s: %s, %.3f m from the goal, %s contacts, %.1f s sim in %.1f s wall%s\n" % (
        NAME, label, r["outcome"].upper(), final_distance, contacts, r["sim_time_s"], r["wall_time_s"],
        "" if success else "  -- FAILED" + (": " + r["message"] if r["message"] else "")))
    print(json.dumps(result))
    return 0 if success else 1

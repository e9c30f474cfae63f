"""stack_client: talk to a running planner stack from the command line (docs/ros_api.md).

  stack_client navigate GOAL [--start NODE] [--odom-csv FILE] [--out FILE] [--tolerance M]
                        [--box-when-next NODE --box NAME X Y SIZE_X SIZE_Y]
      send a dqn_planner/navigate goal, follow it to the end, measure the drive on /odom and tb3_sim/collisions,
      and keep its timeline (what the feedback said, and when); --box puts a box in the simulator the moment the
      robot heads for NODE (a corridor blocked while the robot drives, docs/lifelong.md)
  stack_client plan START GOAL            the dqn_planner/plan answer
  stack_client add-obstacle --world FILE --name NAME   add a named obstacle of a world file to tb3_sim
  stack_client update-map (NAME | --yaml FILE)         transfer_manager/update_map
  stack_client remove-obstacle NAME                    tb3_sim/remove_obstacle
  stack_client reopen [FROM TO]                        dqn_planner/reopen: a blocked corridor (or all) back

Each prints progress on stderr and one JSON object as its last stdout line; exit 0 when the request succeeded, 1
when the stack answered no (a refused or aborted goal), 2 on bad arguments or files, 3 when the stack does not
answer in time.
"""

import argparse
import json
import math
import sys
import threading
import time

NAME = "stack_client"


class ClientError(Exception):
    """A bad argument or input file (exit 2)."""


class NoAnswer(Exception):
    """The stack did not answer in time (exit 3)."""


def yaw_of(q):
    """The heading (rad) of a geometry_msgs/Quaternion of a planar pose."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _wait(predicate, wall_timeout, what):
    import rospy
    deadline = time.time() + wall_timeout
    while not rospy.is_shutdown():
        if predicate():
            return
        if time.time() > deadline:
            raise NoAnswer("%s: no %s within %.0f s" % (NAME, what, wall_timeout))
        time.sleep(0.01)
    raise NoAnswer("%s: ROS shut down while waiting for %s" % (NAME, what))


class Odometry(object):
    """/odom and tb3_sim/collisions as a user sees them: the trajectory while recording, the contact counter."""

    def __init__(self, sim_ns="/tb3_sim"):
        import rospy
        from nav_msgs.msg import Odometry as OdometryMsg
        from std_msgs.msg import UInt32
        self.lock = threading.Lock()
        self.last = None
        self.trajectory = None
        self.collisions = None
        rospy.Subscriber("/odom", OdometryMsg, self._on_odom, queue_size=20)
        rospy.Subscriber(sim_ns + "/collisions", UInt32, self._on_collisions, queue_size=1)

    def _on_odom(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.last = (msg.header.stamp.to_sec(), p.x, p.y, yaw_of(msg.pose.pose.orientation))
            if self.trajectory is not None:
                self.trajectory.append(self.last)

    def _on_collisions(self, msg):
        self.collisions = msg.data

    def fresh(self, after, wall_timeout):
        """The first odometry stamped at or after `after` (sim s): the subscriber may lag behind a fast sim."""
        _wait(lambda: self.last is not None and self.last[0] >= after, wall_timeout, "odometry")
        with self.lock:
            return self.last


def navigate(args):
    import actionlib
    import rospy
    from actionlib_msgs.msg import GoalStatus
    from lifelong_nav.msg import NavigateAction, NavigateGoal
    odom = Odometry()
    client = actionlib.SimpleActionClient("/dqn_planner/navigate", NavigateAction)
    _wait(lambda: client.wait_for_server(rospy.Duration(0.2)), args.wall_timeout, "dqn_planner/navigate server")
    _wait(lambda: odom.last is not None and odom.collisions is not None, args.wall_timeout,
          "/odom and /tb3_sim/collisions")
    contacts0 = odom.collisions
    with odom.lock:
        odom.trajectory = [odom.last]
    t_sim0, t_wall0 = rospy.get_time(), time.time()
    last_report = [0.0]
    timeline = []  # {"wall_s", "sim_s", "event"}: the goal's story, for a report
    box_due = threading.Event()

    def event(text):
        timeline.append({"wall_s": round(time.time() - t_wall0, 3), "sim_s": round(rospy.get_time() - t_sim0, 3),
                         "event": text})
        sys.stderr.write("%s: %s: [%.1f s] %s\n" % (NAME, args.goal, time.time() - t_wall0, text))

    def feedback(f):
        if f.status and (not timeline or timeline[-1]["event"] != f.status):
            event(f.status)
        if args.box and args.box_when_next == f.next_node and not box_due.is_set():
            box_due.set()
        if time.time() - last_report[0] >= 2.0:
            last_report[0] = time.time()
            sys.stderr.write("%s: %s: at %s, next %s, %.0f %% of the path\n"
                             % (NAME, args.goal, f.current_node, f.next_node, 100.0 * f.progress))

    event("goal %s sent" % args.goal)
    client.send_goal(NavigateGoal(goal=args.goal, start=args.start), feedback_cb=feedback)
    box_added = None
    while True:
        _wait(lambda: box_due.is_set() and box_added is None or
              client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), args.wall_timeout,
              "end of the navigate goal %s" % args.goal)
        if client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
            break
        box_added = _add_box(args.box, args.wall_timeout)
        event("box %s put at (%.2f, %.2f) while the robot heads for %s: %s"
              % (args.box[0], float(args.box[1]), float(args.box[2]), args.box_when_next, box_added["message"]))
    # The terminal status can arrive before the result message.
    _wait(lambda: client.get_result() is not None, 10.0, "the result of the navigate goal %s" % args.goal)
    state, result = client.get_state(), client.get_result()
    t_sim, t_wall = rospy.get_time(), time.time()
    final = odom.fresh(t_sim, args.wall_timeout)
    with odom.lock:
        trajectory, odom.trajectory = odom.trajectory, None
    poses = [[p.pose.position.x, p.pose.position.y] for p in result.path.poses] if result else []
    length = lambda pts: sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts, pts[1:]))  # noqa: E731
    distance = math.hypot(final[1] - poses[-1][0], final[2] - poses[-1][1]) if poses else None
    contacts = odom.collisions - contacts0
    succeeded = state == GoalStatus.SUCCEEDED and result is not None and result.success
    event("%s: %s" % (actionlib.get_name_of_constant(GoalStatus, state).lower(), result.message if result else ""))
    out = {
        "goal": args.goal, "start": args.start, "outcome": actionlib.get_name_of_constant(GoalStatus, state).lower(),
        "success": bool(succeeded and distance is not None and distance <= args.tolerance and contacts == 0),
        "arrived": bool(succeeded), "message": result.message if result else "",
        "node_path": list(result.node_path) if result else [], "poses": poses,
        "final_distance_m": distance, "tolerance_m": args.tolerance, "contacts": contacts,
        "path_length_m": length(poses), "driven_length_m": length([(x, y) for _, x, y, _ in trajectory]),
        "sim_time_s": t_sim - t_sim0, "wall_time_s": t_wall - t_wall0, "timeline": timeline,
        "box": box_added,
    }
    if args.odom_csv:
        from lifelong_nav.files import write_atomic
        write_atomic([(args.odom_csv, "t,x,y,yaw\n" + "".join("%.4f,%.5f,%.5f,%.5f\n" % r for r in trajectory))])
    sys.stderr.write("%s: %s: %s (%s), %s m from the goal, %d contacts, %.1f s sim in %.1f s wall\n" % (
        NAME, args.goal, out["outcome"], out["message"], "%.3f" % distance if distance is not None else "-",
        contacts, out["sim_time_s"], out["wall_time_s"]))
    return out, 0 if out["success"] else 1


def plan(args):
    import rospy
    from lifelong_nav.srv import Plan
    rospy.wait_for_service("/dqn_planner/plan", timeout=args.wall_timeout)
    r = rospy.ServiceProxy("/dqn_planner/plan", Plan)(start=args.start, goal=args.goal)
    return {"success": r.success, "message": r.message, "node_path": list(r.node_path),
            "poses": [[p.pose.position.x, p.pose.position.y] for p in r.path.poses]}, 0 if r.success else 1


def add_obstacle(args):
    import rospy
    from lifelong_nav.srv import AddObstacle
    from lifelong_nav.world import WorldError, load_world
    try:
        world = load_world(args.world)
    except WorldError as e:
        raise ClientError(str(e))
    boxes = [b for b in world.obstacles if b.name == args.name]
    if not boxes:
        raise ClientError("world %s has no obstacle named '%s' (it has: %s)"
                          % (args.world, args.name, ", ".join(b.name for b in world.obstacles) or "none"))
    b = boxes[0]
    rospy.wait_for_service("/tb3_sim/add_obstacle", timeout=args.wall_timeout)
    r = rospy.ServiceProxy("/tb3_sim/add_obstacle", AddObstacle)(b.name, b.x, b.y, b.sx, b.sy, b.yaw)
    return {"success": r.success, "message": r.message, "obstacle": b.name, "x": b.x, "y": b.y,
            "size_x": b.sx, "size_y": b.sy, "yaw": b.yaw}, 0 if r.success else 1


def _add_box(box, wall_timeout):
    import rospy
    from lifelong_nav.srv import AddObstacle
    name, x, y, sx, sy = box[0], float(box[1]), float(box[2]), float(box[3]), float(box[4])
    rospy.wait_for_service("/tb3_sim/add_obstacle", timeout=wall_timeout)
    r = rospy.ServiceProxy("/tb3_sim/add_obstacle", AddObstacle)(name, x, y, sx, sy, 0.0)
    if not r.success:
        raise ClientError("tb3_sim/add_obstacle refused %s: %s" % (name, r.message))
    return {"name": name, "x": x, "y": y, "size_x": sx, "size_y": sy, "message": r.message}


def remove_obstacle(args):
    import rospy
    from lifelong_nav.srv import RemoveObstacle
    rospy.wait_for_service("/tb3_sim/remove_obstacle", timeout=args.wall_timeout)
    r = rospy.ServiceProxy("/tb3_sim/remove_obstacle", RemoveObstacle)(args.name)
    return {"success": r.success, "message": r.message, "obstacle": args.name}, 0 if r.success else 1


def reopen(args):
    import rospy
    from lifelong_nav.srv import Reopen
    rospy.wait_for_service("/dqn_planner/reopen", timeout=args.wall_timeout)
    r = rospy.ServiceProxy("/dqn_planner/reopen", Reopen)(from_node=args.from_node or "", to_node=args.to_node or "")
    return {"success": r.success, "message": r.message}, 0 if r.success else 1


def update_map(args):
    import rospy
    from lifelong_nav.files import FileError, read_input
    from lifelong_nav.srv import UpdateMap
    text = ""
    if args.yaml:
        try:
            # Refused here, before anything is sent: more than the manager takes (~max_yaml_bytes), or not UTF-8.
            text = read_input(args.yaml, "map file", limit=args.max_yaml_bytes).decode("utf-8", "strict")
        except FileError as e:
            raise ClientError(str(e))
        except UnicodeDecodeError as e:
            raise ClientError("%s: not UTF-8 text (byte %d)" % (args.yaml, e.start))
    rospy.wait_for_service("/transfer_manager/update_map", timeout=args.wall_timeout)
    r = rospy.ServiceProxy("/transfer_manager/update_map", UpdateMap)(map_name=args.name or "", yaml_text=text)
    return {"success": r.success, "message": r.message, "beta0": r.beta0, "test_success_rate": r.test_success_rate,
            "swapped": r.swapped}, 0 if r.success else 1


def parse_args(argv):
    class _Parser(argparse.ArgumentParser):
        def error(self, message):
            raise ClientError(message)

    ap = _Parser(prog=NAME, description=__doc__.split("\n\n")[0])
    ap.add_argument("--wall-timeout", type=float, default=600.0, help="wall seconds to wait for any answer")
    sub = ap.add_subparsers(dest="command")
    n = sub.add_parser("navigate", help="drive to a node")
    n.add_argument("goal")
    n.add_argument("--start", default="", help="start node (default: the robot's node)")
    n.add_argument("--odom-csv", help="write the /odom trajectory of the drive here (t, x, y, yaw)")
    n.add_argument("--out", help="also write the JSON result here")
    n.add_argument("--tolerance", type=float, default=0.1, help="arrival distance to the last pose, m")
    n.add_argument("--box", nargs=5, metavar=("NAME", "X", "Y", "SIZE_X", "SIZE_Y"),
                   help="a box (m, map frame) put into tb3_sim while the robot drives (with --box-when-next)")
    n.add_argument("--box-when-next", metavar="NODE", help="when the feedback first names NODE as the next node")
    p = sub.add_parser("plan", help="a route without moving")
    p.add_argument("start")
    p.add_argument("goal")
    o = sub.add_parser("add-obstacle", help="add an obstacle of a world file to the simulator")
    o.add_argument("--world", required=True)
    o.add_argument("--name", required=True)
    r = sub.add_parser("remove-obstacle", help="remove a named obstacle from the simulator")
    r.add_argument("name")
    ro = sub.add_parser("reopen", help="put a blocked corridor (or every one) back: dqn_planner/reopen")
    ro.add_argument("from_node", nargs="?", default="")
    ro.add_argument("to_node", nargs="?", default="")
    u = sub.add_parser("update-map", help="the building changed: transfer onto a new map")
    u.add_argument("name", nargs="?", help="a map name under the package's maps/")
    u.add_argument("--yaml", help="a map file sent as YAML text instead")
    u.add_argument("--max-yaml-bytes", type=int, default=1048576,
                   help="largest --yaml file sent (transfer_manager's ~max_yaml_bytes)")
    args = ap.parse_args(argv)
    if not args.command:
        raise ClientError("give a command: navigate, plan, add-obstacle, remove-obstacle, reopen or update-map")
    if args.command == "navigate" and bool(args.box) != bool(args.box_when_next):
        raise ClientError("--box and --box-when-next go together")
    if args.command == "navigate" and args.box:
        try:
            if not all(math.isfinite(float(v)) for v in args.box[1:]) or min(map(float, args.box[3:])) <= 0:
                raise ValueError
        except ValueError:
            raise ClientError("--box NAME X Y SIZE_X SIZE_Y: finite numbers, sizes > 0")
    if args.command == "reopen" and bool(args.from_node) != bool(args.to_node):
        raise ClientError("reopen takes both nodes of a corridor, or none for every blocked one")
    if args.command == "update-map" and bool(args.name) == bool(args.yaml):
        raise ClientError("update-map takes a map name or --yaml FILE, not both")
    if args.wall_timeout <= 0 or getattr(args, "tolerance", 1.0) <= 0:
        raise ClientError("--wall-timeout and --tolerance must be > 0")
    outputs = [p for p in (getattr(args, "out", None), getattr(args, "odom_csv", None)) if p]
    if outputs:
        # Checked before the drive: a folder, a device (/dev/full) or a missing folder is refused up front.
        from lifelong_nav.files import FileError, check_outputs
        try:
            check_outputs(outputs)
        except FileError as e:
            raise ClientError(str(e))
    return args


def main(argv=None):
    try:
        args = parse_args(sys.argv[1:] if argv is None else argv)
        import rospy
        rospy.init_node(NAME, anonymous=True, disable_signals=True)
        command = {"navigate": navigate, "plan": plan, "add-obstacle": add_obstacle, "update-map": update_map,
                   "remove-obstacle": remove_obstacle, "reopen": reopen}
        out, status = command[args.command](args)
    except ClientError as e:
        sys.stderr.write("%s: %s\n" % (NAME, e))
        return 2
    except NoAnswer as e:
        sys.stderr.write("%s\n" % e)
        return 3
    except Exception as e:  # noqa: BLE001 -- a ROS failure (no master, a broken service) is reported, not a traceback
        sys.stderr.write("%s: %s: %s\n" % (NAME, type(e).__name__, e))
        return 3
    if getattr(args, "out", None):
        from lifelong_nav.files import FileError, write_atomic
        try:
            write_atomic([(args.out, json.dumps(out, indent=1) + "\n")])
        except FileError as e:
            sys.stderr.write("%s: %s\n" % (NAME, e))
            print(json.dumps(out))
            return 2
    print(json.dumps(out))
    return status

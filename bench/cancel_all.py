#!/usr/bin/python3
"""Cancel-all during drives, from outside a running stack (docs/real_robot.md, "Fail safe"): each of N goals is
cancelled at a seeded moment of its drive with an empty GoalID on dqn_planner/navigate/cancel, which is what
`rostopic pub /dqn_planner/navigate/cancel actionlib_msgs/GoalID -- {}` and actionlib's cancel_all_goals send. The
planner must live through every one (the same pid), each goal must end preempted, and the robot must come to rest.
A third of the cancels come within 50 ms of the goal, and a third just after a second goal replaced the first.

usage: cancel_all.py MAP.yaml [N] [SEED]; prints one JSON line (the counts, the planner pids seen, the failures)."""
import json
import os
import random
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test"))
from stack_testing import StackClient, load_nodes, state_name, wait_until  # noqa: E402

import rosgraph  # noqa: E402
import rospy  # noqa: E402
import xmlrpc.client  # noqa: E402
from actionlib_msgs.msg import GoalID, GoalStatus  # noqa: E402
from lifelong_nav.msg import NavigateGoal  # noqa: E402


def planner_pid():
    try:
        uri = rosgraph.Master("/cancel_all").lookupNode("/dqn_planner")
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/cancel_all")
        return pid if code == 1 else None
    except Exception:  # noqa: BLE001 -- a planner that is down has no URI or does not answer
        return None


def one_goal(stack, cancel, goal, delay, k, failures, replace=None):
    """Drive to `goal`, cancel all `delay` s (wall) into the drive; whether it ended preempted and the robot rested.
    With `replace`, a second goal replaces the first just before the cancel (the planner preempts one, then both go)."""
    stack.nav.send_goal(NavigateGoal(goal=goal))
    try:
        # A goal of the node the robot is at ends at once ("already at"): it may never be seen ACTIVE.
        wait_until(lambda: stack.nav.get_state() != GoalStatus.PENDING, 30, "goal %d taken" % k)
    except AssertionError as e:
        failures.append(str(e))
        return False
    time.sleep(delay)
    if replace:
        stack.nav.send_goal(NavigateGoal(goal=replace))
    cancel.publish(GoalID())
    try:
        wait_until(lambda: stack.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), 30,
                   "goal %d to end after the cancel" % k)
        wait_until(lambda: stack.odom_log[-1][3] < 1e-3, 30, "the robot at rest after goal %d" % k)
    except AssertionError as e:
        failures.append(str(e))
        return False
    state = stack.nav.get_state()
    if state not in (GoalStatus.PREEMPTED, GoalStatus.RECALLED, GoalStatus.SUCCEEDED):
        failures.append("goal %d to %s ended %s" % (k, goal, state_name(state)))
        return False
    return True


def main():
    map_path = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 0)
    rospy.init_node("cancel_all")
    nodes = load_nodes(map_path)
    destinations = [name for name, node in nodes.items() if node.get("kind") == "destination"]
    stack = StackClient()
    cancel = rospy.Publisher("/dqn_planner/navigate/cancel", GoalID, queue_size=10)
    wait_until(lambda: cancel.get_num_connections() > 0, 30, "dqn_planner to subscribe to navigate/cancel")
    first = planner_pid()
    pids, failures, ended = {first}, [], 0
    started = time.time()
    for k in range(n):
        goal = "Home" if k % 2 else rng.choice(destinations)
        # A third of the cancels come at once (within 50 ms of the goal), a third replace the goal first.
        delay = rng.uniform(0.0, 0.05) if k % 3 == 1 else rng.uniform(0.05, 1.5)
        replace = rng.choice(destinations) if k % 3 == 2 else None
        ended += one_goal(stack, cancel, goal, delay, k, failures, replace)
        pids.add(planner_pid())
        print("cancel_all: %d/%d, %d ended as they should, planner pids %s" % (k + 1, n, ended, sorted(
            p for p in pids if p)), file=sys.stderr, flush=True)
    print(json.dumps({"goals": n, "ended_ok": ended, "planner_pids": sorted(p for p in pids if p),
                      "planner_restarted": len(pids) != 1, "wall_s": round(time.time() - started, 1),
                      "failures": failures[:20]}))
    return 0 if ended == n and len(pids) == 1 else 1


if __name__ == "__main__":
    sys.exit(main())

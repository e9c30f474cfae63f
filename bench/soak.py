#!/usr/bin/python3
"""Soak of the planner stack (bench/run_soak.sh starts stack.launch on the house in lockstep).

GOALS navigate goals: random destinations and Home; about 10 % invalid (unknown names, waypoints, U, unknown starts),
which must be refused naming the culprit; about 10 % cancelled mid-route, which must end preempted; every other goal
must arrive within 0.1 m with no contact. Half-way, update_map house_obstacle runs in the background while goals
go on, and once its model is swapped in the cuboid is added to the simulator. The resident memory of every node is
sampled every SAMPLE goals. The last stdout line is one JSON object.
"""
import json
import math
import os
import random
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test"))
from stack_testing import StackClient, load_nodes, state_name, wait_until  # noqa: E402

import rosgraph  # noqa: E402
import rospy  # noqa: E402
import xmlrpc.client  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from lifelong_nav.msg import NavigateGoal  # noqa: E402

NODES = ("/dqn_planner", "/path_follower", "/tb3_sim", "/transfer_manager", "/robot_state_publisher")
INVALID = [("Garage9", ""), ("V2", ""), ("V4", ""), ("U", ""), ("D3", "Cellar"), ("", "")]


def rss_kb(node):
    """VmRSS of a node's process (kB), or None while it is down."""
    try:
        uri = rosgraph.Master("/soak").lookupNode(node)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/soak")
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except Exception:  # noqa: BLE001 -- a node that is down, or a process that just ended
        return None
    return None


class Failures(list):
    """Each failure also goes to stderr as it happens: a long soak shows what went wrong without waiting."""

    def append(self, f):
        sys.stderr.write("soak: FAILED %s\n" % json.dumps(f))
        list.append(self, f)


class MapChange(object):
    """Half-way, update_map house_obstacle runs in the background while goals go on; once its answer is in and the
    robot is at a destination, the cuboid is added to the simulator."""

    def __init__(self, stack):
        self.stack = stack
        self.update = {}
        self.updater = None
        self.cuboid_added = False

    def _do_update(self):
        self.update["response"] = self.stack.update_map(map_name="house_obstacle")

    def step(self, k, goals_total, dests, failures):
        """Before goal k: start the update at the half, add the cuboid once it is done."""
        if k == goals_total // 2:
            self.updater = threading.Thread(target=self._do_update)
            self.updater.start()
        if (self.updater is not None and not self.updater.is_alive() and not self.cuboid_added
                and self.stack.current_node in dests):
            r = self.update.get("response")
            if not (r and r.success and r.swapped):
                failures.append({"goal": k, "what": "update_map", "message": r.message if r else "no answer"})
            self.stack.add_obstacle(name="cuboid", x=5.5, y=0.0, size_x=0.6, size_y=1.5, yaw=0.0)
            self.cuboid_added = True

    def join(self):
        if self.updater is not None:
            self.updater.join()

    @property
    def swapped(self):
        return bool(self.update.get("response") and self.update["response"].swapped)


def memory_sample(goal, t0):
    """The resident memory of every node before goal `goal`."""
    return {"goal": goal, "wall_s": round(time.time() - t0, 1), "rss_kb": {n: rss_kb(n) for n in NODES}}


def invalid_goal(stack, goal, start, k, counts, failures):
    """An invalid goal must be refused naming the culprit."""
    counts["invalid"] += 1
    state, result, _ = stack.navigate(goal, start)
    culprit = start or goal or "empty goal"
    if state == GoalStatus.ABORTED and culprit in result.message:
        counts["refused_naming"] += 1
    else:
        failures.append({"goal": k, "what": "invalid %r/%r" % (goal, start), "state": state_name(state),
                         "message": result.message})


def cancelled_goal(stack, goal, k, counts, failures):
    """A goal cancelled once it is under way (a fifth of the route) must end preempted."""
    counts["cancelled"] += 1
    progress = []
    stack.nav.send_goal(NavigateGoal(goal=goal), feedback_cb=lambda f: progress.append(f.progress))
    try:
        wait_until(lambda: (progress and progress[-1] > 0.2) or
                   stack.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), 120, "progress")
    except AssertionError:
        pass
    stack.nav.cancel_goal()
    wait_until(lambda: stack.nav.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE,
                                                     GoalStatus.PREEMPTING), 60, "the cancel")
    state = stack.nav.get_state()
    if state in (GoalStatus.PREEMPTED, GoalStatus.SUCCEEDED):  # already there when the cancel came
        counts["preempted"] += 1
    else:
        failures.append({"goal": k, "what": "cancel %s" % goal, "state": state_name(state)})


def valid_goal(stack, nodes, goal, k, counts, failures):
    """A valid goal must arrive within 0.1 m with no contact."""
    counts["valid"] += 1
    contacts = stack.collisions
    state, result, _ = stack.navigate(goal)
    x, y = stack.position()
    d = math.hypot(x - nodes[goal]["x"], y - nodes[goal]["y"])
    if state == GoalStatus.SUCCEEDED and d <= 0.1 and stack.collisions == contacts:
        counts["arrived"] += 1
    else:
        failures.append({"goal": k, "what": goal, "state": state_name(state), "message": result.message,
                         "distance_m": d, "contacts": stack.collisions - contacts})


def memory_growth(memory, goals_total, sample_every):
    """Per node, the resident memory from the first sample after the map update to the end."""
    growth = {}
    for n in NODES:
        # From the first sample after the warm-up (and after the map update, which loads a second model) to the end.
        series = [m["rss_kb"][n] for m in memory if m["rss_kb"][n]]
        after = [m["rss_kb"][n] for m in memory if m["rss_kb"][n] and m["goal"] >= goals_total // 2 + sample_every]
        if series and len(after) >= 2:
            growth[n] = {"first_kb": series[1] if len(series) > 1 else series[0], "after_update_kb": after[0],
                         "last_kb": series[-1], "growth_after_update": after[-1] / after[0] - 1.0}
    return growth


def main():
    goals_total = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    sample_every = int(sys.argv[3]) if len(sys.argv) > 3 else 50
    rospy.init_node("soak")
    nodes = load_nodes(sys.argv[1])
    dests = [n for n, v in nodes.items() if v["kind"] == "destination"]
    stack = StackClient()
    rng = random.Random(7)
    counts = {"valid": 0, "arrived": 0, "invalid": 0, "refused_naming": 0, "cancelled": 0, "preempted": 0}
    memory = []
    failures = Failures()
    t0 = time.time()
    change = MapChange(stack)
    for k in range(goals_total):
        if k % sample_every == 0:
            memory.append(memory_sample(k, t0))
            sys.stderr.write("soak: %d/%d goals, %.0f s, %s\n" % (k, goals_total, time.time() - t0, counts))
        change.step(k, goals_total, dests, failures)
        roll = rng.random()
        if roll < 0.1:
            goal, start = rng.choice(INVALID)
            invalid_goal(stack, goal, start, k, counts, failures)
            continue
        goal = rng.choice(dests + ["Home"])
        if roll < 0.2:
            cancelled_goal(stack, goal, k, counts, failures)
            continue
        valid_goal(stack, nodes, goal, k, counts, failures)
    change.join()
    memory.append(memory_sample(goals_total, t0))
    growth = memory_growth(memory, goals_total, sample_every)
    print(json.dumps({"goals": goals_total, "nodes": list(NODES), "counts": counts, "failures": failures,
                      "memory": memory, "growth": growth, "wall_s": time.time() - t0,
                      "update": {"swapped": change.swapped}}))
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())

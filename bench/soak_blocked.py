#!/usr/bin/python3
"""Soak of blocked corridors (bench/run_soak.sh, second part; docs/lifelong.md "Blocked corridors").

  soak_blocked.py MAP GOALS BLOCK_EVERY

GOALS navigate goals to random destinations of MAP on a running stack.launch. Every BLOCK_EVERY goals the box of
the period before is removed, every blocked corridor reopened (dqn_planner/reopen), and a new box put across the
middle of a random corridor on a loop (one whose loss leaves every node joined to Home). Every goal must either
arrive (within 0.1 m, no contact) or abort naming a blocked corridor whose loss really cuts the goal off from where
the robot was. The resident memory of every node is sampled at each period. The last stdout line is one JSON
object.
"""
import json
import math
import os
import random
import re
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "test"))
sys.path.insert(0, HERE)
from soak import NODES, rss_kb  # noqa: E402
from stack_testing import StackClient, load_nodes, state_name, wait_until  # noqa: E402

import rospy  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from lifelong_nav import _core  # noqa: E402
from lifelong_nav.msg import BlockedEdges  # noqa: E402
from lifelong_nav.srv import RemoveObstacle, Reopen  # noqa: E402


def midpoint(poly):
    lengths = [math.hypot(q[0] - p[0], q[1] - p[1]) for p, q in zip(poly, poly[1:])]
    half = sum(lengths) / 2.0
    for (p, q), seg in zip(zip(poly, poly[1:]), lengths):
        if half <= seg:
            t = half / seg
            return p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])
        half -= seg
    return poly[-1]


class BlockedSoak(object):
    """The soak's state on a running stack: the map, the box of the current period, the counts, the failures and
    the memory samples."""

    def __init__(self, map_path, goals_total, every):
        self.map_path, self.goals_total, self.every = map_path, goals_total, every
        self.nodes = load_nodes(map_path)
        self.core = _core.TopoMap.load(map_path)
        self.dests = [n for n, v in self.nodes.items() if v["kind"] == "destination"]
        self.loop_edges = [e for e in range(len(self.core.edges)) if not _core.cut_off_without(self.core, [e])]
        if not self.loop_edges:
            raise SystemExit("soak_blocked: %s has no corridor on a loop" % map_path)
        self.stack = StackClient()
        self.blocked = []
        rospy.Subscriber("/dqn_planner/blocked_edges", BlockedEdges, self.blocked.append)
        self.reopen = rospy.ServiceProxy("/dqn_planner/reopen", Reopen)
        self.remove = rospy.ServiceProxy("/tb3_sim/remove_obstacle", RemoveObstacle)
        self.rng = random.Random(11)
        self.counts = {"goals": 0, "arrived": 0, "aborted_cut_off": 0, "detours": 0, "boxes": 0}
        self.failures, self.memory, self.boxes = [], [], []
        self.t0 = time.time()
        self.box = None

    def run(self):
        for k in range(self.goals_total):
            if k % self.every == 0:
                self.new_period(k)
            self.goal(k)
        self.memory.append({"goal": self.goals_total, "wall_s": round(time.time() - self.t0, 1),
                            "rss_kb": {n: rss_kb(n) for n in NODES}})

    def new_period(self, k):
        """Sample the memory, take the last box away and reopen every corridor, then put a box across the middle
        of a random corridor on a loop."""
        counts, core = self.counts, self.core
        self.memory.append({"goal": k, "wall_s": round(time.time() - self.t0, 1), "detours": counts["detours"],
                            "rss_kb": {n: rss_kb(n) for n in NODES}})
        if self.box:
            self.remove(name="box")
            r = self.reopen(from_node="", to_node="")
            if not r.success:
                self.failures.append({"goal": k, "what": "reopen", "message": r.message})
            wait_until(lambda: self.blocked and not self.blocked[-1].edges, 3600,
                       "blocked_edges empty after reopening")
        e = self.rng.choice(self.loop_edges)
        x, y = midpoint(_core.route_poses(core, [core.edges[e].a, core.edges[e].b]))
        self.box = {"goal": k, "edge": "%s-%s" % (core.state_name(core.edges[e].a), core.state_name(core.edges[e].b)),
                    "x": x, "y": y}
        self.stack.add_obstacle(name="box", x=x, y=y, size_x=0.5, size_y=0.5, yaw=0.0)
        self.boxes.append(self.box)
        counts["boxes"] += 1
        sys.stderr.write("soak_blocked: %d/%d goals, %.0f s, box across %s; %s\n"
                         % (k, self.goals_total, time.time() - self.t0, self.box["edge"], counts))

    def goal(self, k):
        """Goal k to a random destination: it arrives, or aborts naming a blocked corridor that cuts it off."""
        stack, counts, nodes = self.stack, self.counts, self.nodes
        goal = self.rng.choice(self.dests)
        start = stack.current_node
        counts["goals"] += 1
        contacts = stack.collisions
        state, result, _ = stack.navigate(goal, timeout=3600.0)
        x, y = stack.position()
        d = math.hypot(x - nodes[goal]["x"], y - nodes[goal]["y"])
        if state == GoalStatus.SUCCEEDED and d <= 0.1 and stack.collisions == contacts:
            counts["arrived"] += 1
            counts["detours"] += "detour around blocked" in result.message
            return
        cut_off = self.cut_off(goal, start, result.message)
        if state == GoalStatus.ABORTED and cut_off and stack.collisions == contacts:
            counts["aborted_cut_off"] += 1
        else:
            self.failures.append({"goal": k, "what": goal, "from": start, "state": state_name(state),
                                  "message": result.message, "distance_m": d,
                                  "contacts": stack.collisions - contacts})
            sys.stderr.write("soak_blocked: FAILED %s\n" % json.dumps(self.failures[-1]))

    def cut_off(self, goal, start, message):
        """Whether the last corridor the message names as blocked, with those the planner has blocked, cuts the
        goal (or the start) off."""
        core, blocked = self.core, self.blocked
        named = re.findall(r"blocked (?:between )?(\w+)(?:-| and )(\w+)", message)
        cut_off = False
        for a, b in named:
            try:
                cut = [_core.edge_named(core, a, b)] + [_core.edge_named(core, be.from_node, be.to_node)
                                                         for be in (blocked[-1].edges if blocked else [])]
            except ValueError:
                continue
            s = core.find(start) if start and start != "none" else -1
            gone = {core.state_name(i) for i in _core.cut_off_without(core, cut)}
            cut_off = goal in gone or (s >= 0 and start in gone)
        return cut_off

    def growth(self):
        """Per node, the resident memory over the second half of the soak."""
        growth = {}
        for n in NODES:
            series = [m["rss_kb"][n] for m in self.memory if m["rss_kb"][n]]
            half = [m["rss_kb"][n] for m in self.memory if m["rss_kb"][n] and m["goal"] >= self.goals_total // 2]
            if len(series) >= 3 and len(half) >= 2:
                # Over the second half: by then relearns have run (a second model loaded, the manager's first record
                # plotted), so what still grows is what a longer run would keep growing.
                growth[n] = {"start_kb": series[0], "half_kb": half[0], "last_kb": half[-1],
                             "growth": half[-1] / half[0] - 1.0}
        return growth


def main():
    map_path, goals_total, every = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    rospy.init_node("soak_blocked")
    soak = BlockedSoak(map_path, goals_total, every)
    soak.run()
    print(json.dumps({"map": map_path, "goals": goals_total, "block_every": every, "counts": soak.counts,
                      "boxes": soak.boxes, "failures": soak.failures, "memory": soak.memory, "growth": soak.growth(),
                      "wall_s": time.time() - soak.t0}))
    return 0 if not soak.failures else 1


if __name__ == "__main__":
    sys.exit(main())

#!/bin/bash
# One goal around a blocked corridor on a graph map, as an outside check does it (docs/lifelong.md, "Measured"):
# one stack.launch on MAP (the planner trains it at start-up), a box across the middle of the model's route from
# Home to GOAL (default: the destination farthest from Home), on the middle-most leg that has a detour, then ONE
# navigate goal and nothing else. Passes (exit 0) when the goal arrives with 0 contacts and the next plan from Home
# no longer crosses the boxed leg.
#
#   bench/run_blocked_check.sh MAP.yaml [GOAL]      (BUILD_DIR default ./build; work files in $BUILD_DIR/bench/check)
set -u
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(dirname "$HERE")"
MAP="$(realpath "${1:?usage: run_blocked_check.sh MAP.yaml [GOAL]}")"
BUILD_DIR="$(realpath "${BUILD_DIR:-$ROOT/build}")"
W="$BUILD_DIR/bench/check/$(basename "$MAP" .yaml)"
rm -rf "$W"
mkdir -p "$W"
# shellcheck source=../tools/stack_env.sh
source "$ROOT/tools/stack_env.sh"
stack_env "$BUILD_DIR" "$W" || exit 1
trap stop_groups EXIT
# Home by its name in the map (grid_to_topomap's --home names it after a place, willow's is Lobby).
HOME_NODE="$(/usr/bin/python3 -c 'import sys; from lifelong_nav import _core; m = _core.TopoMap.load(sys.argv[1]); print(m.state_name(m.home))' "$MAP")" || exit 1
GOAL="${2:-$(/usr/bin/python3 - "$MAP" <<'PY'
import sys
from lifelong_nav import _core
m = _core.TopoMap.load(sys.argv[1])
sp = _core.ShortestPaths(m)
print(m.state_name(max(m.goals, key=lambda g: sp.length(m.home, g))))
PY
)}"
t0=$(date +%s)
start_stack "$W/launch.log" map:="$MAP" state_dir:="$W/state"
wait_services 3000 /transfer_manager/update_map /dqn_planner/plan /tb3_sim/add_obstacle || {
  tail -n 20 "$W/launch.log" >&2; exit 1; }
# The planner trains the map at start-up; plan answers once it serves a model (at most 1200 s of wall time).
until rosrun lifelong_nav stack_client plan "$HOME_NODE" "$GOAL" > "$W/plan_before.json" 2> /dev/null; do
  if (( $(date +%s) - t0 > 1200 )); then
    echo "run_blocked_check: no plan $HOME_NODE -> $GOAL after 1200 s: $(cat "$W/plan_before.json")" >&2; exit 1
  fi
  sleep 5
done
echo "run_blocked_check: stack up, map trained, after $(( $(date +%s) - t0 )) s (wall)"
read -r A B X Y YAW < <(/usr/bin/python3 - "$MAP" "$W/plan_before.json" <<'PY'
import json, math, sys
from lifelong_nav import _core
core = _core.TopoMap.load(sys.argv[1])
route = json.load(open(sys.argv[2]))["node_path"]
mid = len(route) // 2
for i in sorted(range(1, len(route)), key=lambda k: abs(k - mid)):  # the middle-most leg with a detour
    a, b = route[i - 1], route[i]
    e = core.edge_between(core.find(a), core.find(b)) if a != b else -1
    if e >= 0 and not _core.cut_off_without(core, [e]):
        break
else:
    sys.exit("run_blocked_check: no leg of the route %s has a detour" % " ".join(route))
edge = core.edges[e]
pts = [(core.node(edge.a).x, core.node(edge.a).y)] + [tuple(v) for v in edge.via] + [(core.node(edge.b).x,
                                                                                     core.node(edge.b).y)]
(x0, y0), (x1, y1) = max(zip(pts, pts[1:]), key=lambda s: math.hypot(s[1][0] - s[0][0], s[1][1] - s[0][1]))
print(a, b, "%.3f %.3f %.4f" % ((x0 + x1) / 2, (y0 + y1) / 2, math.atan2(y1 - y0, x1 - x0)))
PY
)
[ -n "${YAW:-}" ] || exit 1
echo "run_blocked_check: a box across $A-$B at ($X, $Y), then one navigate goal to $GOAL"
rosservice call /tb3_sim/add_obstacle "{name: check_box, x: $X, y: $Y, size_x: 0.3, size_y: 1.8, yaw: $YAW}" || exit 1
rosrun lifelong_nav stack_client --wall-timeout 3000 navigate "$GOAL" --out "$W/navigate.json" > /dev/null
rc=$?
rosrun lifelong_nav stack_client plan "$HOME_NODE" "$GOAL" > "$W/plan_after.json" || exit 1
/usr/bin/python3 - "$W/navigate.json" "$W/plan_after.json" "$A" "$B" "$rc" <<'PY'
import json, sys
nav, plan = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
a, b, rc = sys.argv[3], sys.argv[4], int(sys.argv[5])
route = plan["node_path"]
crosses = any({route[i], route[i + 1]} == {a, b} for i in range(len(route) - 1))
blocked = [t for t in nav["timeline"] if t["event"].startswith("blocked ")]
detour = [t for t in nav["timeline"] if t["event"].startswith("relearned without")]
print("run_blocked_check: %s (%s); %d contacts, %.3f m from the goal, %.0f s wall" % (
    nav["outcome"], nav["message"], nav["contacts"], nav["final_distance_m"], nav["wall_time_s"]))
if blocked and detour:
    print("run_blocked_check: BLOCKED -> on by the detour %.1f s (wall)" % (detour[0]["wall_s"] - blocked[0]["wall_s"]))
print("run_blocked_check: the next plan from %s: %s" % (route[0], " ".join(route)))
ok = rc == 0 and nav["arrived"] and nav["contacts"] == 0 and not crosses
print("run_blocked_check: %s" % ("PASS" if ok else "FAIL"))
sys.exit(0 if ok else 1)
PY

#!/usr/bin/env bash
# The planner stack's response times (make bench): stack.launch on the hospital at real-time factor 1, then
# bench/planner_bench: dqn_planner/plan round trips and the time from an accepted navigate goal to the first
# non-zero cmd_vel. Writes docs/bench_planner.md and $BUILD_DIR/bench/planner/planner.json.
#   BUILD_DIR (default <repo>/build), PLAN_CALLS (1000), GOALS (20)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="$(cd "${BUILD_DIR:-$ROOT/build}" && pwd)"
OUT="$BUILD_DIR/bench/planner"
rm -rf "$OUT" && mkdir -p "$OUT"
# shellcheck source=../tools/stack_env.sh
source "$ROOT/tools/stack_env.sh"
stack_env "$BUILD_DIR" "$OUT"
trap stop_groups EXIT
start_stack "$OUT/stack.log" map:="$ROOT/maps/hospital.yaml" real_time_factor:=1 state_dir:="$OUT/state"
# Up (and /use_sim_time set) before the client starts: it reads /use_sim_time once.
wait_services 600 /dqn_planner/plan || { tail -n 20 "$OUT/stack.log" >&2; echo "bench: the stack did not come up" >&2; exit 1; }
echo "bench: planner round trips (hospital, stack at real-time factor 1)" >&2
"$BUILD_DIR/bench/planner_bench" "${PLAN_CALLS:-1000}" "${GOALS:-20}" | tail -n 1 > "$OUT/planner.json"
rollout="$BUILD_DIR/bench/dqn/throughput_native.json"
/usr/bin/python3 - "$OUT/planner.json" "$rollout" "$ROOT/docs/bench_planner.md" <<'PY'
import json, os, platform, subprocess, sys, time
j = json.load(open(sys.argv[1]))
roll = json.load(open(sys.argv[2])) if os.path.exists(sys.argv[2]) else {}
load = os.getloadavg()[0]
cpu = subprocess.run(["sh", "-c", "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"], stdout=subprocess.PIPE,
                     universal_newlines=True).stdout.strip()
rows = [
    ("`dqn_planner/plan` round trip, p50 (%d calls, persistent connection, loopback)" % j["plan_calls"],
     "%.0f µs" % j["plan_p50_us"], ""),
    ("`dqn_planner/plan` round trip, p99", "%.0f µs" % j["plan_p99_us"],
     "target ≤ 2 ms: %s" % ("met" if j["plan_p99_us"] <= 2000 else "NOT met")),
    ("`dqn_planner/plan` round trip, max", "%.0f µs" % j["plan_max_us"], ""),
    ("navigate goal sent (≥ accepted) → first non-zero `cmd_vel`, median over %d goals (wall)" % j["goals"],
     "%.1f ms" % j["first_cmd_wall_ms_p50"], "max %.1f ms" % j["first_cmd_wall_ms_max"]),
    ("the same in sim time", "%.1f ms" % j["first_cmd_sim_ms_p50"], "max %.1f ms" % j["first_cmd_sim_ms_max"]),
]
r = roll.get("rollout") or {}
if "us_per_rollout" in r:
    rows.append(("greedy rollout alone (RoutePlanner::route, hospital, every pair; native build's dqn_bench)",
                 "%.1f µs" % r["us_per_rollout"], "target ≤ 50 µs: %s" % ("met" if r["us_per_rollout"] <= 50 else "NOT met")))
md = ["# Planner stack response times", "",
      "Written by `bench/run_planner_bench.sh` (`make bench`) on %s UTC; %s, %d logical CPUs, load average %.2f at "
      "the end. The stack (`stack.launch`) runs on the hospital map (%d states) at real-time factor 1; "
      "`bench/planner_bench` is a roscpp client on the same machine." % (
          time.strftime("%Y-%m-%d %H:%M", time.gmtime()), cpu, os.cpu_count(), load, j["states"]), "",
      "| measurement | value | note |", "|---|---|---|"]
md += ["| %s | %s | %s |" % r for r in rows]
md += ["", "%d plan calls failed; %d of %d goals produced no motion within 20 s." % (
    j["plan_failed"], j["goals_without_motion"], j["goals"]),
       "The path follower drives a new path at once (one control step on its arrival), not at the next tick of its "
       "20 Hz control loop. Sim time advances in physics steps of 5 ms.", ""]
open(sys.argv[3] + ".tmp", "w").write("\n".join(md))
os.replace(sys.argv[3] + ".tmp", sys.argv[3])
PY
echo "bench: wrote docs/bench_planner.md" >&2

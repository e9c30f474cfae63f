#!/bin/bash
# make demo (docs/cli.md): validate and render the shipped maps, check the BFS oracle on every map, train the house,
# then, as a user would through the planner stack (stack.launch, docs/ros_api.md): navigate Home->D5 and Home->D4,
# add the cuboid to the simulator, update_map house_obstacle (beta-decay transfer by the transfer manager), navigate
# both again around the obstacle; then on house_loop block the hall while the robot drives (the planner finds it,
# relearns and drives around it in the same goal, no call made) and reopen it; write $BUILD_DIR/demo/report.md.
#
#   BUILD_DIR=build bash tools/demo.sh
#
# Environment: BUILD_DIR (default ./build), DEMO_RTF (simulator real-time factor, default 0: lockstep; see below),
# DEMO_SEED (training seed, default 0). Exit status 0 only when every step passed: each tool succeeded, each drive
# arrived within 0.1 m of its goal with zero contacts, and the routes after the change go around the obstacle.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="$(cd "${BUILD_DIR:-$ROOT/build}" && pwd)"
OUT="$BUILD_DIR/demo"
SEED="${DEMO_SEED:-0}"
# Real-time factor 0: the simulator runs as fast as the path follower's control loop allows (lockstep on its
# cmd_vel, docs/sim.md), so the loop stays closed however busy the machine is.
RTF="${DEMO_RTF:-0}"
PY=/usr/bin/python3
MAPS="$ROOT/maps"

# shellcheck source=stack_env.sh
source "$ROOT/tools/stack_env.sh"
rm -rf "$OUT"
mkdir -p "$OUT/logs" "$OUT/maps" "$OUT/runs"
stack_env "$BUILD_DIR" "$OUT"
PYTHONPATH="$ROOT/src:${PYTHONPATH:-}"
export PYTHONPATH

T0=$(date +%s%N)
STEP=0
NSTEPS=16
elapsed() {
  local ds=$((($(date +%s%N) - T0) / 100000000))
  printf '%d.%d' $((ds / 10)) $((ds % 10))
}
say() { echo "[demo $(elapsed)s] $*"; }
fail() {
  echo "[demo $(elapsed)s] FAILED: $*" >&2
  exit 1
}
# run NAME CMD...: stdout -> $OUT/runs/NAME.json (last line), stderr -> $OUT/logs/NAME.log; a failure shows the log.
run() {
  local name="$1"
  shift
  # stdin from /dev/null: rosrun asks on stdin when a name is ambiguous; the demo must fail, not hang.
  if ! "$@" > "$OUT/runs/$name.out" 2> "$OUT/logs/$name.log" < /dev/null; then
    echo "[demo $(elapsed)s] FAILED: $name: $*" >&2
    tail -n 15 "$OUT/logs/$name.log" | sed 's/^/    | /' >&2
    exit 1
  fi
  tail -n 1 "$OUT/runs/$name.out" > "$OUT/runs/$name.json"
  rm -f "$OUT/runs/$name.out"
}
step() {
  STEP=$((STEP + 1))
  say "[$STEP/$NSTEPS] $*"
}
# jget FILE EXPR: evaluate a Python expression over the JSON object `j` of FILE.
jget() { "$PY" -c 'import json,sys; j=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' "$1" "$2"; }

# --- the stack, in the background, on a master of our own (tools/stack_env.sh) ------------------------------------
cleanup() {
  local rc=$?
  stop_groups
  if [ "$rc" -ne 0 ]; then
    echo "[demo] FAILED (exit $rc); logs in $OUT/logs" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# start_stack_on MAP MODEL: stack.launch (simulator, follower, planner serving MODEL, transfer manager).
start_stack_on() {
  local map="$1" model="$2"
  start_stack "$OUT/logs/roslaunch.log" map:="$map" model:="$model" real_time_factor:="$RTF" state_dir:="$OUT/state"
  if ! wait_services 300 /transfer_manager/update_map /dqn_planner/plan; then
    tail -n 20 "$OUT/logs/roslaunch.log" >&2
    fail "the stack did not come up within 60 s"
  fi
  say "  stack up: master $ROS_MASTER_URI, map $(basename "$map"), real-time factor $RTF (pid $STACK_PID)"
}

# drive NAME GOAL: a dqn_planner/navigate goal through stack_client; checks arrival within 0.1 m and zero contacts.
drive() {
  local name="$1" goal="$2"
  if ! rosrun lifelong_nav stack_client navigate "$goal" --out "$OUT/runs/$name.json" \
    --odom-csv "$OUT/runs/$name.odom.csv" > /dev/null 2> "$OUT/logs/$name.log" < /dev/null; then
    tail -n 10 "$OUT/logs/$name.log" | sed 's/^/    | /' >&2
    fail "drive $name did not arrive cleanly (see $OUT/runs/$name.json and $OUT/logs/roslaunch.log)"
  fi
  say "  $name: $(jget "$OUT/runs/$name.json" '" -> ".join(j["node_path"]) + ": arrived %.3f m from the goal, %d contacts, %.0f s sim in %.1f s wall, %.1f m driven" % (j["final_distance_m"], j["contacts"], j["sim_time_s"], j["wall_time_s"], j["driven_length_m"])')"
}

# --- 1. the shipped maps ------------------------------------------------------------------------------------------
step "validate the shipped maps"
for m in house house_obstacle hospital maze; do
  run "validate_$m" rosrun lifelong_nav validate_map "$MAPS/$m.yaml"
  say "  $m: $(jget "$OUT/runs/validate_$m.json" '"%d nodes + U = %d states, %d destinations, %d waypoints, depth %d" % (j["nodes"], j["states"], j["goals"], j["waypoints"], j["depth"])')"
done

step "render the shipped maps (tree + floor plan)"
for m in house house_obstacle hospital maze; do
  run "render_$m" rosrun lifelong_nav render_map "$MAPS/$m.yaml" --out-dir "$OUT/maps"
done
say "  $(ls "$OUT/maps" | wc -l) PNGs in $OUT/maps"

step "evaluate the BFS oracle on every map"
for m in house house_obstacle hospital maze; do
  run "oracle_$m" rosrun lifelong_nav plan_route --map "$MAPS/$m.yaml" --oracle --all-pairs
  ok=$(jget "$OUT/runs/oracle_$m.json" 'j["test_success_rate"] == 1 and j["optimal_path_rate"] == 1')
  say "  $m: $(jget "$OUT/runs/oracle_$m.json" '"%d pairs, test success %.0f %%, optimal %.0f %%" % (j["pairs"], 100 * j["test_success_rate"], 100 * j["optimal_path_rate"])')"
  [ "$ok" = True ] || fail "the BFS oracle is not perfect on $m"
done

# --- 2. train the house and drive it ------------------------------------------------------------------------------
step "train the house (profile fast, seed $SEED)"
run train_house rosrun lifelong_nav train --map "$MAPS/house.yaml" --profile fast --seed "$SEED" \
  --out "$OUT/house.model" --log "$OUT/runs/train_house.episodes.csv" --curve "$OUT/runs/train_house.curve.csv"
say "  $(jget "$OUT/runs/train_house.json" '"%d episodes, %d env steps, %d updates in %.2f s: test success %.1f %%, optimal %.1f %%" % (j["episodes"], j["env_steps"], j["updates"], j["wall_s"], 100 * j["test_success_rate"], 100 * j["optimal_path_rate"])')"

step "evaluate the house model"
run eval_house rosrun lifelong_nav evaluate --map "$MAPS/house.yaml" --model "$OUT/house.model"
say "  house: $(jget "$OUT/runs/eval_house.json" '"%d pairs, test success %.1f %%, optimal %.1f %%" % (j["pairs"], 100 * j["test_success_rate"], 100 * j["optimal_path_rate"])')"

step "start the stack: stack.launch map:=house model:=house.model (tb3_sim, path_follower, dqn_planner, transfer_manager)"
start_stack_on "$MAPS/house.yaml" "$OUT/house.model"

step "navigate Home->D5 and Home->D4 (dqn_planner/navigate, back Home in between)"
drive drive_before_D5 D5
drive home_1 Home
drive drive_before_D4 D4
drive home_2 Home

# --- 3. the house changes: a cuboid blocks the hall between V1 and V2 ---------------------------------------------
step "add the cuboid of house_obstacle_world.yaml to the running simulator (tb3_sim/add_obstacle)"
run add_cuboid rosrun lifelong_nav stack_client add-obstacle --world "$MAPS/house_obstacle_world.yaml" --name cuboid
say "  $(jget "$OUT/runs/add_cuboid.json" '"cuboid at (%.2f, %.2f), %.2f x %.2f m" % (j["x"], j["y"], j["size_x"], j["size_y"])') on the old route V1-V2"

step "update_map house_obstacle (transfer_manager: beta-decay transfer through dqn_planner/train, swap)"
run update_map rosrun lifelong_nav stack_client update-map house_obstacle
say "  $(jget "$OUT/runs/update_map.json" '"beta0 %.3f, test success %.1f %%, swapped %s" % (j["beta0"], 100 * j["test_success_rate"], j["swapped"])')"
[ "$(jget "$OUT/runs/update_map.json" 'j["swapped"]')" = True ] || fail "the transferred model was not swapped in"
RECORD="$(ls -d "$OUT"/state/history/*_house_obstacle | tail -n 1)"
MODEL_AFTER="$(jget "$RECORD/summary.json" 'j["model"]')"
say "  lifelong record: $RECORD"

step "for comparison: train house_obstacle from scratch (transfer --variant none, same seed and profile)"
run scratch rosrun lifelong_nav transfer --source-map "$MAPS/house.yaml" --source-model "$OUT/house.model" \
  --map "$MAPS/house_obstacle.yaml" --variant none --profile fast --seed 0 \
  --out "$OUT/house_obstacle_scratch.model" --log "$OUT/runs/scratch.episodes.csv" --curve "$OUT/runs/scratch.curve.csv"
say "  $(jget "$OUT/runs/scratch.json" '"%d episodes in %.2f s: test success %.1f %%, jumpstart %s, time to threshold %s, to converge %s" % (j["episodes"], j["wall_s"], 100 * j["test_success_rate"], j["jumpstart"], j["time_to_threshold"], j["time_to_converge"])')"

step "evaluate the served model on house_obstacle"
run eval_house_obstacle rosrun lifelong_nav evaluate --map "$MAPS/house_obstacle.yaml" --model "$MODEL_AFTER"
say "  house_obstacle: $(jget "$OUT/runs/eval_house_obstacle.json" '"%d pairs, test success %.1f %%, optimal %.1f %%" % (j["pairs"], 100 * j["test_success_rate"], 100 * j["optimal_path_rate"])')"

step "navigate Home->D5 and Home->D4 around the cuboid"
drive drive_after_D5 D5
drive home_3 Home
drive drive_after_D4 D4
for g in D5 D4; do
  around=$(jget "$OUT/runs/drive_after_$g.json" 'all(n in j["node_path"] for n in ("X1", "X2", "X3", "X4"))')
  [ "$around" = True ] || fail "the route Home->$g after the change does not detour through X1-X4"
done

step "stop the stack"
stop_groups

# --- 4. house_loop: a corridor blocked while driving, found, relearned and driven around (docs/lifelong.md) ------
step "house_loop: train it, start the stack, and block the hall X1-X4 while the robot drives Home->D3"
run train_loop rosrun lifelong_nav train --map "$MAPS/house_loop.yaml" --profile fast --seed "$SEED" \
  --out "$OUT/house_loop.model"
start_stack_on "$MAPS/house_loop.yaml" "$OUT/house_loop.model"
if ! rosrun lifelong_nav stack_client navigate D3 --box hall_box 5.55 0.0 0.4 1.6 --box-when-next X1 \
  --out "$OUT/runs/loop_blocked_D3.json" --odom-csv "$OUT/runs/loop_blocked_D3.odom.csv" \
  > /dev/null 2> "$OUT/logs/loop_blocked_D3.log" < /dev/null; then
  tail -n 15 "$OUT/logs/loop_blocked_D3.log" | sed 's/^/    | /' >&2
  fail "the blocked goal did not arrive cleanly (see $OUT/runs/loop_blocked_D3.json)"
fi
sed -n 's/^stack_client: D3: \(\[.*\)$/  \1/p' "$OUT/logs/loop_blocked_D3.log" | while read -r line; do say "$line"; done
say "  $(jget "$OUT/runs/loop_blocked_D3.json" '" -> ".join(j["node_path"]) + ": %.3f m from the goal, %d contacts" % (j["final_distance_m"], j["contacts"])')"
[ "$(jget "$OUT/runs/loop_blocked_D3.json" '"detour around blocked X1-X4" in j["message"]')" = True ] \
  || fail "the goal did not go on by the detour: $(jget "$OUT/runs/loop_blocked_D3.json" 'j["message"]')"
BLOCKED_RECORD="$(ls -d "$OUT"/state/history/*_house_loop_blocked_X1_X4 | tail -n 1)"
say "  the change's record: $BLOCKED_RECORD"

step "house_loop: remove the box, reopen X1-X4 (dqn_planner/reopen), and go Home by the short side again"
run loop_remove rosrun lifelong_nav stack_client remove-obstacle hall_box
run loop_reopen rosrun lifelong_nav stack_client reopen X1 X4
say "  $(jget "$OUT/runs/loop_reopen.json" 'j["message"]')"
for _ in $(seq 1 120); do
  run loop_plan rosrun lifelong_nav stack_client plan D3 Home
  [ "$(jget "$OUT/runs/loop_plan.json" '"X4" in j["node_path"] and j["node_path"].index("X4") + 1 < len(j["node_path"]) and j["node_path"][j["node_path"].index("X4") + 1] == "X1"')" = True ] && break
  sleep 1
done
drive loop_reopened_Home Home
[ "$(jget "$OUT/runs/loop_reopened_Home.json" '"X2" not in j["node_path"]')" = True ] \
  || fail "after reopening, Home is still reached by the boot room"
stop_groups

# --- 5. the report ------------------------------------------------------------------------------------------------
step "write the report"
run report "$PY" "$ROOT/tools/demo_report.py" --demo-dir "$OUT" --maps "$MAPS" --rtf "$RTF" --seed "$SEED" \
  --record "$RECORD" --blocked-record "$BLOCKED_RECORD" --elapsed "$(elapsed)"
say "  report: $OUT/report.md"
for f in $(jget "$OUT/runs/report.json" '" ".join(j["figures"])'); do say "  figure: $f"; done
say "demo passed in $(elapsed) s"
echo "$OUT/report.md"

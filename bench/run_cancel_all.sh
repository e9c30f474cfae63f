#!/usr/bin/env bash
# Cancel-all during drives (docs/real_robot.md, "Fail safe"): bench/cancel_all.py sends CANCEL_GOALS navigate goals
# (default 50) to stack.launch on the house in lockstep and cancels each with an empty GoalID at a seeded moment of
# its drive; the planner must not restart. With core dumps on, a crash leaves a core file in $OUT for gdb.
# Writes $BUILD_DIR/bench/cancel_all/cancel_all.json.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="$(cd "${BUILD_DIR:-$ROOT/build}" && pwd)"
OUT="$BUILD_DIR/bench/cancel_all"
rm -rf "$OUT" && mkdir -p "$OUT"
# shellcheck source=../tools/stack_env.sh
source "$ROOT/tools/stack_env.sh"
stack_env "$BUILD_DIR" "$OUT"
trap stop_groups EXIT
ulimit -c unlimited || true
cd "$OUT"
start_stack "$OUT/stack.log" map:="$ROOT/maps/house.yaml" real_time_factor:=0 state_dir:="$OUT/state"
wait_services 600 /dqn_planner/plan \
  || { tail -n 20 "$OUT/stack.log" >&2; echo "bench: the stack did not come up" >&2; exit 1; }
status=0
/usr/bin/python3 "$HERE/cancel_all.py" "$ROOT/maps/house.yaml" "${CANCEL_GOALS:-50}" "${CANCEL_SEED:-0}" \
  > "$OUT/cancel_all.out" 2> "$OUT/cancel_all.log" || status=$?
tail -n 1 "$OUT/cancel_all.out" | tee "$OUT/cancel_all.json"
grep -c "SIGSEGV\|process has died" "$OUT/stack.log" || true
exit $status

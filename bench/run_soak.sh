#!/usr/bin/env bash
# Soak of the planner stack (make bench): bench/soak.py sends SOAK_GOALS navigate goals (default 1000) to stack.launch
# on the house in lockstep (real_time_factor 0), with invalid goals, cancels and a map update half-way, and samples
# every node's resident memory. Writes $BUILD_DIR/bench/soak/soak.json and docs/bench_soak.md.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="$(cd "${BUILD_DIR:-$ROOT/build}" && pwd)"
OUT="$BUILD_DIR/bench/soak"
GOALS="${SOAK_GOALS:-1000}"
rm -rf "$OUT" && mkdir -p "$OUT"
# shellcheck source=../tools/stack_env.sh
source "$ROOT/tools/stack_env.sh"
stack_env "$BUILD_DIR" "$OUT"
trap stop_groups EXIT
start_stack "$OUT/stack.log" map:="$ROOT/maps/house.yaml" real_time_factor:=0 state_dir:="$OUT/state"
wait_services 600 /transfer_manager/update_map /dqn_planner/plan \
  || { tail -n 20 "$OUT/stack.log" >&2; echo "bench: the stack did not come up" >&2; exit 1; }
echo "bench: soak, $GOALS navigate goals through the stack (house, lockstep)" >&2
status=0
/usr/bin/python3 "$HERE/soak.py" "$ROOT/maps/house.yaml" "$GOALS" 50 > "$OUT/soak.out" 2> "$OUT/soak.log" || status=$?
tail -n 1 "$OUT/soak.out" > "$OUT/soak.json"
/usr/bin/python3 - "$OUT/soak.json" "$ROOT/docs/bench_soak.md" <<'PY'
import json, os, sys, time
j = json.load(open(sys.argv[1]))
c = j["counts"]
md = ["# Soak of the planner stack", "",
      "Written by `bench/run_soak.sh` (`make bench`) on %s UTC, %d logical CPUs, load average %.2f at the end: "
      "%d navigate goals to `stack.launch` on the house in lockstep (real-time factor 0), in %.0f s of wall time; "
      "half-way, `update_map house_obstacle` runs while goals go on, then the cuboid is added." % (
          time.strftime("%Y-%m-%d %H:%M", time.gmtime()), os.cpu_count(), os.getloadavg()[0], j["goals"],
          j["wall_s"]), "",
      "| goals | count | ended as they should |", "|---|---|---|",
      "| valid (arrive within 0.1 m, no contact) | %d | %d |" % (c["valid"], c["arrived"]),
      "| invalid (refused, naming the culprit) | %d | %d |" % (c["invalid"], c["refused_naming"]),
      "| cancelled mid-route (preempted) | %d | %d |" % (c["cancelled"], c["preempted"]),
      "", "Map update: swapped %s." % ("yes" if j["update"]["swapped"] else "**no**"), "",
      "| node | resident memory after warm-up | after the map update | at the end | growth after the update |",
      "|---|---|---|---|---|"]
for n, g in sorted(j["growth"].items()):
    md.append("| `%s` | %.1f MB | %.1f MB | %.1f MB | %+.1f %% |" % (
        n, g["first_kb"] / 1024.0, g["after_update_kb"] / 1024.0, g["last_kb"] / 1024.0,
        100.0 * g["growth_after_update"]))
# Memory counts as flat only when it was measured: every node sampled at least twice after the map update.
measured = set(j["growth"]) == set(j["nodes"])
ok = not j["failures"] and measured and all(g["growth_after_update"] <= 0.10 for g in j["growth"].values())
if not measured:
    md.append("Memory was not measured for every node (too few goals after the map update for two samples).")
md += ["", "Targets (every goal ends as it should; no node grows by more than 10 %%): **%s**." % (
    "met" if ok else "NOT met"), ""]
if j["failures"]:
    md += ["Failures:", ""] + ["- goal %(goal)s: %(what)s" % f + (" — " + f.get("message", "")) for f in j["failures"]]
open(sys.argv[2] + ".tmp", "w").write("\n".join(md) + "\n")
os.replace(sys.argv[2] + ".tmp", sys.argv[2])
PY
echo "bench: wrote docs/bench_soak.md" >&2
stop_groups

# Part 2: blocked corridors (docs/lifelong.md). SOAK_BLOCKED_GOALS goals (default 200) on SOAK_BLOCKED_MAP (default
# maps/house_loop.yaml; the stated target is on maps/willow.yaml, whose start-up training takes its own time), a box
# across a random corridor on a loop every SOAK_BLOCK_EVERY goals (default 20), the one before removed and reopened.
BMAP="${SOAK_BLOCKED_MAP:-$ROOT/maps/house_loop.yaml}"
BGOALS="${SOAK_BLOCKED_GOALS:-200}"
BEVERY="${SOAK_BLOCK_EVERY:-20}"
STACK_PIDS=()
stack_env "$BUILD_DIR" "$OUT/blocked"
start_stack "$OUT/stack_blocked.log" map:="$BMAP" real_time_factor:=0 state_dir:="$OUT/blocked/state"
wait_services 3000 /transfer_manager/update_map /dqn_planner/plan \
  || { tail -n 20 "$OUT/stack_blocked.log" >&2; echo "bench: the stack did not come up" >&2; exit 1; }
echo "bench: soak of blocked corridors, $BGOALS goals on $(basename "$BMAP"), a box every $BEVERY" >&2
bstatus=0
/usr/bin/python3 "$HERE/soak_blocked.py" "$BMAP" "$BGOALS" "$BEVERY" > "$OUT/soak_blocked.out" \
  2> "$OUT/soak_blocked.log" || bstatus=$?
tail -n 1 "$OUT/soak_blocked.out" > "$OUT/soak_blocked.json"
/usr/bin/python3 - "$OUT/soak_blocked.json" "$ROOT/docs/bench_soak.md" <<'PY'
import json, os, sys
j = json.load(open(sys.argv[1]))
c = j["counts"]
ok = not j["failures"] and j["growth"] and all(g["growth"] <= 0.10 for g in j["growth"].values())
md = ["", "## Blocked corridors", "",
      "Written by `bench/run_soak.sh` (`bench/soak_blocked.py`, docs/lifelong.md): %d navigate goals on `%s` in "
      "lockstep, in %.0f s of wall time; every %d goals a box across the middle of a random corridor on a loop, "
      "the box before removed and every blocked corridor reopened." % (
          j["goals"], os.path.basename(j["map"]), j["wall_s"], j["block_every"]), "",
      "| goals | boxes | arrived (0.1 m, no contact) | of them by a detour | aborted naming a corridor that cuts the "
      "goal off | failures |", "|---|---|---|---|---|---|",
      "| %d | %d | %d | %d | %d | %d |" % (c["goals"], c["boxes"], c["arrived"], c["detours"], c["aborted_cut_off"],
                                         len(j["failures"])), "",
      "| node | resident memory at the start | half-way | at the end | growth over the second half |",
      "|---|---|---|---|---|"]
for n, g in sorted(j["growth"].items()):
    md.append("| `%s` | %.1f MB | %.1f MB | %.1f MB | %+.1f %% |" % (
        n, g["start_kb"] / 1024.0, g["half_kb"] / 1024.0, g["last_kb"] / 1024.0, 100.0 * g["growth"]))
md += ["", "Targets (every goal arrives or aborts naming a corridor that cuts it off; no node grows by more than "
       "10 %%): **%s**." % ("met" if ok else "NOT met"), ""]
md += ["- goal %(goal)s: %(what)s — %(state)s: %(message)s" % f for f in j["failures"]]
with open(sys.argv[2]) as f:
    text = f.read()
open(sys.argv[2] + ".tmp", "w").write(text.rstrip("\n") + "\n" + "\n".join(md) + "\n")
os.replace(sys.argv[2] + ".tmp", sys.argv[2])
PY
[ "$bstatus" -eq 0 ] || status=$bstatus
exit $status

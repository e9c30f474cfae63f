#!/bin/bash
# Simulator benchmark: real-time factor of the Bullet world at ~real_time_factor 0 (as fast as possible),
# lidar on (360 beams at 5 Hz), physics at 200 Hz, on the house and maze worlds. Writes docs/bench_sim.md.
#
#   bench/run_sim_bench.sh [BUILD_DIR] [OUT.md]     (defaults: $BUILD_DIR or build, docs/bench_sim.md)
#
# A benchmark, not a test: it never fails on a slow machine, it reports what it measured.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-${BUILD_DIR:-$ROOT/build}}"
OUT="${2:-$ROOT/docs/bench_sim.md}"
BIN="$BUILD/bench/sim_bench"
SIM_SECONDS="${SIM_BENCH_SECONDS:-600}"
if [ ! -x "$BIN" ]; then
  echo "run_sim_bench: $BIN not built (make -C $BUILD sim_bench)" >&2
  exit 2
fi

worlds=()
skipped=()
for name in house maze; do
  f="$ROOT/maps/${name}_world.yaml"
  if [ -f "$f" ]; then worlds+=("$f"); else skipped+=("$name"); fi
done
if [ ${#worlds[@]} -eq 0 ]; then
  echo "run_sim_bench: no world files found under maps/" >&2
  exit 2
fi

cmd=("$BIN" --physics-rate 200 --scan-rate 5 --seconds "$SIM_SECONDS" "${worlds[@]}")
echo "run_sim_bench: ${cmd[*]}" >&2
results="$("${cmd[@]}")"
echo "$results" >&2

CPU="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
NPROC="$(nproc)"
LOAD="$(cut -d' ' -f1-3 /proc/loadavg)"
SIM_BENCH_RESULTS="$results" /usr/bin/python3 - "$OUT" "$CPU" "$NPROC" "$LOAD" "${cmd[*]/#$ROOT\//}" "${skipped[*]:-}" <<'PY'
import datetime, json, os, sys
out, cpu, nproc, load, command, skipped = sys.argv[1:7]
rows = [json.loads(l) for l in os.environ["SIM_BENCH_RESULTS"].splitlines() if l.strip()]
lines = [
    "# Simulator benchmark (tb3_sim World, Bullet)",
    "",
    "Real-time factor (simulated seconds per wall-clock second) of the ROS-free `lifelong_nav::sim::World`",
    "stepping as fast as it can — what `tb3_sim_node` does at `~real_time_factor: 0` — with physics at",
    "200 Hz and the 360-beam lidar at 5 Hz. The robot wanders (full speed ahead, turning away from walls",
    "closer than 0.5 m), so stepping, contacts and ray casts are all exercised. Target: ≥ 100× on",
    "the house world.",
    "",
    "- command: `bench/run_sim_bench.sh` → `%s`" % command,
    "- date: %s UTC" % datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"),
    "- machine: %s, `nproc` = %s, load average at start %s (the machine is shared; figures move with load)"
    % (cpu, nproc, load),
    "",
    "| world | walls | sim s | wall s | real-time factor | µs / physics step | µs / scan (360 rays) | contacts |",
    "|---|---:|---:|---:|---:|---:|---:|---:|",
]
for r in rows:
    lines.append("| %s | %d | %.0f | %.3f | **%.0f×** | %.2f | %.1f | %d |" % (
        os.path.basename(r["world"]), r["walls"], r["sim_s"], r["wall_s"], r["real_time_factor"],
        r["us_per_step"], r["us_per_scan"], r["contacts"]))
if skipped:
    lines += ["", "Skipped (world file missing): %s." % skipped]
lines += [
    "",
    "Notes:",
    "- One thread; the figures include everything `World` does per step (drive ramp, Bullet step, contact",
    "  bookkeeping) and per scan (360 beams through Bullet's broadphase, exact box intersection).",
    "- The node adds ROS publishing (/clock, odom + tf at 50 Hz, scan at 5 Hz) on top; see docs/sim.md for",
    "  the node's own real-time factor at `~real_time_factor: 0`.",
    "- For comparison: Flatland, the closest ROS 1 2D simulator, runs at 1× by default and trades CPU",
    "  for speed linearly.",
    "",
]
with open(out, "w") as f:
    f.write("\n".join(lines))
print("run_sim_bench: wrote %s" % out, file=sys.stderr)
PY

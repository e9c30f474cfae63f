#!/usr/bin/env bash
# make bench: trainer throughput (dqn_bench), wall time to 100 % test success per map and profile, the simulator's
# real-time factor and the experiment runner's own figures. Writes docs/bench.md, docs/bench_sim.md and
# docs/bench_sweep.md (raw JSON under $BUILD_DIR/bench/).
#   BUILD_DIR      build tree (default <repo>/build) with bench/dqn_bench and devel/lib/lifelong_nav/train
#   BENCH_SECONDS  seconds per throughput measurement (default 3)
#   SWEEP_SPEEDUP  runs of tools/reproduce/dqn.yaml for the runner's 2-worker speed-up, as --only arguments
#                  (default: every stage but the maze ones, about a quarter of the DQN reproduction's time);
#                  SWEEP_SPEEDUP=all measures the whole DQN part of make reproduce (about 2 hours on 2 cores)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
BENCH="$BUILD_DIR/bench/dqn_bench"
OUT="$BUILD_DIR/bench/dqn"
[ -x "$BENCH" ] || { echo "run_bench.sh: $BENCH not found; build first" >&2; exit 2; }
mkdir -p "$OUT"
rm -f "$OUT"/*.json "$OUT"/*_eval.csv

echo "bench: dqn_bench (throughput)" >&2
"$BENCH" "${BENCH_SECONDS:-3}" | tail -n 1 > "$OUT/throughput.json"

# The train runs, one at a time (bench/dqn.yaml); their own cache, so a second make bench on the same build
# reruns only the throughput runs.
echo "bench: train runs (bench/dqn.yaml, one worker)" >&2
/usr/bin/python3 "$ROOT/scripts/sweep" "$HERE/dqn.yaml" --out "$OUT/sweep" --workers 1 --build-dir "$BUILD_DIR" \
  --cache "$BUILD_DIR/bench/cache" | tail -n 1
cp "$OUT"/sweep/runs/*.json "$OUT"/sweep/runs/*_eval.csv "$OUT"/
/usr/bin/python3 "$HERE/bench_report.py" --dir "$OUT" --out "$ROOT/docs/bench.md"
echo "bench: wrote docs/bench.md" >&2

# The experiment runner: overhead per run on loopback, and the 2-worker speed-up (docs/sweeps.md).
SPEEDUP=(--only "stage=paper_hospital,safe_paper_hospital,f9,abl,fast,t3,t1,paper_house,safe_paper_house"
         --only "map=hospital,house")
if [ "${SWEEP_SPEEDUP:-}" = all ]; then SPEEDUP=(); elif [ -n "${SWEEP_SPEEDUP:-}" ]; then
  read -r -a SPEEDUP <<< "$SWEEP_SPEEDUP"; fi
echo "bench: experiment runner (bench/sweep_bench.py ${SPEEDUP[*]})" >&2
/usr/bin/python3 "$HERE/sweep_bench.py" --build-dir "$BUILD_DIR" "${SPEEDUP[@]}" --json "$BUILD_DIR/bench/sweep.json" \
  --out "$ROOT/docs/bench_sweep.md" > /dev/null
echo "bench: wrote docs/bench_sweep.md" >&2

# Simulator real-time factor -> docs/bench_sim.md.
bash "$HERE/run_sim_bench.sh" "$BUILD_DIR"

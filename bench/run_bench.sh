#!/usr/bin/env bash
# make bench: trainer throughput (dqn_bench) and wall time to 100 % test success per map and profile.
# Writes docs/bench.md (and the raw JSON under $BUILD_DIR/bench/dqn/).
#   BUILD_DIR  build tree (default <repo>/build) with bench/dqn_bench and devel/lib/lifelong_nav/train
#   RUNS_DIR   reproduction runs to reuse for the long paper-profile runs (default $BUILD_DIR/reproduce)
#   BENCH_SECONDS  seconds per throughput measurement (default 3)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
RUNS_DIR="${RUNS_DIR:-$BUILD_DIR/reproduce}"
TRAIN="$BUILD_DIR/devel/lib/lifelong_nav/train"
BENCH="$BUILD_DIR/bench/dqn_bench"
OUT="$BUILD_DIR/bench/dqn"
for b in "$TRAIN" "$BENCH"; do [ -x "$b" ] || { echo "run_bench.sh: $b not found; build first" >&2; exit 2; }; done
mkdir -p "$OUT" "$RUNS_DIR"

echo "bench: dqn_bench (throughput)" >&2
"$BENCH" "${BENCH_SECONDS:-3}" | tail -n 1 > "$OUT/throughput.json"

# The issue's own check: env_steps / wall_s from the JSON of paper-profile training runs on the shipped maze,
# always run here (never reused), one at a time.
for s in 0 1 2; do
  echo "bench: cli_paper_maze_s$s (throughput of the train CLI)" >&2
  "$TRAIN" --map "$ROOT/maps/maze.yaml" --profile paper --episodes 14000 --seed "$s" --out "$OUT/cli_paper_maze_s$s.model" \
    --quiet | tail -n 1 > "$OUT/cli_paper_maze_s$s.json"
done

run() {  # run NAME ARGS...: reuse RUNS_DIR/NAME.json when present
  local name="$1"; shift
  if [ -s "$RUNS_DIR/$name.json" ]; then cp "$RUNS_DIR/$name.json" "$OUT/$name.json";
    [ -f "$RUNS_DIR/${name}_eval.csv" ] && cp "$RUNS_DIR/${name}_eval.csv" "$OUT/"; return 0; fi
  echo "bench: $name" >&2
  "$TRAIN" "$@" --out "$OUT/$name.model" --curve "$OUT/${name}_eval.csv" --quiet | tail -n 1 > "$OUT/$name.json"
}
for s in 0 1 2 3 4; do
  for m in house hospital maze; do run "fast_${m}_s$s" --map "$ROOT/maps/$m.yaml" --profile fast --seed "$s"; done
done
for s in 0 1 2; do
  run "paper_house_s$s" --map "$ROOT/maps/house.yaml" --profile paper --seed "$s" --eval-every 100
  run "paper_hospital_s$s" --map "$ROOT/maps/hospital.yaml" --profile paper --seed "$s" --eval-every 500
  run "paper_maze_s$s" --map "$ROOT/maps/maze.yaml" --profile paper --seed "$s" --eval-every 2000
done
/usr/bin/python3 "$HERE/bench_report.py" --dir "$OUT" --out "$ROOT/docs/bench.md"
echo "bench: wrote docs/bench.md" >&2
# Simulator real-time factor -> docs/bench_sim.md.
bash "$HERE/run_sim_bench.sh" "$BUILD_DIR"
# Fuzzing the map, world and model loaders -> docs/bench_fuzz.md (FUZZ_SECONDS per target, default 300).
bash "$HERE/run_fuzz.sh" "$BUILD_DIR"

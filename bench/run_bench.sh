#!/usr/bin/env bash
# make bench: trainer throughput (dqn_bench) in three builds, and wall time to 100 % test success per map and profile.
# Writes docs/bench.md (and the raw JSON under $BUILD_DIR/bench/dqn/).
#   BUILD_DIR  build tree (default <repo>/build) with devel/lib/lifelong_nav/train
#   RUNS_DIR   reproduction runs to reuse for the long paper-profile runs (default $BUILD_DIR/reproduce)
#   BENCH_SECONDS  seconds per throughput measurement (default 3)
#   BENCH_BUILDS   which builds of dqn_bench to run (default "baseline x86-64-v3 native")
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
RUNS_DIR="${RUNS_DIR:-$BUILD_DIR/reproduce}"
TRAIN="$BUILD_DIR/devel/lib/lifelong_nav/train"
OUT="$BUILD_DIR/bench/dqn"
SECONDS_PER="${BENCH_SECONDS:-3}"
[ -x "$TRAIN" ] || { echo "run_bench.sh: $TRAIN not found; build first" >&2; exit 2; }
mkdir -p "$OUT" "$RUNS_DIR"

# The package as catkin sees it (the Makefile's folder of links, so that the build trees stay out of it).
SRC="$BUILD_DIR/src/lifelong_nav"
[ -f "$SRC/CMakeLists.txt" ] || SRC="$ROOT"

# One build of the DQN library and dqn_bench per instruction set, each this package configured with only the core
# and DQN areas (cmake/dqn_build.cmake): "baseline" is the compiler's default target, what a binary package gets.
for name in ${BENCH_BUILDS:-baseline x86-64-v3 native}; do
  case "$name" in baseline) march="";; *) march="$name";; esac
  dir="$BUILD_DIR/bench/builds/$name"
  mkdir -p "$dir"
  echo "bench: building dqn_bench for $name" >&2
  cmake -S "$SRC" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 \
    -DCATKIN_DEVEL_PREFIX="$dir/devel" -DLN_AREAS="core;dqn" -DLN_DQN_MARCH="$march" -DLN_DQN_NATIVE=OFF \
    -DLN_DQN_KERNELS=ON -DLN_DQN_EIGEN_ONLY_TESTS=OFF -DBUILD_SHARED_LIBS=OFF > "$dir.cmake.log" 2>&1 \
    || { cat "$dir.cmake.log" >&2; exit 1; }
  cmake --build "$dir" --target lifelong_nav_dqn_bench -j"${JOBS:-2}" > "$dir.build.log" 2>&1 \
    || { tail -n 40 "$dir.build.log" >&2; exit 1; }
done

# The planner's greedy rollout is timed on a hospital model trained here (fast profile, seed 0), the same file
# for every build.
echo "bench: hospital model for the rollout timing" >&2
"$TRAIN" --map "$ROOT/maps/hospital.yaml" --profile fast --seed 0 --out "$OUT/rollout_hospital.model" --quiet \
  | tail -n 1 > "$OUT/rollout_hospital.json"

rm -f "$OUT"/throughput*.json
for name in ${BENCH_BUILDS:-baseline x86-64-v3 native}; do
  echo "bench: dqn_bench, $name build (throughput)" >&2
  "$BUILD_DIR/bench/builds/$name/bench/dqn_bench" "$SECONDS_PER" --rollout "$ROOT/maps/hospital.yaml" \
    "$OUT/rollout_hospital.model" | tail -n 1 > "$OUT/throughput_$name.json"
done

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
# The planner stack: plan round trips, goal-to-command latency (docs/bench_planner.md), and the soak of 1000 goals
# with invalid goals, cancels and a map update (docs/bench_soak.md).
BUILD_DIR="$BUILD_DIR" bash "$HERE/run_planner_bench.sh"
BUILD_DIR="$BUILD_DIR" bash "$HERE/run_soak.sh"

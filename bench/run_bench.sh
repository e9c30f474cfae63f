#!/usr/bin/env bash
# make bench: trainer throughput (dqn_bench) in three builds, wall time to 100 % test success per map and profile,
# the experiment runner's own figures, the simulator's real-time factor, fuzzing and the planner stack.
# Writes docs/bench.md, docs/bench_scale.md, docs/bench_sweep.md, docs/bench_sim.md, docs/bench_fuzz.md,
# docs/bench_planner.md and docs/bench_soak.md (raw JSON under $BUILD_DIR/bench/).
#   BUILD_DIR      build tree (default <repo>/build) with devel/lib/lifelong_nav/train
#   BENCH_SECONDS  seconds per throughput measurement (default 3)
#   BENCH_BUILDS   which builds of dqn_bench to run (default "baseline x86-64-v3 native")
#   SWEEP_SPEEDUP  runs of tools/reproduce/dqn.yaml for the runner's 2-worker speed-up, as --only arguments
#                  (default: every stage but the maze ones, about a quarter of the DQN reproduction's time);
#                  SWEEP_SPEEDUP=all measures the whole DQN part of make reproduce (about 2 hours on 2 cores)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
TRAIN="$BUILD_DIR/devel/lib/lifelong_nav/train"
OUT="$BUILD_DIR/bench/dqn"
SECONDS_PER="${BENCH_SECONDS:-3}"
[ -x "$TRAIN" ] || { echo "run_bench.sh: $TRAIN not found; build first" >&2; exit 2; }
# The experiment runner and the reports import lifelong_nav._core from the devel space.
set +u; source "$BUILD_DIR/devel/setup.bash"; set -u
mkdir -p "$OUT"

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

# The train runs, one at a time (bench/dqn.yaml); their own cache, so a second make bench on the same build
# reruns only the throughput runs.
echo "bench: train runs (bench/dqn.yaml, one worker)" >&2
/usr/bin/python3 "$ROOT/scripts/sweep" "$HERE/dqn.yaml" --out "$OUT/sweep" --workers 1 --build-dir "$BUILD_DIR" \
  --cache "$BUILD_DIR/bench/cache" | tail -n 1
cp "$OUT"/sweep/runs/*.json "$OUT"/sweep/runs/*_eval.csv "$OUT"/
/usr/bin/python3 "$HERE/bench_report.py" --dir "$OUT" --out "$ROOT/docs/bench.md"
echo "bench: wrote docs/bench.md" >&2

# How training cost grows with |S|, six maps from 15 to 1097 states (bench/scale.yaml, one worker; the 1097-state
# runs take up to an hour each) -> docs/bench_scale.md. SCALE_ONLY restricts it (bench/run_scale_bench.sh).
bash "$HERE/run_scale_bench.sh" "$BUILD_DIR"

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
# Fuzzing the map, world and model loaders -> docs/bench_fuzz.md (FUZZ_SECONDS per target, default 300).
bash "$HERE/run_fuzz.sh" "$BUILD_DIR"
# The planner stack: plan round trips, goal-to-command latency (docs/bench_planner.md), and the soak of 1000 goals
# with invalid goals, cancels and a map update (docs/bench_soak.md).
BUILD_DIR="$BUILD_DIR" bash "$HERE/run_planner_bench.sh"
BUILD_DIR="$BUILD_DIR" bash "$HERE/run_soak.sh"

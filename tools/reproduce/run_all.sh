#!/usr/bin/env bash
# make reproduce: train every configuration of the paper's Tables 1, 3, 4 and Figures 6-9, 12 (paper profile,
# several seeds) plus our fast profile and its ablation, then write tables and figures to docs/results/.
#
#   BUILD_DIR   build tree with devel/lib/lifelong_nav/{train,evaluate} (default <repo>/build)
#   RUNS_DIR    where per-run JSON + CSV logs go (default $BUILD_DIR/reproduce); finished runs are reused
#   FORCE=1     rerun everything;  QUICK=1  one seed per configuration (smoke test of the pipeline)
#   SKIP_TRANSFER=1  stop after the DQN results (run tools/reproduce/transfer_all.sh on its own, e.g. alongside)
#
# Runs are sequential and niced: the timings in the results are single-thread wall times.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
RUNS_DIR="${RUNS_DIR:-$BUILD_DIR/reproduce}"
TRAIN="$BUILD_DIR/devel/lib/lifelong_nav/train"
MAPS="$ROOT/maps"
OUT="$ROOT/docs/results"
[ -x "$TRAIN" ] || { echo "run_all.sh: $TRAIN not found; build first (make build)" >&2; exit 2; }
mkdir -p "$RUNS_DIR" "$OUT"

if [ "${QUICK:-0}" = 1 ]; then PAPER_SEEDS="0"; FAST_SEEDS="0"; SMALL_SEEDS="0"; else
  PAPER_SEEDS="0 1 2"; FAST_SEEDS="0 1 2 3 4"; SMALL_SEEDS="0 1 2 3 4"; fi

# run NAME ARGS...: train once, keep NAME.json (last stdout line), NAME.csv (episodes), NAME_eval.csv.
run() {
  local name="$1"; shift
  local json="$RUNS_DIR/$name.json"
  if [ "${FORCE:-0}" != 1 ] && [ -s "$json" ]; then return 0; fi
  echo "reproduce: $name" >&2
  local model="$RUNS_DIR/$name.model"
  if nice -n 10 "$TRAIN" "$@" --out "$model" --log "$RUNS_DIR/$name.csv" --curve "$RUNS_DIR/${name}_eval.csv" \
      --quiet > "$RUNS_DIR/$name.out" 2> "$RUNS_DIR/$name.err"; then
    tail -n 1 "$RUNS_DIR/$name.out" > "$json"
  else
    echo "reproduce: $name FAILED (see $RUNS_DIR/$name.err)" >&2
  fi
}

# Table 4 / Figs 7, 8, 12: the paper profile on the three maps, evaluated every 1/28 of training.
for s in $PAPER_SEEDS; do
  run "paper_house_s$s" --map "$MAPS/house.yaml" --profile paper --seed "$s" --eval-every 100
  run "paper_hospital_s$s" --map "$MAPS/hospital.yaml" --profile paper --seed "$s" --eval-every 500
  run "paper_maze_s$s" --map "$MAPS/maze.yaml" --profile paper --seed "$s" --eval-every 2000
done

# Whether a seed reaches the paper's testing success is partly luck (docs/results/README.md): more seeds for the
# spread, 21 on the hospital (6 s each), 10 on the maze (about a minute each).
if [ "${QUICK:-0}" != 1 ]; then
  for s in $(seq 3 20); do
    run "paper_hospital_s$s" --map "$MAPS/hospital.yaml" --profile paper --seed "$s" --eval-every 500
  done
  for s in $(seq 3 9); do
    run "paper_maze_s$s" --map "$MAPS/maze.yaml" --profile paper --seed "$s" --eval-every 2000
  done
fi

# Our fast profile, seeds 0-4 (stops at the first evaluation with every pair optimal).
for s in $FAST_SEEDS; do
  for m in house hospital maze; do
    run "fast_${m}_s$s" --map "$MAPS/$m.yaml" --profile fast --seed "$s"
  done
done

# Table 1: single-goal networks (n = |S|), house D1 and D8, 500 episodes, batch 32/16 x eps 1-0.1 / 0.1-0.001.
for s in $SMALL_SEEDS; do
  for goal in D1 D8; do
    for batch in 32 16; do
      run "t1_${goal}_b${batch}_e1_s$s" --map "$MAPS/house.yaml" --fixed-goal "$goal" --episodes 500 --batch "$batch" \
        --epsilon-init 1.0 --epsilon-min 0.1 --seed "$s"
      run "t1_${goal}_b${batch}_e01_s$s" --map "$MAPS/house.yaml" --fixed-goal "$goal" --episodes 500 --batch "$batch" \
        --epsilon-init 0.1 --epsilon-min 0.001 --seed "$s"
    done
  done
done

# Table 3 / Fig. 6: hidden sizes on the house, 2500 episodes.
for s in $SMALL_SEEDS; do
  for h in 24 48 96; do
    run "t3_h${h}_s$s" --map "$MAPS/house.yaml" --hidden "$h" --episodes 2500 --seed "$s" --eval-every 100
  done
done

# Fig. 9: hospital with three eps-decay exponents around eq. 5's 0.9998.
# The paper profile's only failure is a destination that exploration never reaches (docs/results/README.md); the
# same runs with random actions that skip moves already seen to end in U (ours, --explore-safe 1).
SAFE_HOSPITAL_SEEDS="$PAPER_SEEDS"; SAFE_MAZE_SEEDS="$PAPER_SEEDS"
if [ "${QUICK:-0}" != 1 ]; then SAFE_HOSPITAL_SEEDS="$(seq 0 20)"; SAFE_MAZE_SEEDS="$(seq 0 9)"; fi
for s in $PAPER_SEEDS; do
  run "safe_paper_house_s$s" --map "$MAPS/house.yaml" --profile paper --seed "$s" --explore-safe 1
done
for s in $SAFE_HOSPITAL_SEEDS; do
  run "safe_paper_hospital_s$s" --map "$MAPS/hospital.yaml" --profile paper --seed "$s" --explore-safe 1
done
for s in $SAFE_MAZE_SEEDS; do
  run "safe_paper_maze_s$s" --map "$MAPS/maze.yaml" --profile paper --seed "$s" --explore-safe 1
done

for s in $PAPER_SEEDS; do
  for e in 0.9995 0.9998 0.9999; do
    run "f9_e${e}_s$s" --map "$MAPS/hospital.yaml" --epsilon-decay "$e" --seed "$s" --eval-every 500
  done
done

# Ablation of the fast profile (docs/dqn.md): change one ingredient at a time (the profile itself is fast_*).
ABL_SEEDS="$PAPER_SEEDS"
for s in $ABL_SEEDS; do
  for m in hospital maze; do
    run "abl_${m}_noher_s$s" --map "$MAPS/$m.yaml" --profile fast --seed "$s" --her 0
    run "abl_${m}_noexplore_s$s" --map "$MAPS/$m.yaml" --profile fast --seed "$s" --explore-safe 0
    run "abl_${m}_target_s$s" --map "$MAPS/$m.yaml" --profile fast --seed "$s" --target-period 250
    run "abl_${m}_double_s$s" --map "$MAPS/$m.yaml" --profile fast --seed "$s" --target-period 250 --double-dqn 1
    run "abl_${m}_denseadam_s$s" --map "$MAPS/$m.yaml" --profile fast --seed "$s" --sparse-adam 0
    run "abl_${m}_lr001_s$s" --map "$MAPS/$m.yaml" --profile fast --seed "$s" --lr 0.001
    run "abl_${m}_b32_s$s" --map "$MAPS/$m.yaml" --profile fast --seed "$s" --batch 32
  done
done

/usr/bin/python3 "$HERE/report.py" --runs "$RUNS_DIR" --maps "$MAPS" --out "$OUT"
# Transfer learning: Tables 5-7, Fig. 16, hospital changes, lifelong sequence -> docs/results/transfer/.
if [ "${SKIP_TRANSFER:-0}" != 1 ]; then
  BUILD_DIR="$BUILD_DIR" WORK_DIR="$RUNS_DIR/transfer" bash "$HERE/transfer_all.sh"
fi
echo "reproduce: tables and figures in $OUT" >&2

#!/usr/bin/env bash
# Transfer-learning reproduction: paper Tables 5-7 + Fig. 16 on house -> house_obstacle, two hospital
# changes of our design and the five-step lifelong sequence. Outputs in docs/results/transfer/.
#
#   BUILD_DIR   build tree with the train and transfer tools (default <repo>/build)
#   WORK_DIR    raw runs (models, CSVs, JSON; reused when the command line is unchanged), default $BUILD_DIR/reproduce/transfer
#   QUICK=1     a smoke test: 2 seeds, results in $WORK_DIR/quick_results (committed: 20 house, 10 hospital, 5 lifelong seeds)
#   JOBS        parallel runs (default 2)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
WORK_DIR="${WORK_DIR:-$BUILD_DIR/reproduce/transfer}"
JOBS="${JOBS:-2}"
if [ "${QUICK:-0}" = 1 ]; then HOUSE_SEEDS=2; HOSPITAL_SEEDS=2; LIFELONG_SEEDS=2; OUT="$WORK_DIR/quick_results"; else
  HOUSE_SEEDS=20; HOSPITAL_SEEDS=10; LIFELONG_SEEDS=5; OUT="$ROOT/docs/results/transfer"; fi
/usr/bin/python3 "$HERE/transfer_house.py" --build-dir "$BUILD_DIR" --work "$WORK_DIR" --seeds "$HOUSE_SEEDS" \
  --jobs "$JOBS" --out "$OUT"
/usr/bin/python3 "$HERE/transfer_hospital.py" --build-dir "$BUILD_DIR" --work "$WORK_DIR" --seeds "$HOSPITAL_SEEDS" --lifelong-seeds "$LIFELONG_SEEDS" \
  --jobs "$JOBS" --out "$OUT"
echo "transfer reproduction: results in $OUT" >&2

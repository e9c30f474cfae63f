#!/usr/bin/env bash
# How training cost grows with the map (make bench): converts the Moving AI grids of data/movingai into topological
# maps, runs the sweep bench/scale.yaml on one worker and writes docs/bench_scale.md and docs/results/scale.png
# (bench/scale_report.py). The 1097-state runs take about 11 min each; SCALE_ONLY (--only arguments of the sweep,
# e.g. "map=house,hospital,maze512-32-0,maze,maze512-16-0") runs a subset.
#   usage: run_scale_bench.sh [BUILD_DIR]
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="$(cd "${1:-${BUILD_DIR:-$ROOT/build}}" && pwd)"
OUT="$BUILD_DIR/bench/scale"
set +u; source "$BUILD_DIR/devel/setup.bash"; set -u
mkdir -p "$OUT/maps"
cd "$OUT"  # the sweep file names its generated maps relative to this folder
for grid in maze512-32-0:15 maze512-16-0:40 maze512-8-0:40; do
  name="${grid%%:*}" k="${grid##*:}"
  /usr/bin/python3 "$ROOT/scripts/maze_to_topomap" "$ROOT/data/movingai/$name.map" --destinations "$k" \
    --out "maps/$name.yaml" > "maps/$name.json"
done
ONLY=()
[ -n "${SCALE_ONLY:-}" ] && ONLY=(--only "$SCALE_ONLY")
echo "bench: how cost grows with |S| (bench/scale.yaml, one worker ${ONLY[*]})" >&2
status=0
/usr/bin/python3 "$ROOT/scripts/sweep" "$HERE/scale.yaml" --out "$OUT/sweep" --workers 1 --build-dir "$BUILD_DIR" \
  --cache "$BUILD_DIR/bench/cache" "${ONLY[@]}" | tail -n 1 || status=$?
/usr/bin/python3 "$HERE/scale_report.py" --results "$OUT/sweep/results.csv" --out "$ROOT/docs/bench_scale.md" \
  --png "$ROOT/docs/results/scale.png"
echo "bench: wrote docs/bench_scale.md" >&2
exit $status

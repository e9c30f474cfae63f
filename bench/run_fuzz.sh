#!/usr/bin/env bash
# make bench (last step): the libFuzzer targets of the map, world and model loaders (test/fuzz/, cmake/fuzz.cmake),
# FUZZ_SECONDS each (default 300), from the seed corpora plus what earlier runs kept in $BUILD_DIR/fuzz/corpus/.
# Writes docs/bench_fuzz.md. A finding (crash, leak, timeout, out-of-memory) is copied to
# $BUILD_DIR/fuzz/findings/<target>/ and makes this script exit 1: keep it in test/fuzz/regressions/<target>/.
set -uo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
BUILD_DIR="${1:-${BUILD_DIR:-$ROOT/build}}"
BUILD_DIR="$(cd "$BUILD_DIR" && pwd)"
SECONDS_EACH="${FUZZ_SECONDS:-300}"
OUT_MD="${FUZZ_REPORT:-$ROOT/docs/bench_fuzz.md}"
declare -A SEEDS=(
  [map]="test/hostile/maps test/fixtures/maps test/fixtures/dqn maps maps/lifelong"
  [world]="test/hostile/worlds test/fixtures/worlds test/fixtures/worlds/invalid maps"
  [model]="test/hostile/models test/fuzz/seeds/model"
)
rows=()
status=0
LOAD_BEFORE="$(cut -d" " -f1-3 /proc/loadavg)"
for target in map world model; do
  bin="$BUILD_DIR/fuzz/fuzz_$target"
  [ -x "$bin" ] || { echo "run_fuzz.sh: $bin not built (clang-14)" >&2; exit 2; }
  corpus="$BUILD_DIR/fuzz/corpus/$target"
  work="$BUILD_DIR/fuzz/work/$target"
  mkdir -p "$corpus" "$work"
  rm -f "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-*
  seeds=()
  for s in ${SEEDS[$target]}; do seeds+=("$ROOT/$s"); done
  echo "fuzz: $target for ${SECONDS_EACH}s" >&2
  (cd "$work" && nice -n 5 "$bin" -max_total_time="$SECONDS_EACH" -max_len=4096 -rss_limit_mb=2048 -timeout=20 \
    -artifact_prefix="$work/" -print_final_stats=1 "$corpus" "${seeds[@]}") > "$work/log.txt" 2>&1
  rc=$?
  findings=$(ls "$work" | grep -cE '^(crash|leak|timeout|oom)-' || true)
  if [ "$rc" != 0 ] || [ "$findings" != 0 ]; then
    status=1
    mkdir -p "$BUILD_DIR/fuzz/findings/$target"
    cp "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-* "$BUILD_DIR/fuzz/findings/$target/" 2>/dev/null
  fi
  execs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$work/log.txt" | grep -oE '[0-9]+$' || echo "?")
  rate=$(grep -oE 'stat::average_exec_per_sec: *[0-9]+' "$work/log.txt" | grep -oE '[0-9]+$' || echo "?")
  rss=$(grep -oE 'stat::peak_rss_mb: *[0-9]+' "$work/log.txt" | grep -oE '[0-9]+$' || echo "?")
  last=$(grep -E '^#[0-9]+' "$work/log.txt" | tail -n 1)
  cov=$(echo "$last" | grep -oE 'cov: [0-9]+' | grep -oE '[0-9]+' || echo "?")
  corp=$(echo "$last" | grep -oE 'corp: [0-9]+' | grep -oE '[0-9]+' || echo "?")
  rows+=("| \`fuzz_$target\` | $SECONDS_EACH | $execs | $rate | $cov | $corp | $rss | $findings (exit $rc) |")
done
{
  echo "# Fuzzing the loaders"
  echo
  echo "\`bench/run_fuzz.sh\` (the last step of \`make bench\`): each libFuzzer target (test/fuzz/, built by"
  echo "cmake/fuzz.cmake with clang-14, AddressSanitizer and UndefinedBehaviorSanitizer) for ${SECONDS_EACH} s, from the seed"
  echo "corpora (test/hostile/, test/fixtures/, maps/) and what earlier runs kept in \`\$BUILD_DIR/fuzz/corpus/\`."
  echo "Inputs are mutated up to 4 KiB (\`-max_len=4096\`; the large hostile files run whole in test_hostile_corpus.py)."
  echo "\`make test\` runs each for 8 s and every input kept in test/fuzz/regressions/ (test/python/test_fuzz.py)."
  echo
  echo "Run on $(date -u +%Y-%m-%d), load average before: $LOAD_BEFORE; the machine is shared, so rates are lower bounds."
  echo
  echo "| target | seconds | executions | exec/s | coverage (edges) | corpus | peak RSS (MB) | findings |"
  echo "|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "A finding is copied to \`\$BUILD_DIR/fuzz/findings/<target>/\`; keep it in test/fuzz/regressions/<target>/"
  echo "once fixed. Kept so far: yaml-cpp 0.7's LoadAll looping forever on a document that starts with ','"
  echo "(found by fuzz_world in its first minute; the loaders no longer call LoadAll)."
} > "$OUT_MD.tmp" && mv "$OUT_MD.tmp" "$OUT_MD"
echo "fuzz: wrote $OUT_MD" >&2
exit $status

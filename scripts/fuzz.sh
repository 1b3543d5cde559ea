#!/usr/bin/env bash
# Runs each libFuzzer harness of fuzz/ (clang, ASan + UBSan: the CMake preset asan-ubsan in
# ./build-asan) starting from the seed corpus fuzz/corpus/NAME. New inputs go to a scratch
# corpus, not the repository. Inputs slower than 20 s are timeouts; merely slow ones
# (libFuzzer's slow-unit reports, which a loaded machine produces) are not findings. A
# crash, leak, timeout or sanitizer report is copied to fuzz/regressions/NAME (the suite
# replays it from then on: ctest -R Fuzz.replay) and fails the script. Prints how many
# inputs each harness tried and the coverage it reached.
#
#   scripts/fuzz.sh [--build] [--ci]
#
# --build  configures the preset and builds only the three fuzzers (scripts/sanitize.sh
#          builds them with everything else).
# --ci     the bounded, reproducible run of the test job: a fixed seed and a fixed number of
#          inputs per harness (10-40 s each on the 2-core CI machine; capped at 40 s), so
#          the job tries the same inputs on every machine and cannot fail by chance.
# The harnesses run side by side, as many at once as there are cores (VIBROBED_JOBS).
# Otherwise each harness runs FUZZ_SECONDS seconds (default 50) from a random seed, to find
# new inputs. FUZZ_KEEP=DIR keeps the grown corpora in DIR/NAME (scripts/fuzz_coverage.sh DIR
# measures the parsers' line coverage).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${VIBROBED_FUZZ_BUILD:-build-asan}"
# The slowest first, so that the last to start is the quickest.
names=(sweep scenario state_csv)
ci=0
for a in "$@"; do
  case $a in
    --build)
      cmake --preset asan-ubsan >/dev/null
      cmake --build "$build" -j"${VIBROBED_JOBS:-$(nproc)}" --target "${names[@]/#/fuzz_}" >/dev/null ;;
    --ci) ci=1 ;;
    *) echo "fuzz.sh: unknown option $a (--build, --ci)" >&2; exit 2 ;;
  esac
done
declare -A ci_runs=([state_csv]=300000 [scenario]=12000 [sweep]=1000)
seconds="${FUZZ_SECONDS:-50}"
scratch="$(mktemp -d "${TMPDIR:-/tmp}/vibrobed-fuzz-XXXXXX")"
trap 'rm -rf "$scratch"' EXIT
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# One harness: its log, its time and its exit status go to $scratch/NAME.
fuzz_one() {
  local name=$1 bin="$build/fuzz/fuzz_$1" log="$scratch/$1/log" start bound rc=0
  if [ "$ci" = 1 ]; then
    bound=(-seed=1 -runs="${ci_runs[$name]}" -max_total_time=40)
  else
    bound=(-max_total_time="$seconds")
  fi
  start=$(date +%s)
  "$bin" "${bound[@]}" -timeout=20 -report_slow_units=1000 -rss_limit_mb=2048 \
    -max_len=4096 -print_final_stats=1 -artifact_prefix="$scratch/$name/artifacts/" \
    "$scratch/$name/corpus" "fuzz/corpus/$name" >"$log" 2>&1 || rc=$?
  echo "$(($(date +%s) - start))" >"$scratch/$name/seconds"
  echo "$rc" >"$scratch/$name/status"
}
for name in "${names[@]}"; do
  [ -x "$build/fuzz/fuzz_$name" ] || { echo "fuzz: $build/fuzz/fuzz_$name is missing (scripts/fuzz.sh --build)" >&2; exit 1; }
  mkdir -p "$scratch/$name/corpus" "$scratch/$name/artifacts"
done
# The harnesses are single-threaded: as many run at once as there are cores (VIBROBED_JOBS).
jobs="${VIBROBED_JOBS:-$(nproc)}"
for name in "${names[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  fuzz_one "$name" &
done
wait
status=0
total=0
for name in "${names[@]}"; do
  log="$scratch/$name/log"
  if [ "$(cat "$scratch/$name/status")" != 0 ]; then
    status=1
    tail -n 40 "$log" >&2
  fi
  for f in "$scratch/$name/artifacts"/*; do
    [ -e "$f" ] || continue
    cp "$f" "fuzz/regressions/$name/"
    echo "fuzz $name: finding kept as fuzz/regressions/$name/$(basename "$f")" >&2
    status=1
  done
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  cov=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -n 1)
  echo "fuzz $name: ${runs:-0} inputs in $(cat "$scratch/$name/seconds") s, $cov, corpus $(ls "$scratch/$name/corpus" | wc -l) new inputs"
  total=$((total + ${runs:-0}))
  if [ -n "${FUZZ_KEEP:-}" ]; then
    mkdir -p "$FUZZ_KEEP/$name"
    cp "fuzz/corpus/$name"/* "$scratch/$name/corpus"/* "$FUZZ_KEEP/$name/" 2>/dev/null || true
  fi
done
echo "fuzz: $total inputs in all"
exit $status

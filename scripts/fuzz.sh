#!/usr/bin/env bash
# Runs each libFuzzer harness of fuzz/ (built by scripts/sanitize.sh into build-asan) for
# FUZZ_SECONDS seconds (default 50; three harnesses, under three minutes in all), starting
# from the seed corpus fuzz/corpus/NAME. New inputs go to a scratch corpus, not the
# repository. A crash, leak, timeout or sanitizer report is copied to fuzz/regressions/NAME
# (the suite replays it from then on: ctest -R Fuzz.replay) and fails the script. Prints how
# many inputs each harness tried and the coverage it reached.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-50}"
build="${VIBROBED_FUZZ_BUILD:-build-asan}"
scratch="$(mktemp -d "${TMPDIR:-/tmp}/vibrobed-fuzz-XXXXXX")"
trap 'rm -rf "$scratch"' EXIT
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
total=0
for name in state_csv scenario sweep; do
  bin="$build/fuzz/fuzz_$name"
  [ -x "$bin" ] || { echo "fuzz: $bin is missing (run scripts/sanitize.sh)" >&2; exit 1; }
  mkdir -p "$scratch/$name/corpus" "$scratch/$name/artifacts"
  log="$scratch/$name/log"
  if ! "$bin" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=4096 \
       -print_final_stats=1 -artifact_prefix="$scratch/$name/artifacts/" \
       "$scratch/$name/corpus" "fuzz/corpus/$name" >"$log" 2>&1; then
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
  echo "fuzz $name: ${runs:-0} inputs in ${seconds} s, $cov, corpus $(ls "$scratch/$name/corpus" | wc -l) new inputs"
  total=$((total + ${runs:-0}))
done
echo "fuzz: $total inputs in all"
exit $status

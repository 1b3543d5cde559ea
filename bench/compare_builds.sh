#!/usr/bin/env bash
# Compare the speed of two (or more) vibrobed builds on one scenario, runs alternated so that
# the load of a shared machine affects every build alike; prints the smallest user CPU time
# of each build over REPS runs and the ratios to the first.
#
#   bench/compare_builds.sh [-n REPS] [-s SCENARIO] [--set KEY=VALUE]... BIN_A BIN_B [BIN_C ...]
#
# A build may carry arguments of its own after a colon, for options an older build does not
# know: build/apps/vibrobed/vibrobed:--threads=1 (several: comma-separated).
#
# Defaults: 7 repetitions, bench/scenarios/paper_bed_short.toml. --set is passed to every
# build (e.g. --set contact.friction=0.5, --set engine=ed). Example, the build before a change
# against the build after it:
#   git worktree add /tmp/before <commit> && cmake -S /tmp/before -B /tmp/before/build \
#     -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/before/build --target vibrobed_cli
#   bench/compare_builds.sh /tmp/before/build/apps/vibrobed/vibrobed build/apps/vibrobed/vibrobed
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
reps=7
scenario="$here/scenarios/paper_bed_short.toml"
sets=()
bins=()
while (($#)); do
  case "$1" in
    -n) reps=$2; shift 2 ;;
    -s) scenario=$2; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) bins+=("$1"); shift ;;
  esac
done
if ((${#bins[@]} < 2)); then echo "compare_builds.sh: give at least two vibrobed binaries" >&2; exit 2; fi
for b in "${bins[@]}"; do
  [[ -x "${b%%:*}" ]] || { echo "compare_builds.sh: ${b%%:*}: not an executable" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A best
for ((k = 1; k <= reps; ++k)); do
  for b in "${bins[@]}"; do
    rm -rf "$tmp/out"
    own=()
    [[ "$b" == *:* ]] && IFS=, read -r -a own <<< "${b#*:}"
    TIMEFORMAT=%U
    if ! { time "${b%%:*}" run "$scenario" "${sets[@]}" "${own[@]}" --out "$tmp/out" --quiet \
             > /dev/null 2> "$tmp/err"; } 2> "$tmp/t"; then
      echo "compare_builds.sh: ${b%%:*} failed:" >&2; cat "$tmp/err" >&2; exit 1
    fi
    t=$(tail -n 1 "$tmp/t")
    if [[ -z "${best[$b]:-}" ]] || awk -v a="$t" -v b="${best[$b]}" 'BEGIN{exit !(a < b)}'; then
      best[$b]=$t
    fi
  done
done
ref=${best[${bins[0]}]}
printf '%-12s %-8s %s\n' "user [s]" "ratio" "build"
for b in "${bins[@]}"; do
  awk -v t="${best[$b]}" -v r="$ref" -v b="$b" 'BEGIN{printf "%-12.3f %-8.3f %s\n", t, t / r, b}'
done

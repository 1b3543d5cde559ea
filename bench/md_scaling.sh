#!/usr/bin/env bash
# MD strong scaling and cost growth with N on the wide resting bed (bench/md_scale.cpp).
# Usage: bench/md_scaling.sh BUILD_DIR [REPS]
# Runs are alternated (1 thread, 2 threads, ...) REPS times and the best of each is kept, so
# that a load change on a shared machine hits every variant alike. Prints, per dimension:
#   speedup at N = 1e5: t(1 thread) / t(2 threads), wall time per particle-step;
#   growth: cost per particle-step (CPU time, 1 thread) at N = 1e6 over N = 1e4;
#   peak memory per bead at N = 1e6.
set -euo pipefail
build=${1:?usage: md_scaling.sh BUILD_DIR [REPS]}
reps=${2:-3}
bench="$build/bench/bench_md_scale"
field() { sed -n "s/.* $1 \([^ ]*\).*/\1/p"; }
best() { sort -g | head -1; }
for dim in 2 3; do
  declare -A wall=() cpu=() mem=()
  for r in $(seq "$reps"); do
    for v in "100000 1" "100000 2" "10000 1" "1000000 1"; do
      set -- $v
      out=$("$bench" --dim "$dim" --n "$1" --threads "$2")
      wall[$v]+="$(echo "$out" | field per_particle_step) "
      cpu[$v]+="$(echo "$out" | field cpu_per_particle_step) "
      mem[$v]=$(echo "$out" | field bytes_per_bead)
    done
  done
  w1=$(echo ${wall["100000 1"]} | tr ' ' '\n' | best)
  w2=$(echo ${wall["100000 2"]} | tr ' ' '\n' | best)
  c4=$(echo ${cpu["10000 1"]} | tr ' ' '\n' | best)
  c6=$(echo ${cpu["1000000 1"]} | tr ' ' '\n' | best)
  echo "dim $dim: N=1e5 wall/particle-step 1 thread $w1 s, 2 threads $w2 s, speedup $(awk "BEGIN{printf \"%.2f\", $w1 / $w2}")"
  echo "dim $dim: CPU/particle-step (1 thread) N=1e4 $c4 s, N=1e6 $c6 s, ratio $(awk "BEGIN{printf \"%.2f\", $c6 / $c4}")"
  echo "dim $dim: peak memory per bead at N=1e6: ${mem["1000000 1"]} bytes"
done

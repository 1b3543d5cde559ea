#!/usr/bin/env bash
# MD strong scaling and cost growth with N on the wide resting bed (bench/md_scale.cpp).
# Usage: bench/md_scaling.sh BUILD_DIR [REPS]
# Runs are alternated (1 thread, 2 threads, two 1-thread runs at once, ...) REPS times and the
# best of each is kept, so that a load change on a shared machine hits every variant alike.
# Every run times the same window of the bed's history (bench_md_scale's default, steps
# 51-550), so that costs at different N compare the same physical state. Prints, per
# dimension:
#   speedup at N = 1e5: t(1 thread) / t(2 threads), wall time per particle-step;
#   the machine's own ceiling for it: the throughput of two independent 1-thread runs
#     started together, over one run alone (what two cores give this workload when nothing
#     is shared but the hardware: caches, memory, the host's scheduling);
#   growth: cost per particle-step (CPU time, 1 thread) at N = 1e6 over N = 1e4;
#   peak memory per bead at N = 1e6.
set -euo pipefail
build=${1:?usage: md_scaling.sh BUILD_DIR [REPS]}
reps=${2:-3}
bench="$build/bench/bench_md_scale"
field() { sed -n "s/.* $1 \([^ ]*\).*/\1/p"; }
best() { tr ' ' '\n' | sed '/^$/d' | sort -g | head -1; }
for dim in 2 3; do
  declare -A wall=() cpu=() mem=()
  pair=""
  for r in $(seq "$reps"); do
    for v in "100000 1" "100000 2" "pair" "10000 1" "1000000 1"; do
      if [ "$v" = pair ]; then
        # Two 1-thread runs at once; the slower one's wall time per particle-step.
        out=$( { "$bench" --dim "$dim" --n 100000 --threads 1 & "$bench" --dim "$dim" --n 100000 --threads 1; wait; } | field per_particle_step | sort -g | tail -1)
        pair+="$out "
        continue
      fi
      set -- $v
      out=$("$bench" --dim "$dim" --n "$1" --threads "$2")
      wall[$v]+="$(echo "$out" | field per_particle_step) "
      cpu[$v]+="$(echo "$out" | field cpu_per_particle_step) "
      mem[$v]=$(echo "$out" | field bytes_per_bead)
    done
  done
  w1=$(echo ${wall["100000 1"]} | best)
  w2=$(echo ${wall["100000 2"]} | best)
  wp=$(echo $pair | best)
  c4=$(echo ${cpu["10000 1"]} | best)
  c6=$(echo ${cpu["1000000 1"]} | best)
  echo "dim $dim: N=1e5 wall/particle-step 1 thread $w1 s, 2 threads $w2 s, speedup $(awk "BEGIN{printf \"%.2f\", $w1 / $w2}")"
  echo "dim $dim: N=1e5 two 1-thread runs at once: $wp s each, machine ceiling $(awk "BEGIN{printf \"%.2f\", 2 * $w1 / $wp}")"
  echo "dim $dim: CPU/particle-step (1 thread) N=1e4 $c4 s, N=1e6 $c6 s, ratio $(awk "BEGIN{printf \"%.2f\", $c6 / $c4}")"
  echo "dim $dim: peak memory per bead at N=1e6: ${mem["1000000 1"]} bytes"
done

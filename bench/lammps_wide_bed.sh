#!/usr/bin/env bash
# Wide-bed speed: vibrobed's MD engine against LAMMPS (serial and `mpirun -np 2`) on the same
# bed, the LAMMPS deck written by `vibrobed export lammps` from the same scenario, so both
# codes integrate the same beads, contacts, walls and plate for the same number of steps.
# Runs alternate (vibrobed, LAMMPS serial, LAMMPS on 2 ranks, and vibrobed on 2 threads when
# the build has `run --threads`), round after round; the script prints each run's wall time,
# the median per code in ns per particle-step and the ratios of the medians.
#
#   bench/lammps_wide_bed.sh [--vibrobed PATH] [--beads N] [--cycles C] [--rounds R]
#                            [--friction MU] [--dimension 2|3] [--lmp PATH]
#                            [--mpirun "mpirun ..."] [--keep DIR]
#
# The bed: N beads of d0 = 1 mm in 4 resting layers (L = (N/4 + 1/2) d0 between walls), the
# paper's f = 40 Hz, alpha = 10, epsilon = 0.92, epsilon_w = 0.96, t_c = 7e-5 s, t_MD = 1e-6 s
# (25008 steps per cycle), starting from the lattice: the first cycle and a half, while the
# plate throws the bed up (docs/performance.md). Defaults: N = 5000, 1 transient + 1
# measured cycle, 3 rounds. --friction MU > 0 gives pairs, walls and plate Coulomb friction
# (k_t = 2/7 k_n, gamma_t = 0; LAMMPS gran/hooke/history). Times are of whole runs (start-up
# and output included; small against a cycle of a 5000-bead bed), taken with /usr/bin/time.
# --dimension 3: a 3D box with walls, W = D = 8 d0 sqrt(N/200) (the 200-bead box of
# bench/dim3_bench.cpp, about 3 close-packed layers, for any N), beads in FCC layers.
set -euo pipefail

vibrobed=build/apps/vibrobed/vibrobed
beads=5000
cycles=1
rounds=3
lmp=lmp
mpirun="mpirun --mca mpi_yield_when_idle 1"
keep=""
friction=0
dimension=2
while [ $# -gt 0 ]; do
  case "$1" in
    --vibrobed) vibrobed=$2; shift 2 ;;
    --beads) beads=$2; shift 2 ;;
    --cycles) cycles=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --lmp) lmp=$2; shift 2 ;;
    --mpirun) mpirun=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    --friction) friction=$2; shift 2 ;;
    --dimension) dimension=$2; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
vibrobed=$(realpath "$vibrobed")
command -v "$lmp" >/dev/null || { echo "LAMMPS executable '$lmp' not found" >&2; exit 2; }
if [ "$(id -u)" -eq 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
export OMP_NUM_THREADS=1

if [ -n "$keep" ]; then
  mkdir -p "$keep"; work=$(realpath "$keep")
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/vibrobed-wide-bed.XXXXXX")
fi
trap '[ -z "$keep" ] && rm -rf "$work"' EXIT

case $dimension in
  2) width=$(awk -v n="$beads" 'BEGIN { printf "%.6e", (n / 4 + 0.5) * 1e-3 }')
     box_keys="" ;;
  3) width=$(awk -v n="$beads" 'BEGIN { printf "%.6e", 8e-3 * sqrt(n / 200) }')
     box_keys="depth = $width" ;;
  *) echo "--dimension $dimension: must be 2 or 3" >&2; exit 2 ;;
esac
cat >"$work/wide.toml" <<EOF
# Wide bed for bench/lammps_wide_bed.sh: $beads beads, the paper's drive, dimension $dimension.
engine = "md"
seed = 1
dimension = $dimension
[particles]
count = $beads
diameter = 1.0e-3
initial = "lattice"
[box]
width = $width
$box_keys
sides = "walls"
[drive]
frequency = 40.0
acceleration = 10.0
[contact]
restitution = 0.92
wall_restitution = 0.96
contact_time = 7.0e-5
$( [ "$friction" != 0 ] && printf 'friction = %s\ntangential_stiffness_ratio = 0.2857142857142857\n' "$friction")
[md]
timestep = 1.0e-6
[run]
transient_cycles = $cycles
measure_cycles = $cycles
samples_per_cycle = 4
EOF

threads_option=""
if "$vibrobed" run --help 2>&1 | grep -q -- "--threads"; then threads_option="--threads"; fi

# The LAMMPS deck of the same scenario (its step count is vibrobed's, to 1 in 10^4).
"$vibrobed" export lammps "$work/wide.toml" --out "$work/deck" >/dev/null
steps=$(python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['plan']; \
print((p['transient_cycles'] + p['measure_cycles']) * p['steps_per_cycle'])" \
  "$work/deck/vibrobed-lammps.json")
# vibrobed's step count for the same protocol (from check's derived parameters).
vsteps=$(( 2 * cycles * $("$vibrobed" check "$work/wide.toml" --json |
  python3 -c "import json,sys; print(json.load(sys.stdin)['derived']['steps_per_cycle'])") ))

calc() { awk "BEGIN { printf \"%.6g\", $1 }"; }
declare -A times cpus
run_vibrobed() { # threads
  local out="$work/vb.out" extra=()
  rm -rf "$out"
  [ -n "$threads_option" ] && extra=(--threads "$1")
  /usr/bin/time -f "%e %U %S" -o "$work/time.txt" \
    "$vibrobed" run "$work/wide.toml" --out "$out" --quiet "${extra[@]}" >/dev/null
  cat "$work/time.txt"
}
run_lammps() { # ranks
  local dir="$work/lmp$1"
  rm -rf "$dir"; cp -r "$work/deck" "$dir"
  if [ "$1" -eq 1 ]; then
    (cd "$dir" && /usr/bin/time -f "%e %U %S" -o "$work/time.txt" \
       "$lmp" -in in.lammps -log log.lammps -screen none -nocite)
  else
    # shellcheck disable=SC2086
    (cd "$dir" && /usr/bin/time -f "%e %U %S" -o "$work/time.txt" \
       $mpirun -np "$1" "$lmp" -in in.lammps -log log.lammps -screen none -nocite)
  fi
  cat "$work/time.txt"
}

codes=("vibrobed_1" "lammps_1" "lammps_2")
[ -n "$threads_option" ] && codes+=("vibrobed_2")
echo "wide bed: ${dimension}D, N = $beads, friction $friction, L = $width m, $((2 * cycles)) cycles: vibrobed $vsteps steps, LAMMPS $steps steps; $rounds rounds"
[ -z "$threads_option" ] && echo "(this vibrobed has no --threads: vibrobed runs on 1 core)"
for r in $(seq 1 "$rounds"); do
  for c in "${codes[@]}"; do
    case $c in
      vibrobed_*) read -r t u k < <(run_vibrobed "${c#vibrobed_}"); n=$vsteps ;;
      lammps_*) read -r t u k < <(run_lammps "${c#lammps_}"); n=$steps ;;
    esac
    cpu=$(calc "$u + $k")
    times[$c]="${times[$c]:-} $t"
    cpus[$c]="${cpus[$c]:-} $cpu"
    printf "round %d  %-11s wall %8.2f s  cpu %8.2f s  %6.1f ns per particle-step (wall)\n" \
      "$r" "$c" "$t" "$cpu" "$(calc "$t / ($beads * $n) * 1e9")"
  done
done

median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }
declare -A ns
echo
echo "median ns per particle-step: wall time / (N x steps), and CPU time (user + system,"
echo "all ranks) / (N x steps); on a loaded machine only ratios of runs side by side count:"
for c in "${codes[@]}"; do
  n=$steps; [[ $c == vibrobed_* ]] && n=$vsteps
  m=$(echo "${times[$c]}" | median)
  mc=$(echo "${cpus[$c]}" | median)
  ns[$c]=$(calc "$m / ($beads * $n) * 1e9")
  printf "  %-11s wall %6.1f  cpu %6.1f\n" "$c" "${ns[$c]}" "$(calc "$mc / ($beads * $n) * 1e9")"
done
echo "ratios (LAMMPS time / vibrobed time, per particle-step; > 1: vibrobed is faster):"
for l in lammps_1 lammps_2; do
  for v in "${codes[@]}"; do
    [[ $v == vibrobed_* ]] || continue
    printf "  %-9s / %-11s %5.2f\n" "$l" "$v" "$(calc "${ns[$l]} / ${ns[$v]}")"
  done
done
printf "  lammps_1 / lammps_2 (LAMMPS's own speed-up on 2 ranks) %5.2f\n" \
  "$(calc "${ns[lammps_1]} / ${ns[lammps_2]}")"

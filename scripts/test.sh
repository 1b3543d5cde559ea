#!/usr/bin/env bash
# The test job: install, build with warnings as errors, and run the whole suite (unit,
# property, cli, regression, validation, lammps, cluster, package and python labels; the
# fuzz corpora and fuzz/regressions are replayed by the suite too); then the sanitizer
# stage (scripts/sanitize.sh: the CMake preset asan-ubsan built with clang, ASan and UBSan,
# and the unit, property, cli and regression labels run under them) and the bounded,
# reproducible fuzz stage on the fuzzers that build made (scripts/fuzz.sh --ci: each
# harness from a fixed seed for a fixed number of inputs). Each stage prints its time.
#
#   VIBROBED_SANITIZE=0  leaves out the sanitizer and fuzz stages (a quick local check)
#   VIBROBED_SANITIZE=2  fuzzes from random seeds for FUZZ_SECONDS (50) per harness instead
#                        of the bounded stage, to look for new inputs
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
scripts/setup-debian.sh
t1=$(date +%s)
VIBROBED_CMAKE_ARGS="-DVIBROBED_WERROR=ON ${VIBROBED_CMAKE_ARGS:-}" scripts/build.sh
t2=$(date +%s)
# Threads that wait sleep instead of spinning (tests with threads run two at a time).
(cd build && OMP_WAIT_POLICY=passive ctest --output-on-failure -j"$(nproc)" --timeout 900)
t3=$(date +%s)
echo "test job: install $((t1 - t0)) s, build $((t2 - t1)) s, suite $((t3 - t2)) s"
case "${VIBROBED_SANITIZE:-1}" in
  0) exit 0 ;;
  2) scripts/sanitize.sh; scripts/fuzz.sh ;;
  *) scripts/sanitize.sh; scripts/fuzz.sh --ci ;;
esac
echo "test job: $(($(date +%s) - t0)) s in all"

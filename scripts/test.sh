#!/usr/bin/env bash
# The test job: install, build with warnings as errors, and run the whole suite
# (unit, property, cli, validation, lammps and cluster labels; the fuzz corpora and
# fuzz/regressions are replayed by the suite too). VIBROBED_SANITIZE=1 adds the sanitizer
# build (clang, ASan + UBSan) with the unit, property and cli labels, and a short run of every
# fuzzer (scripts/sanitize.sh, scripts/fuzz.sh). They are not part of the default job: their
# time on the project's 2-core CI machine has not been measured yet, and the estimate (a second
# full build and the suite under ASan) would take the job past its 25-minute budget
# (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
VIBROBED_CMAKE_ARGS="-DVIBROBED_WERROR=ON ${VIBROBED_CMAKE_ARGS:-}" scripts/build.sh
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900)
if [ "${VIBROBED_SANITIZE:-0}" = 1 ]; then
  scripts/sanitize.sh
  scripts/fuzz.sh
fi

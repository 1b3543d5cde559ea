#!/usr/bin/env bash
# The test job: install, build with warnings as errors, and run the whole suite
# (unit, property, cli, validation, lammps and cluster labels; the fuzz corpora and
# fuzz/regressions are replayed by the suite too); then the bounded, reproducible fuzz stage:
# the three libFuzzer harnesses built with clang, ASan and UBSan, each run from a fixed seed
# for a fixed number of inputs (scripts/fuzz.sh --build --ci). VIBROBED_SANITIZE=1 adds the
# whole sanitizer build of the suite (unit, property and cli labels under ASan + UBSan,
# scripts/sanitize.sh) and a longer fuzzing run from random seeds; they are not part of the
# default job because they take it past its 25-minute budget on the 2-core CI machine
# (docs/reliability.md gives the measured times).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
VIBROBED_CMAKE_ARGS="-DVIBROBED_WERROR=ON ${VIBROBED_CMAKE_ARGS:-}" scripts/build.sh
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900)
if [ "${VIBROBED_SANITIZE:-0}" = 1 ]; then
  scripts/sanitize.sh
  scripts/fuzz.sh
else
  scripts/fuzz.sh --build --ci
fi

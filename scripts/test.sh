#!/usr/bin/env bash
# The test job: install, build with warnings as errors, and run the whole suite
# (unit, property, cli and validation labels); then the sanitizer build (clang, ASan +
# UBSan) with the unit, property and cli labels, and a short run of every fuzzer
# (docs/reliability.md gives the time of each stage). VIBROBED_SKIP_SANITIZE=1 skips the
# last two stages.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
VIBROBED_CMAKE_ARGS="-DVIBROBED_WERROR=ON ${VIBROBED_CMAKE_ARGS:-}" scripts/build.sh
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900)
if [ "${VIBROBED_SKIP_SANITIZE:-0}" != 1 ]; then
  scripts/sanitize.sh
  scripts/fuzz.sh
fi

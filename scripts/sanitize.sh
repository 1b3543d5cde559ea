#!/usr/bin/env bash
# The sanitizer and fuzz build (CMake preset asan-ubsan: clang, ASan + UBSan, libFuzzer
# coverage) in ./build-asan: the vibrobed CLI, the tests and the fuzzers. Then runs the
# unit, property and cli labels under the sanitizers, except the few end-to-end tests that
# run dozens of whole simulations (kill -9 and resume of sweeps, every example scenario, the
# cluster path, results saved elsewhere after a failed write): under ASan they take 5-30
# times as long as in the ordinary build, which runs them, and the code they drive is also
# run by the shorter cli tests here. The validation label is left out (its long physics
# runs take hours under ASan). Any sanitizer report fails the test that triggered it.
# Prints the time of each stage (docs/reliability.md gives the figures).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${VIBROBED_JOBS:-$(nproc)}"
slow='^(SweepDurability\.KillNineAtRandomMomentsLosesNoFinishedRunAndDuplicatesNone'
slow+='|InitialStateCli\.ResultsThatCannotBeWrittenAreSavedElsewhere'
slow+='|SweepCli\.KilledSweepResumesWithEveryPointOnceAndNoFinishedRunRepeated'
slow+='|SweepCli\.ShardsThroughTheClusterPathCollectToTheSameStoreAsTheLocalPool'
slow+='|SweepCli\.SbatchScriptIsWellFormedAndRunsItsShard'
slow+='|Cli\.EveryExampleScenarioRunsBriefly)$'
start=$(date +%s)
cmake --preset asan-ubsan >/dev/null
cmake --build build-asan -j"$jobs"
built=$(date +%s)
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
(cd build-asan && ctest --output-on-failure -j"$jobs" --timeout 900 -L 'unit|property|cli' -E "$slow")
echo "sanitizers: build $((built - start)) s, tests $(($(date +%s) - built)) s"

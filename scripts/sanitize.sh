#!/usr/bin/env bash
# The sanitizer stage of the test job: the CMake preset asan-ubsan (clang, ASan + UBSan with
# -fno-sanitize-recover, libFuzzer coverage in the modules the fuzzers reach; the engines at
# -O1, the test code and the output and orchestration code at -O0, one precompiled header
# for the tests; linked by lld without PIE) built in ./build-asan: the vibrobed CLI, the
# tests and the fuzzers. Then runs the unit, property, cli and regression labels under the
# sanitizers, except three end-to-end tests that run dozens of whole simulations (kill -9 of
# sweeps at random moments, every example scenario, results saved elsewhere after a failed
# write): under ASan they take 40-150 s each, the ordinary build runs them, and the code
# they drive is also run by the shorter cli tests here (a killed sweep resumed, the cluster
# path, the SIGTERM of a sweep and the sbatch script are run: 10-30 s each). The
# validation label is left out (its long physics runs take hours under ASan). Any
# sanitizer report fails the test that triggered it. Prints the time of each stage
# (docs/reliability.md gives the figures).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${VIBROBED_JOBS:-$(nproc)}"
slow='^(SweepDurability\.KillNineAtRandomMomentsLosesNoFinishedRunAndDuplicatesNone'
slow+='|InitialStateCli\.ResultsThatCannotBeWrittenAreSavedElsewhere'
slow+='|Cli\.EveryExampleScenarioRunsBriefly)$'
start=$(date +%s)
cmake --preset asan-ubsan >/dev/null
cmake --build build-asan -j"$jobs"
built=$(date +%s)
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Threads that wait sleep instead of spinning: two tests at a time, some with 2-3 OpenMP
# threads, oversubscribe the 2 cores, and spinning threads then take 4-5 times as long.
export OMP_WAIT_POLICY=passive
(cd build-asan && ctest --output-on-failure -j"$jobs" --timeout 900 -L 'unit|property|cli|regression' -E "$slow")
echo "sanitizers: build $((built - start)) s, tests $(($(date +%s) - built)) s"

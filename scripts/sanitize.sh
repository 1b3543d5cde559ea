#!/usr/bin/env bash
# The sanitizer and fuzz build (CMake preset asan-ubsan: clang, ASan + UBSan, libFuzzer
# coverage) in ./build-asan: the vibrobed CLI, the tests and the fuzzers. Then runs the
# unit, property and cli labels under the sanitizers (the validation label is left out: its
# long physics runs take hours under ASan; docs/reliability.md gives the figures).
# Any sanitizer report fails the test that triggered it.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${VIBROBED_JOBS:-$(nproc)}"
cmake --preset asan-ubsan >/dev/null
cmake --build build-asan -j"$jobs"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd build-asan
ctest --output-on-failure -j"$jobs" --timeout 900 -L 'unit|property|cli'

#!/usr/bin/env bash
# Line coverage of the parsers reached by a fuzz corpus: builds the replay programs of fuzz/
# with clang's source-based coverage into ./build-cov, replays CORPUS/NAME (default: the seed
# corpora fuzz/corpus/NAME; `FUZZ_KEEP=DIR scripts/fuzz.sh` leaves the corpora a fuzzing run
# grew in DIR) and fuzz/regressions/NAME, and prints llvm-cov's report for the parser sources:
# the state CSV reader, the scenario parser and its validation, the sweep parser.
#   scripts/fuzz_coverage.sh [CORPUS]
set -euo pipefail
cd "$(dirname "$0")/.."
corpus="${1:-fuzz/corpus}"
build=build-cov
flags="-O1 -fprofile-instr-generate -fcoverage-mapping"
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fprofile-instr-generate" \
  -DVIBROBED_BUILD_TESTS=OFF -DVIBROBED_BUILD_PYTHON=OFF -DVIBROBED_BUILD_BENCHMARKS=OFF \
  -DVIBROBED_BUILD_EXAMPLES=OFF -DVIBROBED_NATIVE=OFF >/dev/null
names=(state_csv scenario sweep)
cmake --build "$build" -j"${VIBROBED_JOBS:-$(nproc)}" \
  --target "${names[@]/#/fuzz_replay_}" >/dev/null
rm -f "$build"/*.profraw
objects=()
for name in "${names[@]}"; do
  LLVM_PROFILE_FILE="$build/$name.profraw" "$build/fuzz/fuzz_replay_$name" \
    "$corpus/$name" "fuzz/regressions/$name" >/dev/null
  objects+=(-object "$build/fuzz/fuzz_replay_$name")
done
llvm-profdata merge -sparse "$build"/*.profraw -o "$build/fuzz.profdata"
llvm-cov report "${objects[@]:1}" -instr-profile="$build/fuzz.profdata" \
  src/vibrobed/io/state_csv.cpp src/vibrobed/io/scenario_toml.cpp \
  src/vibrobed/io/scenario_document.cpp src/vibrobed/runner/preflight.cpp \
  src/vibrobed/analysis/sweep_spec.cpp

#!/usr/bin/env bash
# find_package(vibrobed) from another project: installs the build tree into a temporary
# prefix, configures and builds tests/package/consumer against it, runs a short scenario
# with it and with the installed CLI, and requires the same summary (timing fields aside).
# Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log"
test -f "$tmp/prefix/lib/cmake/vibrobed/vibrobed-config.cmake"
test -f "$tmp/prefix/include/vibrobed/runner/run.hpp"
test -f "$tmp/prefix/include/vibrobed/core/version.hpp"
cmake -S "$src/tests/package/consumer" -B "$tmp/build" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$tmp/prefix" >"$tmp/configure.log"
cmake --build "$tmp/build" >"$tmp/build.log"
set=(run.transient_cycles=2 run.measure_cycles=10 run.samples_per_cycle=4)
"$tmp/build/consumer" "$src/examples/fig5_n50_f40_alpha10.toml" "${set[@]}" >"$tmp/consumer.json"
args=()
for s in "${set[@]}"; do args+=(--set "$s"); done
"$tmp/prefix/bin/vibrobed" run "$src/examples/fig5_n50_f40_alpha10.toml" "${args[@]}" --quiet \
    --out "$tmp/cli" >/dev/null
/usr/bin/env python3 - "$tmp/consumer.json" "$tmp/cli/summary.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1]))
b = json.load(open(sys.argv[2]))
for k in ("wall_seconds", "events_per_wall_second"):
    b.pop(k, None)
if a != b:
    sys.exit("the consumer's summary differs from the installed CLI's")
PY
echo "installed package: consumer built and its run equals the CLI's"

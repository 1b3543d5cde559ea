#pragma once
// The output directory of one run (docs/FORMATS.md): what `vibrobed run --out DIR` and
// Python's vibrobed.run(..., out=DIR) write, in one place.
#include "vibrobed/runner/run.hpp"

#include <string>

namespace vibrobed {

/// Runs a configuration into a new (or empty) directory: refuses an existing non-empty one
/// with InputError before running, writes the trajectory while running (with
/// output.snapshot_interval, in the format output.trajectory), then profile.csv, timeseries.csv (output.timeseries),
/// final.csv and, last, summary.json, each atomically. callbacks.frame, if set, is called
/// too.
RunResult run_into_directory(const RunConfig& config, const std::string& dir,
                             const RunCallbacks& callbacks = {});

} // namespace vibrobed

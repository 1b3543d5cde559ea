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
///
/// Checkpoints go to DIR/checkpoint (unless callbacks.checkpoint.path says otherwise), every
/// output.checkpoint_interval cycles or about every 10 minutes (runner/checkpoint.hpp) and
/// at the end. A run stopped with Cancelled leaves its checkpoint and
/// DIR/summary.partial.json (partial_summary_json). With callbacks.resume the run continues
/// from that checkpoint in its existing directory, and its files replace the earlier ones.
RunResult run_into_directory(const RunConfig& config, const std::string& dir,
                             const RunCallbacks& callbacks = {});

/// summary.partial.json: summary.json's fields for what was measured so far, with
/// "complete": false and "progress" (cycles done and planned).
nlohmann::json partial_summary_json(const RunConfig& config, const RunResult& result);

} // namespace vibrobed

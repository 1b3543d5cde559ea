#pragma once
// The output directory of one run (docs/FORMATS.md): what `vibrobed run --out DIR` and
// Python's vibrobed.run(..., out=DIR) write, in one place.
#include "vibrobed/runner/run.hpp"

#include <string>

namespace vibrobed {

/// Where the files of a run went (run_into_directory).
struct RunOutput {
    /// The directory that holds the files: the one asked for, or a rescue directory
    /// ($TMPDIR, /tmp or the working directory) when writing there failed; empty when no
    /// directory could take them.
    std::string dir;
    /// Empty when the files are in the directory asked for; else why writing there failed.
    std::string error;
    /// The trajectory could not be committed (it is not in dir).
    bool trajectory_lost = false;
    /// summary.json's text (to print when no directory could take the files).
    std::string summary_json;
};

/// Runs a configuration into a new (or empty) directory. Before running: refuses an
/// existing non-empty directory, and one that is not writable or has less free space than
/// the run's estimated output (docs/reliability.md), with InputError. While running: the
/// trajectory (output.snapshot_interval, in the format output.trajectory). Then
/// profile.csv, timeseries.csv (output.timeseries), final.csv (io/state_csv.hpp format)
/// and, last, summary.json, each atomically. callbacks.frame, if set, is called too.
///
/// Checkpoints go to DIR/checkpoint (unless callbacks.checkpoint.path says otherwise), every
/// output.checkpoint_interval cycles or about every 10 minutes (runner/checkpoint.hpp) and
/// at the end. A run stopped with Cancelled leaves its checkpoint, the trajectory's
/// temporary and DIR/summary.partial.json (partial_summary_json). With callbacks.resume the
/// run continues from that checkpoint in its existing directory (checked for space, not for
/// emptiness), and its files replace the earlier ones.
///
/// A new run that throws anything but Cancelled leaves nothing behind (the directory's
/// contents are removed, and the directory itself if it was created); a resumed one leaves
/// the directory as it was, with the checkpoints it wrote. Results are kept in memory until
/// written: when writing into dir fails they go to a rescue directory and `where` says so;
/// without `where` that is a std::runtime_error naming both.
RunResult run_into_directory(const RunConfig& config, const std::string& dir,
                             const RunCallbacks& callbacks = {}, RunOutput* where = nullptr);

/// summary.partial.json: summary.json's fields for what was measured so far, with
/// "complete": false and "progress" (cycles done and planned).
nlohmann::json partial_summary_json(const RunConfig& config, const RunResult& result);

} // namespace vibrobed

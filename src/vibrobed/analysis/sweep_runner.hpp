#pragma once
// Runs a planned sweep on a local pool of worker threads. Each finished run is written to
// its run directory and then committed to the results store in its own transaction;
// runs already stored (or, without a store, already present as complete run directories)
// are skipped, so rerunning a sweep resumes it.
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/runner/preflight.hpp"
#include "vibrobed/core/cancel.hpp"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace vibrobed {

struct SweepOptions {
    /// The sweep directory: DIR/runs/<run_id>/ and (by default) DIR/sweep.sqlite.
    std::string out_dir;
    /// Worker threads; 0 = std::thread::hardware_concurrency().
    std::size_t jobs = 0;
    /// false (--no-store): write run directories only, never the store (cluster shards).
    bool use_store = true;
    /// The store file; empty = DIR/sweep.sqlite.
    std::string store_path;
    /// Memory cap: fewer workers run at once if jobs runs would not fit (each run's
    /// estimate is in its PlannedRun); force lifts it. The directory is checked for the
    /// space the runs will write (twice their output: run directories and store).
    ResourceLimits limits = default_limits();
    /// When requested, the runs in progress stop (Cancelled) after saving their state to
    /// DIR/runs/<run_id>/checkpoint, and no new run starts; runs already committed stay.
    /// The next invocation continues the interrupted runs from their checkpoints (a
    /// checkpoint that is corrupt or from another build or CPU is ignored: that run starts
    /// afresh). Not owned; may be null.
    const CancelToken* cancel = nullptr;
    /// Run again the runs that this build has failed before (recorded in the store's
    /// failures table, or DIR/runs/<run_id>/error.json without a store). By default they
    /// are skipped and reported as failed: vibrobed's engines are deterministic, so such a
    /// run fails again the same way. Failures recorded by another build (version, compiler,
    /// flags, CPU) and failed LAMMPS runs are always retried.
    bool retry_failed = false;
};

/// Counts for the progress display, after every finished or failed run.
struct SweepProgress {
    /// Runs to execute in this invocation (planned minus skipped).
    std::size_t to_run = 0;
    std::size_t finished = 0;
    std::size_t failed = 0;
    /// Wall time since the first run started [s] and the estimated time left [s].
    double elapsed = 0.0;
    double eta = 0.0;
};

struct SweepReport {
    std::size_t planned = 0;
    /// Already in the store (or complete run directories, without a store).
    std::size_t already_done = 0;
    /// Complete run directories committed to the store before running (an earlier run
    /// finished them but was killed before its commit).
    std::size_t recovered = 0;
    std::size_t ran = 0;
    /// Of the runs that ran: continued from the checkpoint of an interrupted invocation.
    std::size_t resumed = 0;
    std::size_t failed = 0;
    /// Runs skipped because this build failed them before (SweepOptions::retry_failed).
    /// They are listed in failures too, before the runs that failed in this invocation.
    std::size_t failed_before = 0;
    /// Runs another process held a claim on (it runs them) or finished meanwhile: left to
    /// it (rerun the sweep to pick up any it did not finish).
    std::size_t elsewhere = 0;
    /// Workers used, and why fewer than asked if so ("" otherwise).
    std::size_t jobs = 0;
    std::string jobs_note;
    /// "run_id: message" of each failed run (this invocation's, and failed_before's).
    std::vector<std::string> failures;
    /// Its kind, in the same order: "simulation" (a SimulationError, a physics breakdown)
    /// or "input" (an InputError from the engine).
    std::vector<std::string> failure_kinds;
};

/// The store file of a sweep directory: store_path, or DIR/sweep.sqlite.
std::string store_path_for(const std::string& out_dir, const std::string& store_path = "");

/// Creates DIR and DIR/runs if needed; throws InputError if DIR is a file or cannot be
/// created.
void prepare_sweep_directory(const std::string& out_dir);

/// Runs every run of plan not yet done. progress is called (serialised) after each run.
/// A run that throws (SimulationError, InputError) is recorded as failed (failures table,
/// DIR/runs/<id>/error.txt) and the others continue. Each run is claimed (RunClaim) before
/// it starts, so concurrent sweeps on one directory share the runs. Throws InputError
/// before running anything if DIR is not writable or too full. Throws Cancelled, after
/// every worker has stopped, when options.cancel was requested.
SweepReport run_sweep(const std::vector<PlannedRun>& plan, const SweepOptions& options,
                      const std::function<void(const SweepProgress&)>& progress = {});

struct CollectReport {
    std::size_t added = 0;
    std::size_t already_stored = 0;
    /// Directories without summary.json (running, killed or failed).
    std::size_t incomplete = 0;
    /// "dir: reason" of complete-looking directories that cannot be read or whose name is
    /// not the hash of their statepoint (skipped; e.g. truncated by a power loss).
    std::vector<std::string> invalid;
};

/// Commits every complete run directory under DIR/runs/ that is not yet in the store
/// (idempotent). Inconsistent directories are skipped and listed in the report.
CollectReport collect_run_directories(const std::string& out_dir, ResultsStore& store,
                                      std::string_view source = "collect");

} // namespace vibrobed

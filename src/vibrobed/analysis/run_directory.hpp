#pragma once
// Run directories DIR/runs/<run_id>/: summary.json, profile.csv, timeseries.csv,
// signac_statepoint.json ({"engine", "scenario", "version"}, and "inputs" with the digests of
// the files the run read, if any: the run's parameters) and
// signac_job_document.json (run id, sweep parameters, times). summary.json is written last,
// each file atomically, so a directory with summary.json is complete.
#include "vibrobed/analysis/run_record.hpp"

#include <optional>
#include <string>

namespace vibrobed {

/// DIR/runs/<run_id>.
std::string run_directory_path(const std::string& out_dir, const std::string& run_id);

/// Writes (or overwrites) the run directory of a finished run.
void write_run_directory(const std::string& out_dir, const RunRecord& record);

/// Reads a run directory. nullopt if it is incomplete (no summary.json yet). Throws
/// InputError if it is complete but inconsistent (unreadable JSON, or a run id that does
/// not match the hash of its statepoint).
std::optional<RunRecord> read_run_directory(const std::string& run_dir);

/// Writes DIR/runs/<run_id>/error.txt ("kind: message", for people) and error.json (the
/// same with the build, which a later sweep reads to skip a run this build failed).
void write_run_error(const std::string& out_dir, const std::string& run_id,
                     const RunFailure& failure);

/// The failure recorded in DIR/runs/<run_id>/error.json; nullopt if there is none or it
/// cannot be read (then the run is simply run again).
std::optional<RunFailure> read_run_error(const std::string& out_dir, const std::string& run_id);

} // namespace vibrobed

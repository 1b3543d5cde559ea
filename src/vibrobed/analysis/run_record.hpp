#pragma once
// RunRecord: everything kept of one finished run, as stored in the results store (one row)
// and in its run directory DIR/runs/<run_id>/ (docs/sweeps.md).
#include "vibrobed/io/summary.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace vibrobed {

struct RunRecord {
    /// make_run_id(scenario, engine, version, inputs): 16 hex digits.
    std::string run_id;
    /// "md" or "ed".
    std::string engine;
    /// Program version that produced the run.
    std::string version;
    /// The resolved scenario (resolved_json).
    nlohmann::json scenario;
    /// Digests of the input files the run read (input_digests; {} without any).
    nlohmann::json inputs = nlohmann::json::object();
    /// The varied parameters of the sweep point: {"drive.acceleration": 2.0, ...}.
    nlohmann::json params = nlohmann::json::object();
    /// Position of the point in its sweep's expansion (informational).
    std::int64_t point_index = 0;
    /// The whole summary.json (docs/FORMATS.md), typed.
    Summary summary;
    /// profile.csv and timeseries.csv contents (timeseries may be empty).
    std::string profile_csv;
    std::string timeseries_csv;
    /// final.csv: the state at the end of the run (io/writers.hpp final_state_csv); kept in
    /// the run directory only, not in the store (empty when absent).
    std::string final_csv;
    /// UTC wall-clock times, ISO 8601 with milliseconds ("2024-05-01T12:00:00.123Z").
    std::string started_at;
    std::string finished_at;
};

/// The current UTC time as ISO 8601 with milliseconds.
std::string utc_now_iso8601();

/// How a run failed: kind "simulation" (a physics breakdown) or "input" (an InputError
/// from the engine), the message, and the identity of the build that ran it.
struct RunFailure {
    std::string kind;
    std::string message;
    std::string build;
};

} // namespace vibrobed

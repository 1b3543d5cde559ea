#pragma once
// Series of sweeps into one results store: what `vibrobed paper` and `vibrobed study` run.
// Each series is a base scenario and the axes varied over it; all series are planned
// together (a point shared by two series runs once), written out as a scenario file and a
// sweep file per series (OUT/scenarios/ID.toml, OUT/sweeps/ID.toml, for rerunning one by hand
// with `vibrobed sweep`), run by the local worker pool into OUT/sweep.sqlite (resumable: what
// is already stored is not run again) and read back per series.
#include "vibrobed/analysis/run_record.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/core/cancel.hpp"
#include "vibrobed/io/scenario_document.hpp"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace vibrobed {

struct SeriesSweep {
    /// File-safe name (the files' stem).
    std::string id;
    /// One line for the files' header comments: "Series 'ID'<context>: <label>".
    std::string label;
    std::string context;
    /// The base scenario: the bed, the protocol and each varied key at its first value.
    ScenarioDocument base;
    std::vector<SweepAxis> vary;
    /// Vary the axes together (equal lengths) instead of over their product.
    bool zip = false;
};

struct SeriesSweepOptions {
    std::string out_dir;
    /// Worker threads (0 = all cores).
    std::size_t jobs = 0;
    /// When requested, the runs in flight checkpoint and run_series_sweeps throws Cancelled.
    const CancelToken* cancel = nullptr;
    /// Rerun the runs this build failed before (SweepOptions::retry_failed).
    bool retry_failed = false;
};

struct SeriesSweepResult {
    /// Per series, in the order of its sweep's points: the stored records (a failed point
    /// has none).
    std::vector<std::vector<RunRecord>> records;
    /// Runs that failed ("run id: message").
    std::vector<std::string> failures;
    /// How many of them failed for another reason than a physics breakdown (SimulationError).
    std::size_t unexpected_failures = 0;
};

/// Plans, writes, runs what is missing and reads back every series. progress(done, total)
/// after each finished or failed run, done counting the points already stored.
SeriesSweepResult run_series_sweeps(const std::vector<SeriesSweep>& series,
                                    const SeriesSweepOptions& options,
                                    const std::function<void(std::size_t, std::size_t)>& progress = {});

} // namespace vibrobed

#pragma once
// `vibrobed paper figN`: the series of the paper's Tables I and II (and the ED series of
// Figs. 2(b), 4(b)), run as sweeps into one resumable results store, fitted, and drawn with
// the paper's axes. docs/reproduction.md describes each figure and compares the numbers.
#include "vibrobed/core/cancel.hpp"

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vibrobed {

struct PaperOptions {
    /// Output directory (may hold an earlier, possibly interrupted, run: it is resumed).
    std::string out_dir;
    /// Fewer points and cycles: minutes on two cores instead of the paper's statistics.
    bool quick = false;
    /// Worker threads (0 = all cores).
    std::size_t jobs = 0;
    /// When requested, every run in flight checkpoints and the figure stops with Cancelled
    /// (rerunning resumes them). Not owned; may be null.
    const CancelToken* cancel = nullptr;
    /// Rerun the runs this build failed before (by default they are reported as failed
    /// and not rerun: SweepOptions::retry_failed).
    bool retry_failed = false;
};

struct PaperResult {
    /// Fits and comparisons with the paper's numbers (also written to OUT/figN-results.json).
    nlohmann::json results;
    /// Human-readable summary lines.
    std::vector<std::string> summary;
    /// Runs that failed (run id: message); their points are missing from the figure.
    std::vector<std::string> failures;
    /// How many of them failed for another reason than a physics breakdown
    /// (SimulationError): those are not left out by design, and the command fails.
    std::size_t unexpected_failures = 0;
};

/// The figure names: fig1 .. fig5.
const std::vector<std::string>& paper_figure_names();

/// Runs, fits and draws one figure. progress(done, total) after every finished run.
/// Throws InputError for an unknown figure name.
PaperResult run_paper_figure(const std::string& figure, const PaperOptions& options,
                             const std::function<void(std::size_t, std::size_t)>& progress = {});

} // namespace vibrobed

#pragma once
// `vibrobed study 3d`: the scaling of the centre-of-mass rise of a 3D bed, run as resumable
// sweeps into one results store (as `vibrobed paper`), fitted with standard errors and
// drawn: h_cm - h_cm0 (phase zero and time-averaged) against the plate speed A0 omega at
// fixed N, and against N (and X) in a fixed container, by ED with MD checks, frictionless
// and (full study) with friction. docs/3d.md describes the series and compares the
// exponents with the 2D paper, the 1D column (Eq. 4) and Yang & Candela's 3D measurement.
#include "vibrobed/core/cancel.hpp"

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vibrobed {

struct StudyOptions {
    /// Output directory (may hold an earlier, possibly interrupted, run: it is resumed).
    std::string out_dir;
    /// Fewer points and cycles (a few minutes on two cores) instead of the full statistics.
    bool quick = false;
    /// Worker threads (0 = all cores).
    std::size_t jobs = 0;
    /// When requested, every run in flight checkpoints and the study stops with Cancelled
    /// (rerunning resumes them). Not owned; may be null.
    const CancelToken* cancel = nullptr;
    /// Rerun the runs this build failed before (by default they are reported as failed
    /// and not rerun: SweepOptions::retry_failed).
    bool retry_failed = false;
};

struct StudyResult {
    /// Fits and comparisons (also written to OUT/study3d-results.json).
    nlohmann::json results;
    /// Human-readable summary lines.
    std::vector<std::string> summary;
    /// Runs that failed ("run id: message"); their points are missing from the figure.
    std::vector<std::string> failures;
    /// How many of them failed for another reason than a physics breakdown
    /// (SimulationError): those are not left out by design, and the command fails.
    std::size_t unexpected_failures = 0;
};

/// The studies: "3d".
const std::vector<std::string>& study_names();

/// Runs, fits and draws a study (OUT/study3d.png, .svg, OUT/study3d-results.json).
/// progress(done, total) after every finished run. Throws InputError for an unknown study.
StudyResult run_study(const std::string& name, const StudyOptions& options,
                      const std::function<void(std::size_t, std::size_t)>& progress = {});

} // namespace vibrobed

#pragma once
// run_scenario: builds the initial state, runs the chosen engine through the measurement
// protocol and returns every observable as typed values (observe/observables.hpp). Used by
// the CLI, sweeps, the paper's figures and the Python binding.
#include "vibrobed/core/cancel.hpp"
#include "vibrobed/io/run_config.hpp"
#include "vibrobed/io/summary.hpp"
#include "vibrobed/observe/engine.hpp"
#include "vibrobed/observe/observables.hpp"
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/observe/snapshot.hpp"
#include "vibrobed/runner/checkpoint.hpp"

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace vibrobed {

struct RunResult;

struct RunCallbacks {
    /// Fraction of the run done, after every cycle. May throw (e.g. Cancelled) to stop the
    /// run; the exception propagates out of run_scenario.
    std::function<void(double)> progress;
    /// Phase-zero frames (2D), every output.snapshot_interval measurement cycles.
    std::function<void(const Snapshot<2>&, std::size_t cycle)> frame;
    /// Checked between samples (and by the engines inside their loops): once requested,
    /// the run stops with Cancelled. Not owned; may be null.
    const CancelToken* cancel = nullptr;
    /// Where and how often the run's state is saved (runner/checkpoint.hpp): at the cycle
    /// ends the policy picks, when the run stops with Cancelled, and at its end.
    CheckpointPolicy checkpoint;
    /// Continue from this checkpoint (read_checkpoint_file; the configuration from
    /// resume_config) instead of starting afresh. Not owned; may be null.
    const CheckpointFile* resume = nullptr;
    /// Called with what was measured so far when the run stops with Cancelled (after the
    /// checkpoint is written), before Cancelled propagates.
    std::function<void(const RunResult&)> interrupted;
};

/// A snapshot of any dimension (the runner dispatches on Scenario::dim once).
using AnySnapshot = std::variant<Snapshot<1>, Snapshot<2>, Snapshot<3>>;

struct RunResult {
    Measurement measurement;
    /// The state at the end of the run (written as DIR/final.csv, which a later run can
    /// start from).
    AnySnapshot final_state;
    EngineStats stats;
    /// Derived parameters (K/m_red, gamma, t_c, epsilon, epsilon_w, time step, ...).
    DerivedParameters derived;
    /// The top-level observables of summary.json (docs/FORMATS.md).
    Observables observables;
    /// The engine's diagnostics.
    Diagnostics diagnostics;
    std::vector<std::string> warnings;
    /// Run time [s] (timing: not reproducible).
    double wall_seconds = 0.0;
    /// ED: events per second of wall time [1/s] (timing); nullopt for MD.
    std::optional<double> events_per_wall_second;
    /// Where the protocol stands: complete, or (in RunCallbacks::interrupted) how far it got.
    std::size_t transient_cycles_done = 0, measure_cycles_done = 0;
    bool complete = true;
};

/// Everything that can fail before a run starts (validation, building the initial state:
/// beads that do not fit, unreadable CSV). Throws InputError.
void preflight(const RunConfig& config);

/// The measurement protocol of a configuration: period, cycles, samples per cycle, profile
/// bins and range (what run_scenario hands to sample()).
SamplingPlan sampling_plan(const RunConfig& config);

/// The MD options run_scenario uses: md.timestep resolved (t_c/50 when 0, reduced to a
/// divisor of the sample interval; md_resolve_timestep).
MdOptions resolved_md_options(const RunConfig& config);

/// Derived parameters of a configuration, without running (vibrobed check).
DerivedParameters derived_parameters(const RunConfig& config);

/// The summary of a finished run (summary.json, docs/FORMATS.md).
Summary make_summary(const RunConfig& config, const RunResult& result);

/// summary.json's object: summary_to_json(make_summary(config, result)).
nlohmann::json summary_json(const RunConfig& config, const RunResult& result);

/// Runs one simulation. Throws InputError for configurations the engine cannot run,
/// SimulationError for a physics breakdown and Cancelled when callbacks.cancel is set.
RunResult run_scenario(const RunConfig& config, const RunCallbacks& callbacks = {});

} // namespace vibrobed

#pragma once
// run_scenario: builds the initial state, runs the chosen engine through the measurement
// protocol and returns every observable. Used by the CLI and by sweeps.
#include "vibrobed/io/run_config.hpp"
#include "vibrobed/observe/engine.hpp"
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/observe/snapshot.hpp"
#include "vibrobed/runner/preflight.hpp"

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

namespace vibrobed {

struct RunCallbacks {
    /// Fraction of the run done, after every cycle.
    std::function<void(double)> progress;
    /// Phase-zero frames (2D), every output.snapshot_interval measurement cycles.
    std::function<void(const Snapshot<2>&, std::size_t cycle)> frame;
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
    nlohmann::json derived;
    /// Top-level observables of summary.json (see docs/FORMATS.md).
    nlohmann::json observables;
    std::vector<std::string> warnings;
    double wall_seconds = 0.0;
};

/// Derived parameters of a configuration, without running (vibrobed check).
nlohmann::json derived_parameters(const RunConfig& config);

/// summary.json: the observables at top level, then "engine", "version", "scenario"
/// (resolved), "derived", "diagnostics", "warnings" and "wall_seconds" (docs/FORMATS.md).
nlohmann::json summary_json(const RunConfig& config, const RunResult& result);

/// Runs one simulation. Throws InputError for configurations the engine cannot run (it
/// checks the scenario, the engine's parameters and the initial state as preflight does,
/// but not the resource limits: callers check those with preflight) and SimulationError
/// for a physics breakdown.
RunResult run_scenario(const RunConfig& config, const RunCallbacks& callbacks = {});

} // namespace vibrobed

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
#include "vibrobed/runner/preflight.hpp"
#include "vibrobed/scenario/initial_state.hpp"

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
    /// Phase-zero frames, every output.snapshot_interval measurement cycles, in the
    /// scenario's dimension (std::visit the variant, or std::get<Snapshot<D>> when D is
    /// known).
    std::function<void(const AnySnapshot&, std::size_t cycle)> frame;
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

/// The measurement protocol of a configuration: period, cycles, samples per cycle, profile
/// bins and range (what run_scenario hands to sample()).
SamplingPlan sampling_plan(const RunConfig& config);

/// The MD options run_scenario uses: md.timestep resolved (md_automatic_timestep when 0,
/// reduced to a divisor of the sample interval; md_resolve_timestep) and the threads from
/// run.threads (every core when not given).
MdOptions resolved_md_options(const RunConfig& config);

/// The warning of an MD time step above the paper's bound t_c/40 (t_c the shortest contact
/// time of the scenario at the initial state's speeds, speed_bound as initial_speed_bound),
/// or nullopt. The run reports it, and so does preflight (vibrobed check).
std::optional<std::string> md_timestep_warning(const RunConfig& config, double timestep,
                                               double speed_bound);

/// The warning of tangential keys a 1D column ignores (its beads slide along one line and
/// do not spin: contact.friction, contact.wall_friction, ed.tangential_restitution and
/// ed.wall_tangential_restitution have no effect), or nullopt. Reported like the time-step
/// warning.
std::optional<std::string> one_dimensional_friction_warning(const RunConfig& config);

/// The warning that the event-driven engine takes only the restitutions of a Hertz law
/// (engine = "ed" with contact.model = "hertz": its beads are hard; Tsuji's damping gives
/// the same ε at every impact speed, which is what ED's collision rule applies, and the
/// Hertz stiffness and moduli are not used), or nullopt. Reported like the others.
std::optional<std::string> ed_hertz_warning(const RunConfig& config);

/// Derived parameters of a configuration, without running (vibrobed check).
DerivedParameters derived_parameters(const RunConfig& config);

/// The observables of summary.json (docs/FORMATS.md) from a measurement of `beads` beads
/// and the engine's counters: h_cm with errors, Delta h, n_b, h_cm0, X, sigma, energies.
/// run_scenario uses it, and so does the LAMMPS import (lammps/lammps_import.hpp), so that
/// both derive every observable in the same way.
Observables observables_of(const RunConfig& config, const Measurement& measurement,
                           const EngineStats& stats, std::size_t beads);

/// The summary of a finished run (summary.json, docs/FORMATS.md).
Summary make_summary(const RunConfig& config, const RunResult& result);

/// summary.json's object: summary_to_json(make_summary(config, result)).
nlohmann::json summary_json(const RunConfig& config, const RunResult& result);

/// The initial state a run of this configuration starts from, in D = scenario.dim
/// dimensions (runner/preflight.hpp's initial_state: the state CSV or the packing with the
/// engine's options). For code that builds an engine itself (the Python binding) and must
/// start where run_scenario does.
template <int D> ParticleState<D> run_initial_state(const RunConfig& config);

/// Runs one simulation. Throws InputError for configurations the engine cannot run (it
/// checks the scenario, the engine's parameters and the initial state as preflight does,
/// but not the resource limits: callers check those with preflight), SimulationError for a
/// physics breakdown and Cancelled when callbacks.cancel is set.
RunResult run_scenario(const RunConfig& config, const RunCallbacks& callbacks = {});

} // namespace vibrobed

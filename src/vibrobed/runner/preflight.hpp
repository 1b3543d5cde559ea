#pragma once
// Everything that is checked before a run starts and before anything is written
// (docs/reliability.md): the engine's derived parameters (contact stiffness, time step,
// steps per cycle) finite and in range, the initial state built (from a packing, or from
// the state CSV read by io) and validated against the box, and the estimated memory, work
// and output size against their limits. `vibrobed check`, `run` and `sweep --dry-run`
// all go through preflight().
#include "vibrobed/io/run_config.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace vibrobed {

/// The bounds on the work of one run: far above the largest runs anyone makes (10^9 ED
/// events take about two minutes; 10^12 MD particle-steps about six hours on one core) and
/// low enough that a mistyped exponent is caught.
inline constexpr double max_md_particle_steps = 1e15;
inline constexpr double max_ed_events = 1e13;

struct ResourceLimits {
    /// Memory cap [bytes]; nullopt = not checked (e.g. `sweep slurm` without --mem).
    std::optional<double> memory_bytes;
    /// Where the cap comes from, for messages ("MemAvailable of this machine").
    std::string memory_source;
    double md_particle_steps = max_md_particle_steps;
    double ed_events = max_ed_events;
    /// --force: the estimates are made but nothing is refused.
    bool force = false;
};

/// The memory available on this machine [bytes]: MemAvailable of /proc/meminfo (nullopt if
/// it cannot be read).
std::optional<double> available_memory_bytes();

/// The default limits: the memory available on this machine, the work bounds above.
ResourceLimits default_limits(bool force = false);

/// One part of an estimate: what it is, its size, and the scenario key that sets it.
struct EstimatePart {
    std::string what;
    double amount = 0.0;
    std::string key;
};

/// What a run will need, estimated before anything is allocated (docs/reliability.md
/// gives the formulae).
struct ResourceEstimate {
    /// Peak memory [bytes] and its main parts.
    double memory_bytes = 0.0;
    std::vector<EstimatePart> memory;
    /// MD: particle-steps N x steps; ED: events (a stated estimate). The factors, with the
    /// key that sets each, for messages.
    double work = 0.0;
    std::string work_unit;
    std::vector<EstimatePart> work_factors;
    /// Bytes `vibrobed run` writes into its output directory.
    double output_bytes = 0.0;
};

/// The estimate for a configuration whose scenario and engine parameters are valid
/// (check_engine_parameters). with_work = false leaves the work out (work_unit empty),
/// so that the memory can be checked before the engine's parameters. speed_bound [m/s] is
/// initial_speed_bound of the initial state (md/md_engine.hpp; only the Hertz time step
/// depends on it).
ResourceEstimate estimate_resources(const RunConfig& config, bool with_work = true,
                                    double speed_bound = 0.0);

/// Throws InputError (naming the key of the largest part and the estimate) when the
/// estimate exceeds the limits, unless limits.force. check_memory checks the memory alone.
void check_resources(const ResourceEstimate& estimate, const ResourceLimits& limits);
void check_memory(const ResourceEstimate& estimate, const ResourceLimits& limits);

/// The initial state of a run in Dim dimensions: the state CSV (config.initial_file) or
/// the packing (the ED lattice with ed_lattice_play), completed with masses and velocities.
/// Does not validate it.
template <int Dim> ParticleState<Dim> initial_state(const RunConfig& config);

/// Validates the initial state for the configuration's engine (scenario/state_validation):
/// MD tolerates overlaps up to md_overlap_tolerance, ED only rounding.
template <int Dim>
void validate_initial_state(const RunConfig& config, const ParticleState<Dim>& state);

struct PreflightReport {
    /// Number of beads N.
    std::size_t beads = 0;
    ResourceEstimate estimate;
    /// What the run would warn about before it starts (an MD time step above t_c/40).
    std::vector<std::string> warnings;
};

/// Checks everything that can fail before a run starts: the scenario, the engine's derived
/// parameters, the resources (before building the state), the initial state. Throws
/// InputError naming the key, the value and the rule.
PreflightReport preflight(const RunConfig& config, const ResourceLimits& limits);
PreflightReport preflight(const RunConfig& config);

/// The engine-specific checks of derived parameters alone (part of preflight): MD contact
/// stiffness, damping and time step finite and normal, steps per cycle finite, and no
/// certain breakdown (a resting bed's weight, the initial speed or the plate's peak speed
/// pressing beads more than half a diameter into each other or into the plate).
void check_engine_parameters(const RunConfig& config, double speed_bound = 0.0);

extern template ParticleState<1> initial_state<1>(const RunConfig&);
extern template ParticleState<2> initial_state<2>(const RunConfig&);
extern template ParticleState<3> initial_state<3>(const RunConfig&);

} // namespace vibrobed

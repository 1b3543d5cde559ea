#pragma once
// Checkpoints of a run (docs/FORMATS.md "checkpoint", docs/reliability.md): what run_scenario
// saves so that a resumed run is bit for bit the run that was never interrupted, and the
// configuration a resume may use.
//
// Payload fields, in order: "init" (the initial ParticleState, from which the engines take
// their fixed per-bead parameters), "timestep" (MD: the resolved time step [s]; ED: 0),
// "engine" (MdState or EdState, through their field visitors), "sampler" (SamplerState:
// the measurement protocol's position and accumulators), "wall_seconds" (run time so far).
#include "vibrobed/io/checkpoint.hpp"
#include "vibrobed/io/run_config.hpp"
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace vibrobed {

/// The wall time between checkpoints when output.checkpoint_interval is 0 [s].
inline constexpr double default_checkpoint_wall_interval = 600.0;

/// Where and how often run_scenario saves the run's state (RunCallbacks::checkpoint).
struct CheckpointPolicy {
    /// The checkpoint file; empty: no checkpoints.
    std::string path;
    /// Every this many cycles (transient and measured together; output.checkpoint_interval);
    /// 0: at the first cycle end after wall_interval of wall time since the last one.
    std::size_t interval_cycles = 0;
    /// [s], used when interval_cycles is 0.
    double wall_interval = default_checkpoint_wall_interval;
};

/// The payload of a run checkpoint.
template <int Dim, class State>
std::string encode_run_payload(const ParticleState<Dim>& init, double timestep, const State& engine,
                               const SamplerState& sampler, double wall_seconds) {
    checkpoint::Writer w;
    w.field("init", init);
    w.field("timestep", timestep);
    w.field("engine", engine);
    w.field("sampler", sampler);
    w.field("wall_seconds", wall_seconds);
    return w.take();
}

/// A run checkpoint's payload read back.
template <int Dim, class State> struct RunPayload {
    ParticleState<Dim> init;
    double timestep = 0.0;
    State engine;
    SamplerState sampler;
    double wall_seconds = 0.0;
};

template <int Dim, class State>
RunPayload<Dim, State> decode_run_payload(const std::string& payload, const std::string& where) {
    checkpoint::Reader r(payload, where);
    RunPayload<Dim, State> p;
    r.field("init", p.init);
    r.field("timestep", p.timestep);
    r.field("engine", p.engine);
    r.field("sampler", p.sampler);
    r.field("wall_seconds", p.wall_seconds);
    r.finish();
    return p;
}

/// The header of a run checkpoint: checkpoint_build_identity() under "identity", the
/// resolved scenario, the directory relative paths in it resolve against, the engine and
/// dimension, and the progress (cycles done, time, and `frames`: the trajectory frames the
/// run has handed out so far, those a resume keeps).
nlohmann::json run_checkpoint_header(const RunConfig& config, const SamplerState& sampler,
                                     double time, std::uint64_t frames);

/// Keys a resume may change: run.measure_cycles, run.threads (MD results do not depend on
/// it) and output.* (output.profile_bins and output.profile_phases only before the
/// measurement has begun).
[[nodiscard]] bool resume_may_change(const std::string& key);

/// The configuration to resume a checkpoint with: its resolved scenario with the overrides
/// ("key=value" as --set). Throws InputError for a key a resume may not change, a
/// measure_cycles below the cycles already measured, or a scenario this build resolves
/// differently.
RunConfig resume_config(const CheckpointFile& checkpoint, const std::vector<std::string>& overrides,
                        const std::string& where);

/// Refuses (InputError, exit 2) a checkpoint from another build or kind of CPU unless
/// allow_different_machine; then returns the differences (for a warning; empty if none).
std::vector<std::string> check_checkpoint_machine(const CheckpointFile& checkpoint,
                                                  const std::string& where,
                                                  bool allow_different_machine);

} // namespace vibrobed

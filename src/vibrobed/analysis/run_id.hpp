#pragma once
// Stable run identifiers: the same resolved scenario, engine and program version always give
// the same id, so rerunning a sweep (or a shard of it) never repeats finished work.
#include "vibrobed/core/hash.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace vibrobed {

/// A key of the resolved scenario that changes neither the physics nor any observable of
/// the run (only which files are written, or how fast), and so is left out of the run id:
/// runs that differ only in these keys have the same id and are run once.
struct RunIdNeutralKey {
    /// Table and key: "output", "trajectory" for output.trajectory.
    std::string_view table;
    std::string_view key;
    /// JSON of the value the key is hashed as, or empty: the key is removed before hashing.
    /// Keys that existed when run ids were introduced are hashed as their default value
    /// (so a scenario that does not set them keeps its id); later keys are removed.
    std::string_view hashed_as;
};

/// The neutral keys (docs/sweeps.md). Extend this list for any key that cannot change the
/// results (thread counts, checkpoint cadence), never for one that can.
inline constexpr RunIdNeutralKey run_id_neutral_keys[] = {
    {"output", "snapshot_interval", "0"},   // frames only: the sampler measures the same
    {"output", "trajectory", ""},           // the frames' file format
    {"output", "checkpoint_interval", ""},  // how often the state is saved
    {"lammps", "ranks", ""},                // how many MPI ranks run LAMMPS
    {"lammps", "executable", ""},           // which LAMMPS binary
    {"lammps", "mpirun", ""},               // which MPI launcher
    {"run", "threads", ""},                 // MD results are the same for any thread count
};

/// The resolved scenario as it enters the run id: every neutral key reset to its
/// hashed_as value or removed.
[[nodiscard]] nlohmann::json run_id_scenario(const nlohmann::json& resolved_scenario);

/// The canonical text hashed for a run id: run_id_scenario(...) dumped as compact JSON
/// (keys sorted, shortest round-trip numbers), then engine and version, one per line; then,
/// only if the run reads input files, "inputs " and their digests as compact JSON
/// (input_digests(): {"particles.initial": "fnv1a64:..."}), so that editing a file gives
/// new ids while every scenario without one keeps its id.
[[nodiscard]] std::string run_id_text(const nlohmann::json& resolved_scenario,
                                      std::string_view engine, std::string_view version,
                                      const nlohmann::json& inputs = nlohmann::json::object());

/// Run id: fnv1a64(run_id_text(...)) as 16 lower-case hex digits.
[[nodiscard]] std::string make_run_id(const nlohmann::json& resolved_scenario,
                                      std::string_view engine, std::string_view version,
                                      const nlohmann::json& inputs = nlohmann::json::object());

} // namespace vibrobed

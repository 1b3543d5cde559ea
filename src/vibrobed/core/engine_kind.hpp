#pragma once
// Which engine runs a scenario: soft-sphere MD, event-driven hard spheres, or LAMMPS (the
// scenario's MD model exported as a LAMMPS input deck, run by the external program and read
// back; src/vibrobed/lammps/, docs/lammps.md). A plain tag
// shared by the configuration (io/run_config.hpp), the results (observe/observables.hpp)
// and the Python binding, so that no code has to guess the engine from what it wrote.
#include <optional>
#include <string_view>

namespace vibrobed {

enum class EngineKind { md, ed, lammps };

/// "md", "ed" or "lammps", the spelling of the scenario key `engine` and of summary.json.
inline const char* engine_name(EngineKind e) {
    switch (e) {
    case EngineKind::md: return "md";
    case EngineKind::ed: return "ed";
    case EngineKind::lammps: return "lammps";
    }
    return "md";
}

/// The engine spelled "md", "ed" or "lammps"; nullopt for anything else.
inline std::optional<EngineKind> engine_from_name(std::string_view name) {
    if (name == "md") return EngineKind::md;
    if (name == "ed") return EngineKind::ed;
    if (name == "lammps") return EngineKind::lammps;
    return std::nullopt;
}

/// Whether the engine runs the soft-sphere model (MD's contact laws, time step and
/// requirements): vibrobed's MD engine and LAMMPS.
inline bool soft_sphere(EngineKind e) { return e != EngineKind::ed; }

} // namespace vibrobed

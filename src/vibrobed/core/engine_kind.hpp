#pragma once
// Which engine runs a scenario: soft-sphere MD or event-driven hard spheres. A plain tag
// shared by the configuration (io/run_config.hpp), the results (observe/observables.hpp)
// and the Python binding, so that no code has to guess the engine from what it wrote.
#include <optional>
#include <string_view>

namespace vibrobed {

enum class EngineKind { md, ed };

/// "md" or "ed", the spelling of the scenario key `engine` and of summary.json.
inline const char* engine_name(EngineKind e) { return e == EngineKind::md ? "md" : "ed"; }

/// The engine spelled "md" or "ed"; nullopt for anything else.
inline std::optional<EngineKind> engine_from_name(std::string_view name) {
    if (name == "md") return EngineKind::md;
    if (name == "ed") return EngineKind::ed;
    return std::nullopt;
}

} // namespace vibrobed

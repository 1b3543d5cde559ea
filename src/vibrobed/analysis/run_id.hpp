#pragma once
// Stable run identifiers: the same resolved scenario, engine and program version always give
// the same id, so rerunning a sweep (or a shard of it) never repeats finished work.
#include "vibrobed/core/hash.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace vibrobed {

/// The canonical text hashed for a run id: the resolved scenario dumped as compact JSON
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

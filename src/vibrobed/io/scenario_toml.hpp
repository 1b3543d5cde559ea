#pragma once
// Scenario files (TOML, SI units; every key in docs/scenario.md) to RunConfig, and the
// resolved configuration back to JSON. The only place that knows the file format.
#include "vibrobed/io/run_config.hpp"

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vibrobed {

/// Parses TOML text. base_dir resolves relative paths (particles.initial CSV files).
/// overrides are "key.path=value" strings (value in TOML syntax; bare words are strings)
/// applied before interpretation. Throws InputError naming key, value and rule.
/// initial_file, if given, is the state CSV that particles.initial names, already read (a
/// resumed run takes it from its checkpoint, so the file need not exist any more, and an
/// edited file changes nothing): it is used instead of reading the file.
RunConfig parse_scenario(std::string_view toml_text, const std::string& base_dir = ".",
                         const std::vector<std::string>& overrides = {},
                         std::shared_ptr<const StateFile> initial_file = nullptr);

/// Reads and parses a scenario file.
RunConfig load_scenario_file(const std::string& path,
                             const std::vector<std::string>& overrides = {});

/// The digests of every file the run reads besides the scenario, by the key naming it:
/// {"particles.initial": "fnv1a64:<16 hex digits>"} for a state CSV, {} otherwise. Part of
/// run ids (analysis/run_id.hpp) and of summary.json.
nlohmann::json input_digests(const RunConfig& config);

/// The configuration with every default filled in, as JSON (the "scenario" object of
/// summary.json); parse_scenario of its TOML rendering gives the same RunConfig, except
/// that box.height is written as 0 with an open top (unused; kept so that run ids stay
/// stable), a key a file may not give.
nlohmann::json resolved_json(const RunConfig& config);

} // namespace vibrobed

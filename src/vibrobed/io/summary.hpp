#pragma once
// summary.json (docs/FORMATS.md) as a typed value, and the JSON form of the observables,
// derived parameters and diagnostics (observe/observables.hpp). Writing and reading go
// through these functions only, so every reader of a summary (sweeps, the results store,
// the paper's figures, the Python binding) sees the same fields with the same types.
#include "vibrobed/core/engine_kind.hpp"
#include "vibrobed/observe/observables.hpp"

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace vibrobed {

/// Everything summary.json holds.
struct Summary {
    /// The top-level observables.
    Observables observables;
    /// "engine": "md", "ed" or "lammps".
    EngineKind engine = EngineKind::md;
    /// "version": the program version that produced the run.
    std::string version;
    /// "scenario": the resolved scenario (io/scenario_toml.hpp resolved_json).
    nlohmann::json scenario = nlohmann::json::object();
    /// "inputs", only for runs that read a file besides the scenario: the digests of those
    /// files (io/scenario_toml.hpp input_digests), part of the run's identity.
    nlohmann::json inputs = nlohmann::json::object();
    /// "derived".
    DerivedParameters derived;
    /// "diagnostics".
    Diagnostics diagnostics;
    /// "warnings": physics warnings, one sentence each.
    std::vector<std::string> warnings;
    /// "wall_seconds" [s]: run time (a timing field, not reproducible).
    double wall_seconds = 0.0;
    /// "events_per_wall_second" [1/s]: ED only (timing field).
    std::optional<double> events_per_wall_second;
};

// JSON forms; the names and layout are those of docs/FORMATS.md. from_json accepts what
// to_json writes (and the summaries of earlier versions, where a missing optional field is
// unknown) and throws InputError naming the field that is missing or has the wrong type.
void to_json(nlohmann::json& j, const Observables& o);
void from_json(const nlohmann::json& j, Observables& o);
void to_json(nlohmann::json& j, const DerivedParameters& d);
void from_json(const nlohmann::json& j, DerivedParameters& d);
void to_json(nlohmann::json& j, const Diagnostics& d);
void from_json(const nlohmann::json& j, Diagnostics& d);
void to_json(nlohmann::json& j, const Summary& s);
void from_json(const nlohmann::json& j, Summary& s);

/// summary.json's object.
nlohmann::json summary_to_json(const Summary& s);
/// A Summary from summary.json's object. Throws InputError for a malformed summary.
Summary summary_from_json(const nlohmann::json& j);

/// One derived parameter as people read it: its summary.json name, the paper's symbol, its
/// unit ("1" for dimensionless) and meaning, and the value (nullopt: not applicable).
struct ParameterRow {
    const char* name;
    const char* symbol;
    const char* unit;
    const char* meaning;
    std::optional<double> value;
    /// true for counts printed as integers.
    bool integer = false;
};

/// The derived parameters in reading order (drive, beads, contact, bed, sampling, MD), the
/// rows that do not apply left out.
std::vector<ParameterRow> derived_rows(const DerivedParameters& d);

/// A value with 4 significant digits ("1.800e-03", "0.9200", "75.80"; integers as such).
std::string format_quantity(double value, bool integer = false);

} // namespace vibrobed

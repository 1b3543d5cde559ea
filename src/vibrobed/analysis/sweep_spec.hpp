#pragma once
// Sweep files (TOML, docs/sweeps.md): a base scenario, fixed overrides and parameter axes
// (lists, linear and log-spaced ranges) combined as a product or zipped, times a list of
// engines. Parsing, expansion into points and validation of every point before any run.
#include "vibrobed/core/cancel.hpp"
#include "vibrobed/io/run_config.hpp"
#include "vibrobed/runner/preflight.hpp"
#include "vibrobed/io/scenario_document.hpp"

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace vibrobed {

/// One parameter value: as TOML text (for a "key=value" scenario override) and as JSON
/// (for the results store).
struct ParameterValue {
    std::string toml;
    nlohmann::json json;
};

/// One varied scenario key and its values, in file order.
struct SweepAxis {
    std::string key;
    std::vector<ParameterValue> values;
    /// Line of the key in the sweep file (1-based), for error messages.
    std::size_t line = 0;
    /// Column of its value on that line (1-based): the order of axes in an inline table.
    std::size_t column = 0;
};

/// A fixed override applied to every run.
struct SweepSetting {
    std::string key;
    ParameterValue value;
    std::size_t line = 0;
    std::size_t column = 0;
};

struct SweepSpec {
    /// The sweep file as given (for messages).
    std::string path;
    /// The base scenario, resolved relative to the sweep file's directory.
    std::string base;
    /// The base scenario as a value, for sweeps built in code (the paper's series, Python):
    /// when set it is used instead of reading `base`, which then only names it.
    std::optional<ScenarioDocument> base_document;
    /// Engines crossed with every point; empty = the base scenario's engine.
    std::vector<EngineKind> engines;
    /// true: combine = "zip" (axes advance together); false: "product" (every combination).
    bool zip = false;
    std::vector<SweepSetting> set;
    std::vector<SweepAxis> vary;
};

/// One expanded point: the overrides that turn the base scenario into this run.
struct SweepPoint {
    /// Position in the expansion (engine outermost, then the axes in file order, the last
    /// fastest).
    std::size_t index = 0;
    EngineKind engine = EngineKind::md;
    /// "key=value" (TOML value syntax) for load_scenario_file: [set], then [vary], then engine.
    std::vector<std::string> overrides;
    /// The varied parameters of this point: {"drive.acceleration": 2.0, ...}.
    nlohmann::json params = nlohmann::json::object();
};

/// A validated point, ready to run.
struct PlannedRun {
    SweepPoint point;
    RunConfig config;
    /// resolved_json(config).
    nlohmann::json scenario;
    /// input_digests(config).
    nlohmann::json inputs = nlohmann::json::object();
    /// make_run_id(scenario, engine, version, inputs).
    std::string run_id;
    /// What the run needs (preflight).
    ResourceEstimate estimate;
};

/// The most values one range may give (count), so that a mistyped count is refused before
/// the values are made.
inline constexpr std::size_t max_range_count = 1'000'000;
/// A parameter value from a number, string or boolean (TOML text and JSON as a sweep file's
/// values: floats in shortest round-trip form).
ParameterValue parameter_value(double v);
ParameterValue parameter_value(std::int64_t v);
ParameterValue parameter_value(const std::string& v);
ParameterValue parameter_bool(bool v);

/// The values of a range axis, as { range = [first, last], count = n } (linear) or
/// { log = [first, last], count = n } in a sweep file: a + (b - a) k/(n - 1), or
/// a (b/a)^(k/(n-1)); the ends exact; count = 1 gives first. integral: rounded to integers
/// (as ranges whose ends are TOML integers). Throws InputError (what names the axis) for
/// count < 1, non-finite ends, a log range with an end <= 0, or repeated integers.
std::vector<ParameterValue> range_values(const std::string& what, double first, double last,
                                         std::size_t count, bool log, bool integral = false);

/// The sweep as a sweep file (docs/sweeps.md) whose base is base_path (as written, relative
/// to the sweep file): engines, combine, [set], and every [vary] axis as the list of its
/// values. parse_sweep of the text gives the same points.
std::string sweep_to_toml(const SweepSpec& spec, const std::string& base_path);

/// Parses sweep text. path is used in messages and to resolve the base scenario. Throws
/// InputError naming the line and key (unknown top-level key, empty list or range,
/// count < 1, log range with an end <= 0, mixed types in a list, zip of unequal lengths).
SweepSpec parse_sweep(const std::string& text, const std::string& path);

/// Reads and parses a sweep file.
SweepSpec load_sweep_file(const std::string& path);

/// Every point of the sweep (engines x combined axes). engines empty uses base_engine.
std::vector<SweepPoint> expand_sweep(const SweepSpec& spec, EngineKind base_engine);

/// Number of points expand_sweep would give (engines x combined axes), without expanding;
/// a double, as a product of long axes can exceed any integer.
double sweep_point_count(const SweepSpec& spec);

/// Memory one planned point takes [bytes] (its configuration, resolved scenario and
/// overrides), for the check of the plan's size.
inline constexpr double planned_point_bytes = 16.0 * 1024;

/// Expands the sweep and validates every point (load_scenario_file + preflight with
/// limits) before anything runs; points with the same run id are kept once (the first).
/// The number of points is checked against the memory cap before the expansion. Throws
/// InputError naming the sweep-file line of the offending key, or the point's parameters;
/// Cancelled between points when cancel is set (a long plan stops on a signal).
std::vector<PlannedRun> plan_sweep(const SweepSpec& spec, const ResourceLimits& limits,
                                   const CancelToken* cancel = nullptr);
std::vector<PlannedRun> plan_sweep(const SweepSpec& spec);

/// Parses "i/n" (0 <= i < n) for --shard; throws InputError.
std::pair<std::size_t, std::size_t> parse_shard(const std::string& text);

/// The runs of shard i of n: those whose position in the plan is i mod n.
std::vector<PlannedRun> select_shard(const std::vector<PlannedRun>& plan, std::size_t i,
                                     std::size_t n);

} // namespace vibrobed

#pragma once
// A scenario as a document of keys and values, before interpretation: what a scenario file
// says, built from TOML text, a file, JSON (a Python dict) or key-by-key in code, and turned
// back into TOML. config() interprets it with parse_scenario, so every rule and message is
// the one of `vibrobed run`. Used by the paper's series (analysis values instead of text)
// and by the Python binding's Scenario.
#include "vibrobed/io/run_config.hpp"

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace vibrobed {

class ScenarioDocument {
  public:
    /// An empty document (base_dir ".").
    ScenarioDocument() = default;

    /// Parses TOML text. base_dir resolves relative paths (particles.initial). Throws
    /// InputError "scenario line L column C: ..." for a syntax error, as parse_scenario.
    static ScenarioDocument from_toml(std::string_view text, std::string base_dir = ".");
    /// Reads a scenario file (relative paths resolve against its directory). Throws
    /// InputError "scenario file \"PATH\": cannot be read" as load_scenario_file.
    static ScenarioDocument from_file(const std::string& path);
    /// From a JSON object of tables and values (the same nesting as the TOML file; the
    /// "scenario" object of summary.json is one). Throws InputError for values TOML cannot
    /// hold (null inside a list, a top-level value that is not an object).
    static ScenarioDocument from_json(const nlohmann::json& j, std::string base_dir = ".");

    /// Sets a dotted key ("drive.acceleration") to a value: a number, string, boolean, list
    /// or table (JSON types); null removes the key. Missing tables are created. Throws
    /// InputError when a prefix of the key is a value, not a table, or the key is empty.
    void set(std::string_view key, const nlohmann::json& value);
    /// Removes a dotted key (and tables left empty); false if it was not there.
    bool unset(std::string_view key);
    /// The value at a dotted key; null if absent.
    [[nodiscard]] nlohmann::json get(std::string_view key) const;

    /// The document as TOML: top-level values, then one [table] per section, keys in
    /// alphabetical order, floats in shortest round-trip form. Comments are not kept.
    [[nodiscard]] std::string to_toml() const;
    /// The document as JSON (tables as objects).
    [[nodiscard]] const nlohmann::json& to_json() const { return root_; }

    /// Interprets the document (parse_scenario with these overrides, "key=value" in TOML
    /// value syntax as `--set`). Throws InputError naming key, value and rule. initial_file:
    /// the state CSV already read, used instead of reading particles.initial (parse_scenario).
    [[nodiscard]] RunConfig config(const std::vector<std::string>& overrides = {},
                                   std::shared_ptr<const StateFile> initial_file = nullptr) const;

    /// Directory against which relative paths resolve.
    [[nodiscard]] const std::string& base_dir() const { return base_dir_; }
    void set_base_dir(std::string dir) { base_dir_ = std::move(dir); }

  private:
    nlohmann::json root_ = nlohmann::json::object();
    std::string base_dir_ = ".";
};

/// A double in TOML's float syntax, shortest round-trip form ("40.0", "7e-05", "inf").
std::string toml_float(double v);

} // namespace vibrobed

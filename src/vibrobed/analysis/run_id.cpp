#include "vibrobed/analysis/run_id.hpp"

#include <fmt/format.h>

namespace vibrobed {

nlohmann::json run_id_scenario(const nlohmann::json& resolved_scenario) {
    nlohmann::json s = resolved_scenario;
    for (const auto& k : run_id_neutral_keys) {
        const std::string table(k.table), key(k.key);
        if (!s.is_object() || !s.contains(table) || !s[table].is_object() ||
            !s[table].contains(key))
            continue;
        if (k.hashed_as.empty()) s[table].erase(key);
        else s[table][key] = nlohmann::json::parse(k.hashed_as);
    }
    // The resolved scenario leaves box.height out with an open top; ids were made when it
    // was written as 0 there, and keep that form.
    if (s.is_object() && s.contains("box") && s["box"].is_object() && !s["box"].contains("height") &&
        s["box"].value("top", "") == "open")
        s["box"]["height"] = 0.0;
    return s;
}

std::string run_id_text(const nlohmann::json& resolved_scenario, std::string_view engine,
                        std::string_view version, const nlohmann::json& inputs) {
    // nlohmann::json objects are std::map-ordered, so dump() is canonical.
    nlohmann::json scenario = run_id_scenario(resolved_scenario);
    // A state CSV enters by its digest (below), not by its path: the same file named
    // relative to another directory, or absolutely (as Slurm tasks name the sweep file), is
    // the same run.
    if (inputs.is_object() && inputs.contains("particles.initial") && scenario.is_object() &&
        scenario.contains("particles") && scenario["particles"].is_object() &&
        scenario["particles"].contains("initial"))
        scenario["particles"]["initial"] = "file";
    std::string text = scenario.dump();
    text += '\n';
    text += engine;
    text += '\n';
    text += version;
    // Without input files the text (and so every id) is what it was before inputs
    // entered the id.
    if (inputs.is_object() && !inputs.empty()) {
        text += "\ninputs ";
        text += inputs.dump();
    }
    return text;
}

std::string make_run_id(const nlohmann::json& resolved_scenario, std::string_view engine,
                        std::string_view version, const nlohmann::json& inputs) {
    return fmt::format("{:016x}", fnv1a64(run_id_text(resolved_scenario, engine, version, inputs)));
}

} // namespace vibrobed

#include "vibrobed/analysis/store_fit.hpp"

#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/sweep_runner.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/summary.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <optional>
#include <string_view>

namespace vibrobed {
namespace {

std::string quantity_sql(const std::string& name, const char* option) {
    if (auto sql = store_quantity_sql(name)) return *sql;
    throw InputError(fmt::format("{} {}: must be a column, a summary.json field or a scenario key "
                                 "(letters, digits, _ and .)",
                                 option, name));
}

nlohmann::json param_json(const FitParameter& p) { return {{"value", p.value}, {"error", p.error}}; }
nlohmann::json quality_json(const FitQuality& q) {
    return {{"n", q.n},           {"dof", q.dof}, {"chi2", q.chi2}, {"reduced_chi2", q.reduced_chi2},
            {"errors_scaled", q.errors_scaled}, {"weighted", q.weighted}};
}

bool usable_error(const std::optional<double>& e) { return e && *e > 0.0; }

nlohmann::json unit_json(const std::optional<std::string>& unit) {
    return unit ? nlohmann::json(*unit) : nlohmann::json(nullptr);
}

} // namespace

std::optional<std::string> store_quantity_sql(const std::string& name) {
    for (const auto& c : store_columns)
        if (name == c.name) return name;
    const bool bare = !name.empty() && name.find_first_not_of("abcdefghijklmnopqrstuvwxyz"
                                                              "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.") ==
                                           std::string::npos;
    if (!bare) return std::nullopt;
    // (The name holds no quote, so it cannot leave the JSON paths.)
    return fmt::format("COALESCE(json_extract(summary_json, '$.{0}'), "
                       "json_extract(params_json, '$.\"{0}\"'), "
                       "json_extract(scenario_json, '$.{0}'))",
                       name);
}

std::optional<std::string> quantity_unit(const std::string& name) {
    // Summary fields and scenario keys by unit. Errors have their quantity's unit.
    static const std::vector<std::pair<std::string, std::vector<std::string>>> by_unit = {
        {"m",
         {"h_cm_phase0", "h_cm_mean", "h_cm0", "delta_h", "delta_h_mean", "max_overlap",
          "diagnostics.transient_max_overlap", "diagnostics.grid_top",
          "drive.amplitude", "particles.diameter", "box.width", "box.depth", "box.radius", "box.height", "md.skin", "ed.grid_height"}},
        {"m/s",
         {"A0_omega", "particles.initial_speed", "contact.reference_speed", "ed.resting_speed"}},
        {"m/s^2", {"gravity.g"}},
        {"m^2/s^2", {"mean_square_speed"}},
        {"s",
         {"t_ev", "measured_time", "wall_seconds", "contact.contact_time", "md.timestep",
          "run.cycle_period"}},
        {"1/s",
         {"mean_spin", "spin_rms", "events_per_wall_second", "drive.frequency", "contact.damping",
          "contact.tangential_damping"}},
        {"1/s^2", {"contact.stiffness_per_mass"}},
        {"J",
         {"kinetic_energy", "potential_energy", "elastic_energy", "rotational_energy",
          "translational_temperature", "rotational_temperature"}},
        {"kg/m^3", {"particles.density"}},
        {"Pa", {"contact.youngs_modulus", "contact.wall_youngs_modulus"}},
        {"1",
         {"alpha", "X", "n_b", "sigma", "sigma_paper_estimate", "max_overlap_over_d",
          "temperature_ratio", "samples", "drive.acceleration",
          "particles.count", "particles.polydispersity", "particles.inertia_factor",
          "particles.random_height_factor", "contact.restitution", "contact.wall_restitution",
          "contact.poisson_ratio", "contact.wall_poisson_ratio", "contact.friction",
          "contact.wall_friction", "contact.tangential_stiffness_ratio",
          "ed.tangential_restitution", "ed.wall_tangential_restitution", "dimension", "seed",
          "run.transient_cycles", "run.measure_cycles", "run.samples_per_cycle",
          "collisions.pair", "collisions.plate", "collisions.wall", "collisions.total"}},
    };
    // derived.*: the units of `vibrobed check`'s table (k_t is N/m or Pa by the law: left
    // out).
    if (name.starts_with("derived.")) {
        DerivedParameters d;
        d.spring.emplace();
        d.hertz.emplace();
        d.friction.emplace();
        d.md.emplace();
        for (const auto& row : derived_rows(d))
            if (name.substr(8) == row.name && name != "derived.tangential_stiffness")
                return std::string(row.unit);
        return std::nullopt;
    }
    const std::string_view suffix = "_error", scenario = "scenario.";
    std::string base = name.ends_with(suffix) ? name.substr(0, name.size() - suffix.size()) : name;
    if (base.starts_with(scenario)) base.erase(0, scenario.size()); // summary.json's scenario
    for (const auto& [unit, names] : by_unit)
        for (const auto& n : names)
            if (n == base) return unit;
    // The engines' other diagnostics are counts and fractions (docs/FORMATS.md).
    if (base.starts_with("diagnostics.")) return std::string("1");
    return std::nullopt;
}

std::optional<std::string> prefactor_unit(const std::string& y, const std::string& x,
                                          const std::optional<std::string>& x2) {
    auto unit = quantity_unit(y);
    const auto ux = quantity_unit(x);
    const auto ux2 = x2 ? quantity_unit(*x2) : std::optional<std::string>("1");
    if (!unit || !ux || !ux2) return std::nullopt;
    if (*ux != "1") *unit += fmt::format(" ({})^-a", *ux);
    if (*ux2 != "1") *unit += fmt::format(" ({})^-b", *ux2);
    return unit;
}

std::string quantity_label(const std::string& name) {
    const auto unit = quantity_unit(name);
    return unit && *unit != "1" ? fmt::format("{} [{}]", name, *unit) : name;
}

StoreFit fit_store(const StoreFitRequest& a) {
    const std::string path = store_path_for(a.dir, a.store);
    if (!std::filesystem::exists(path))
        throw InputError(fmt::format("{}: no results store (run a sweep or `sweep collect` first)", path));
    const ResultsStore store(path, ResultsStore::Mode::read_only);
    std::vector<std::string> exprs = {quantity_sql(a.x, "--x"), quantity_sql(a.y, "--y")};
    if (a.collapse) exprs.push_back(quantity_sql(a.x2, "--x2"));
    const bool want_error = a.y_error != "none";
    const std::string err_name = a.y_error.empty() ? a.y + "_error" : a.y_error;
    if (want_error) exprs.push_back(quantity_sql(err_name, "--y-error"));
    std::vector<std::string> labels = {"--x", "--y"};
    if (a.collapse) labels.push_back("--x2");
    labels.push_back("--y-error");
    const auto rows = store.select_numbers(exprs, a.where, labels);

    StoreFit out;
    out.store = path;
    // Rows with x, y (and x2); and which of them have a usable error.
    std::vector<std::vector<double>> usable;
    std::vector<bool> has_error;
    const std::size_t nvalues = a.collapse ? 3 : 2;
    for (const auto& row : rows) {
        bool ok = true;
        for (std::size_t k = 0; k < nvalues; ++k) ok = ok && row[k].has_value();
        if (!ok) {
            ++out.skipped_rows_with_null;
            continue;
        }
        std::vector<double> v;
        for (std::size_t k = 0; k < nvalues; ++k) v.push_back(*row[k]);
        const bool e = want_error && usable_error(row.back());
        if (e) v.push_back(*row.back());
        usable.push_back(std::move(v));
        has_error.push_back(e);
    }
    std::size_t with_error = 0;
    for (const bool e : has_error) with_error += e;
    // An error column named explicitly that no run has is a misspelt name, not a reason to
    // fit unweighted.
    if (want_error && !a.y_error.empty() && !rows.empty()) {
        bool any = false;
        for (const auto& row : rows) any = any || row.back().has_value();
        if (!any)
            throw InputError(fmt::format("--y-error {}: no stored run in {} has a value for it (a "
                                         "store column, summary.json field or SQL expression; "
                                         "\"none\" fits unweighted)",
                                         a.y_error, path));
    }
    const bool weighted = want_error && with_error > 0;
    // No row has a usable error (runs too short for one, or a quantity without errors).
    out.unweighted_for_lack_of_errors = want_error && with_error == 0;
    std::vector<double> x, y, x2, e;
    for (std::size_t r = 0; r < usable.size(); ++r) {
        if (weighted && !has_error[r]) {
            ++out.skipped_rows_without_error;
            continue;
        }
        x.push_back(usable[r][0]);
        y.push_back(usable[r][1]);
        if (a.collapse) x2.push_back(usable[r][2]);
        if (weighted) e.push_back(usable[r].back());
    }
    if (y.empty())
        throw InputError(fmt::format("fit: no runs with {}{} in {}{}", a.x, a.collapse ? ", " + a.x2 : "",
                                     path, a.where.empty() ? "" : " where " + a.where));
    if (weighted) out.y_error = err_name;
    // Log axes: a run whose value is not positive (a bed that did not rise) is named with the
    // condition that leaves such runs out.
    for (const auto& [values, name, option] :
         {std::tuple{&x, &a.x, "--x"}, std::tuple{&y, &a.y, "--y"}, std::tuple{&x2, &a.x2, "--x2"}})
        for (const double v : *values)
            if (!(v > 0.0))
                throw InputError(fmt::format("fit: {} {} = {:.4g} in a stored run: must be > 0 on "
                                             "log axes; leave such runs out with --where \"{} > 0\"",
                                             option, *name, v, quantity_sql(*name, option)));

    nlohmann::json& j = out.json;
    j["store"] = path;
    j["where"] = a.where;
    j["y"] = a.y;
    j["y_error"] = weighted ? nlohmann::json(err_name) : nlohmann::json(nullptr);
    j["skipped_rows_with_null"] = out.skipped_rows_with_null;
    j["skipped_rows_without_error"] = out.skipped_rows_without_error;
    if (a.collapse) {
        const CollapseFit f = fit_collapse(x, x2, y, e);
        out.model = fmt::format("{} = C * {}^a * {}^b", a.y, a.x, a.x2);
        j["model"] = "collapse";
        j["x1"] = a.x;
        j["x2"] = a.x2;
        j["a"] = param_json(f.exponent_x1);
        j["b"] = param_json(f.exponent_x2);
        j["C"] = param_json(f.prefactor);
        j["log_C"] = param_json(f.log_prefactor);
        j["C_unit"] = unit_json(prefactor_unit(a.y, a.x, a.x2));
        j["covariance_a_b"] = f.covariance_x1_x2;
        out.parameters = {{"a", f.exponent_x1}, {"b", f.exponent_x2}, {"C", f.prefactor},
                          {"ln C", f.log_prefactor}};
        out.quality = f.quality;
    } else {
        const PowerLawFit f = fit_power_law(x, y, e);
        out.model = fmt::format("{} = C * {}^a", a.y, a.x);
        j["model"] = "power_law";
        j["x"] = a.x;
        j["a"] = param_json(f.exponent);
        j["C"] = param_json(f.prefactor);
        j["log_C"] = param_json(f.log_prefactor);
        j["C_unit"] = unit_json(prefactor_unit(a.y, a.x));
        out.parameters = {{"a", f.exponent}, {"C", f.prefactor}, {"ln C", f.log_prefactor}};
        out.quality = f.quality;
    }
    j["quality"] = quality_json(out.quality);
    return out;
}

} // namespace vibrobed

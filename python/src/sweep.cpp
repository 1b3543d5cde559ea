#include "bindings.hpp"

#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/run_directory.hpp"
#include "vibrobed/analysis/store_fit.hpp"
#include "vibrobed/analysis/sweep_runner.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/profile_table.hpp"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <mutex>
#include <optional>
#include <regex>

namespace vibrobed::python {
namespace {

namespace fs = std::filesystem;

/// The axis keys of a dict's "vary" in the dict's order, flattened as the sweep file's
/// tables are ("drive": {"frequency": [...]} is "drive.frequency"); a dict with range, log
/// or count is a range, not a table.
void vary_order(const py::handle& node, const std::string& prefix, std::vector<std::string>& out) {
    if (!py::isinstance<py::dict>(node)) {
        out.push_back(prefix);
        return;
    }
    const auto d = node.cast<py::dict>();
    if (d.contains("range") || d.contains("log") || d.contains("count")) {
        out.push_back(prefix);
        return;
    }
    for (const auto& [k, v] : d) {
        const auto key = k.cast<std::string>();
        vary_order(v, prefix.empty() ? key : prefix + "." + key, out);
    }
}

/// A sweep from a path or a dict with the keys of a sweep file (docs/sweeps.md); the dict's
/// base may be a path, a Scenario or a scenario dict. Axes are combined in the dict's order
/// (the last varying fastest), as a file's are in file order.
SweepSpec spec_from(const py::handle& arg) {
    if (!py::isinstance<py::dict>(arg)) return load_sweep_file(to_json(arg).get<std::string>());
    py::dict d = arg.cast<py::dict>();
    if (!d.contains("base")) throw InputError::missing("base", "required (a scenario path, Scenario or dict)");
    const py::object base = d["base"];
    std::optional<Scenario> base_scenario;
    std::string base_name = "<python scenario>";
    if (py::isinstance<py::str>(base) || py::hasattr(base, "__fspath__"))
        base_name = to_json(base).get<std::string>();
    else
        base_scenario = scenario_from(base);
    // The rest is read by the sweep-file parser itself, so that every rule and message is
    // the one of sweep files.
    nlohmann::json rest = nlohmann::json::object();
    for (const auto& [k, v] : d) {
        const auto key = k.cast<std::string>();
        if (key != "base") rest[key] = to_json(v);
    }
    rest["base"] = base_name;
    ScenarioDocument text;
    for (const auto& [k, v] : rest.items()) text.set(k, v);
    SweepSpec spec = parse_sweep(text.to_toml(), "<sweep dict>");
    // The rendered TOML has its keys sorted; put the axes back in the dict's order.
    std::vector<std::string> order;
    if (d.contains("vary")) vary_order(d["vary"], "", order);
    const auto rank = [&](const SweepAxis& a) {
        return std::find(order.begin(), order.end(), a.key) - order.begin();
    };
    std::stable_sort(spec.vary.begin(), spec.vary.end(),
                     [&](const SweepAxis& a, const SweepAxis& b) { return rank(a) < rank(b); });
    if (base_scenario) {
        spec.base = base_name;
        spec.base_document = base_scenario->document();
    } else
        spec.base = base_name; // relative to the current directory
    return spec;
}

py::dict report_dict(const SweepReport& r, const std::string& out) {
    py::dict d;
    d["out"] = out;
    d["planned"] = r.planned;
    d["already_done"] = r.already_done;
    d["recovered"] = r.recovered;
    d["ran"] = r.ran;
    d["resumed"] = r.resumed;
    d["failed"] = r.failed;
    d["failed_before"] = r.failed_before;
    d["elsewhere"] = r.elsewhere;
    d["jobs"] = r.jobs;
    d["failures"] = py::cast(r.failures);
    d["failure_kinds"] = py::cast(r.failure_kinds);
    return d;
}

/// An error of a dict sweep without the line numbers of the TOML the dict was rendered to
/// ("<sweep dict> line 6: [vary] x: ..." is "<sweep dict>: [vary] x: ..."); key, value and
/// rule are kept.
InputError without_dict_lines(const InputError& e) {
    static const std::regex line(R"(<sweep dict> line [0-9]+)");
    const std::string what = std::regex_replace(e.what(), line, "<sweep dict>");
    InputError out(what);
    if (e.key() && e.value()) {
        out = InputError(*e.key(), *e.value(), e.rule());
        if (e.location()) out = out.at(std::regex_replace(*e.location(), line, "<sweep dict>"));
    } else if (e.key()) {
        out = InputError::missing(*e.key(), e.rule());
        if (e.location()) out = out.at(std::regex_replace(*e.location(), line, "<sweep dict>"));
    }
    if (std::string(out.what()) != what) out = InputError(what); // keep the message as shown
    return out;
}

py::dict sweep(const py::object& spec_arg, std::size_t jobs, const py::object& out,
               const py::object& progress, bool retry_failed) {
    std::optional<SweepSpec> parsed;
    std::vector<PlannedRun> plan;
    try {
        parsed = spec_from(spec_arg);
        plan = plan_sweep(*parsed); // validates every point first
    } catch (const InputError& e) {
        if (!py::isinstance<py::dict>(spec_arg)) throw;
        throw without_dict_lines(e);
    }
    const SweepSpec& spec = *parsed;
    SweepOptions o;
    if (!out.is_none()) o.out_dir = to_json(out).get<std::string>();
    else if (py::isinstance<py::dict>(spec_arg))
        throw InputError::missing("out", "required for a sweep given as a dict (the sweep directory)");
    else
        o.out_dir = fs::path(spec.path).stem().string() + ".sweep";
    o.jobs = jobs;
    o.retry_failed = retry_failed;
    Interruptible interrupt;
    o.cancel = &interrupt.token();
    std::mutex mu;
    std::optional<SweepProgress> latest;
    SweepReport report;
    // The workers run in their own threads; this (the calling, usually main) thread polls
    // for Ctrl-C and reports progress.
    const std::exception_ptr failure = run_polling(
        interrupt,
        [&] {
            report = run_sweep(plan, o, [&](const SweepProgress& p) {
                const std::lock_guard lock(mu);
                latest = p;
            });
        },
        [&] {
            std::optional<SweepProgress> p;
            {
                const std::lock_guard lock(mu);
                p.swap(latest);
            }
            if (p && !progress.is_none())
                progress(p->finished + p->failed, p->to_run, p->failed);
        });
    interrupt.rethrow_pending();
    if (failure) std::rethrow_exception(failure);
    if (!progress.is_none()) progress(report.ran + report.failed, report.ran + report.failed, report.failed);
    return report_dict(report, o.out_dir);
}

/// "drive.acceleration" as the JSON pointer "/drive/acceleration" (~ and / escaped).
std::string dotted_to_pointer(const std::string& key) {
    std::string out(1, '/');
    for (const char ch : key) {
        if (ch == '.') out += '/';
        else if (ch == '~') out += "~0";
        else if (ch == '/') out += "~1";
        else out += ch;
    }
    return out;
}

py::dict load_sweep(const py::object& dir_arg, const py::object& store_arg) {
    const std::string dir = to_json(dir_arg).get<std::string>();
    const std::string store_path =
        store_path_for(dir, store_arg.is_none() ? std::string() : to_json(store_arg).get<std::string>());
    if (!fs::exists(store_path))
        throw InputError(fmt::format("{}: no results store (run a sweep or `sweep collect` first)", store_path));
    const ResultsStore store(store_path, ResultsStore::Mode::read_only);
    std::vector<RunRecord> records;
    for (const auto& id : store.run_ids())
        if (auto r = store.get(id)) records.push_back(std::move(*r));
    const auto n = static_cast<py::ssize_t>(records.size());
    py::list run_id, engine, version, started, finished, summary, params, profile;
    py::array_t<std::int64_t> point_index(n);
    std::map<std::string, py::array_t<double>> numeric;
    for (const auto& c : store_columns) numeric.emplace(c.name, py::array_t<double>(n));
    // The varied parameters, one column each (numbers as float, otherwise objects).
    std::map<std::string, py::list> param_columns;
    for (const auto& r : records)
        for (const auto& [k, v] : r.params.items()) param_columns.emplace(k, py::list());
    for (py::ssize_t k = 0; k < n; ++k) {
        const auto& r = records[static_cast<std::size_t>(k)];
        run_id.append(r.run_id);
        engine.append(r.engine);
        version.append(r.version);
        started.append(r.started_at);
        finished.append(r.finished_at);
        point_index.mutable_at(k) = r.point_index;
        for (const auto& c : store_columns)
            numeric.at(c.name).mutable_at(k) = c.value(r.summary).value_or(std::nan(""));
        for (auto& [key, col] : param_columns) {
            // A run of another sweep in the store that did not vary the key has the value of
            // its resolved scenario, as `vibrobed fit` reads it (store_quantity_sql).
            const nlohmann::json* v = r.params.contains(key) ? &r.params[key] : nullptr;
            if (!v) {
                const nlohmann::json::json_pointer path(dotted_to_pointer(key));
                if (r.scenario.contains(path)) v = &r.scenario[path];
            }
            col.append(v ? to_python(*v) : py::none());
        }
        summary.append(to_python(summary_to_json(r.summary)));
        params.append(to_python(r.params));
        profile.append(profile_columns(parse_profile_csv(r.profile_csv)));
    }
    py::dict d;
    d["run_id"] = run_id;
    d["engine"] = engine;
    d["version"] = version;
    d["point_index"] = point_index;
    for (auto& [k, v] : numeric) d[py::str(k)] = v;
    for (auto& [k, v] : param_columns) d[py::str(k)] = v;
    d["params"] = params;
    d["started_at"] = started;
    d["finished_at"] = finished;
    d["summary"] = summary;
    d["profile"] = profile;
    return d;
}

py::dict fit(const py::object& dir, const std::string& x, const std::string& y,
             const py::object& y_error, const std::string& where, bool collapse,
             const std::string& x2, const py::object& store) {
    StoreFitRequest r;
    r.dir = to_json(dir).get<std::string>();
    r.store = store.is_none() ? std::string() : to_json(store).get<std::string>();
    r.x = x;
    r.y = y;
    r.x2 = x2;
    r.y_error = y_error.is_none() ? std::string() : y_error.cast<std::string>();
    r.where = where;
    r.collapse = collapse;
    return to_python(fit_store(r).json).cast<py::dict>();
}

} // namespace

void bind_sweep(py::module_& m) {
    m.def("_sweep", &sweep, py::arg("spec"), py::arg("jobs") = 0, py::arg("out") = py::none(),
          py::arg("progress") = py::none(), py::arg("retry_failed") = false,
          "Runs a sweep (see vibrobed.sweep); progress(done, total, failed) with the GIL held.");
    m.def("_load_sweep", &load_sweep, py::arg("dir"), py::arg("store") = py::none(),
          "The runs of a sweep directory's store as columns (see vibrobed.load_sweep).");
    m.def("fit", &fit, py::arg("dir"), py::arg("x") = "A0_omega", py::arg("y") = "delta_h",
          py::arg("y_error") = py::none(), py::arg("where") = "", py::arg("collapse") = false,
          py::arg("x2") = "X", py::arg("store") = py::none(),
          R"(Fits a power law to a sweep's stored runs, as `vibrobed fit DIR --json`.

y = C x^a, or with collapse=True y = C x^a x2^b (the paper's Eq. 15 collapse), by weighted
least squares on log-log axes (GSL). x, y, x2: store columns, summary fields (dotted
paths such as "derived.amplitude") or scenario keys ("drive.acceleration"); y_error: its error (default "<y>_error" where the runs
have it; "none": unweighted); where: an SQL condition on the runs table. Runs without a
known error are left out of a weighted fit (docs/sweeps.md). Returns the --json dict: a, [b],
C, log_C as {"value", "error"}, C_unit (C's SI unit, None when unknown), quality {n, dof,
chi2, reduced_chi2, errors_scaled, weighted}, skipped_rows_with_null,
skipped_rows_without_error.)");
}

} // namespace vibrobed::python

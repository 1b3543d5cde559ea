#include "vibrobed/analysis/series_sweeps.hpp"

#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/sweep_runner.hpp"
#include "vibrobed/io/writers.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <set>

namespace vibrobed {

SeriesSweepResult run_series_sweeps(const std::vector<SeriesSweep>& series,
                                    const SeriesSweepOptions& o,
                                    const std::function<void(std::size_t, std::size_t)>& progress) {
    namespace fs = std::filesystem;
    const fs::path out(o.out_dir);
    fs::create_directories(out / "scenarios");
    fs::create_directories(out / "sweeps");
    std::vector<std::vector<std::string>> ids(series.size());
    std::vector<PlannedRun> plan;
    std::set<std::string> seen;
    for (std::size_t k = 0; k < series.size(); ++k) {
        const auto& s = series[k];
        const auto scen = out / "scenarios" / (s.id + ".toml");
        const auto sweep = out / "sweeps" / (s.id + ".toml");
        SweepSpec spec;
        spec.path = sweep.string();
        spec.base = scen.string();
        spec.base_document = s.base;
        spec.zip = s.zip;
        spec.vary = s.vary;
        write_file_atomic(scen.string(), fmt::format("# Base scenario of series '{}'{}: {}\n", s.id,
                                                     s.context, s.label) +
                                             spec.base_document->to_toml());
        write_file_atomic(sweep.string(),
                          fmt::format("# Series '{}'{}: {}\n", s.id, s.context, s.label) +
                              sweep_to_toml(spec, "../scenarios/" + s.id + ".toml"));
        for (auto& p : plan_sweep(spec)) {
            ids[k].push_back(p.run_id);
            if (seen.insert(p.run_id).second) plan.push_back(std::move(p));
        }
    }
    SweepOptions so;
    so.out_dir = o.out_dir;
    so.jobs = o.jobs;
    so.cancel = o.cancel;
    so.retry_failed = o.retry_failed;
    const std::size_t total = plan.size();
    const auto report = run_sweep(plan, so, [&](const SweepProgress& p) {
        if (progress) progress(total - p.to_run + p.finished + p.failed, total);
    });
    SeriesSweepResult result;
    result.failures = report.failures;
    for (const auto& kind : report.failure_kinds)
        result.unexpected_failures += kind != "simulation";
    ResultsStore store(store_path_for(o.out_dir), ResultsStore::Mode::read_only);
    for (const auto& list : ids) {
        auto& records = result.records.emplace_back();
        for (const auto& id : list)
            if (auto r = store.get(id)) records.push_back(std::move(*r));
    }
    return result;
}

} // namespace vibrobed

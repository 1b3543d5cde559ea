#include "vibrobed/study/study_3d.hpp"

#include "vibrobed/analysis/fit.hpp"
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/series_sweeps.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/analysis/sweep_runner.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/profile_table.hpp"
#include "vibrobed/io/scenario_document.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/paper/figure_plot.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <numbers>
#include <optional>

namespace vibrobed {
namespace {

namespace fs = std::filesystem;

// ------------------------------------------------------------------ the series

constexpr double kD0 = 1e-3;        // bead diameter d0 [m]
constexpr double kFrequency = 50.0; // f [1/s]
constexpr double kRestitution = 0.95;
/// The common plate speed A0 omega [m/s] of the series over N (alpha = 16 at 50 Hz).
constexpr double kCountSeriesSpeed = 0.5;

/// One series: a base scenario and one swept axis (plate speed or N).
struct Series {
    std::string id;     ///< file-safe name
    std::string label;  ///< legend text
    std::string engine; ///< "md" or "ed"
    std::string marker;
    bool filled = true;
    /// Container: "box" (width x width, walls) or "cylinder" (radius).
    std::string shape = "box";
    double size_d0 = 8.0;                   ///< box width = depth, or cylinder radius, in d0
    int count = 128;                        ///< N (when not swept)
    double plate_speed = kCountSeriesSpeed; ///< A0 omega [m/s] (when not swept)
    double contact_time = 5e-5;             ///< t_c [s] (ED: the TC-model time)
    double friction = 0.0;                  ///< mu (MD)
    /// The swept axis: plate speeds A0 omega [m/s] or bead counts N.
    std::vector<double> speeds;
    std::vector<int> counts;
    /// "speed" or "count": which figure panel and fit the series belongs to.
    [[nodiscard]] std::string axis() const { return speeds.empty() ? "count" : "speed"; }
};

struct Cycles {
    int transient;
    int measure;
};

double omega() { return 2.0 * std::numbers::pi * kFrequency; }

/// The swept axis of a series: drive.amplitude = A0 omega / omega, or particles.count.
SweepAxis axis_of(const Series& s) {
    SweepAxis a;
    if (!s.speeds.empty()) {
        a.key = "drive.amplitude";
        for (const double v : s.speeds) a.values.push_back(parameter_value(v / omega()));
    } else {
        a.key = "particles.count";
        for (const int n : s.counts) a.values.push_back(parameter_value(std::int64_t{n}));
    }
    return a;
}

/// The base scenario of a series: the bed, the drive, the run protocol, and the swept key
/// at its first value (so the scenario runs on its own; every point overrides it).
ScenarioDocument base_document(const Series& s, Cycles cyc) {
    ScenarioDocument doc;
    doc.set("engine", s.engine);
    doc.set("seed", 1);
    doc.set("dimension", 3);
    doc.set("particles.count", s.count);
    doc.set("particles.diameter", kD0);
    if (s.shape == "cylinder") {
        doc.set("box.shape", "cylinder");
        doc.set("box.radius", s.size_d0 * kD0);
    } else {
        doc.set("box.width", s.size_d0 * kD0);
        doc.set("box.depth", s.size_d0 * kD0);
        doc.set("box.sides", "walls");
    }
    doc.set("drive.frequency", kFrequency);
    doc.set("drive.amplitude", s.plate_speed / omega());
    doc.set("contact.restitution", kRestitution);
    doc.set("contact.contact_time", s.contact_time);
    if (s.friction > 0.0) doc.set("contact.friction", s.friction);
    doc.set("run.transient_cycles", cyc.transient);
    doc.set("run.measure_cycles", cyc.measure);
    doc.set("run.samples_per_cycle", 8);
    const SweepAxis a = axis_of(s);
    doc.set(a.key, a.values.front().json);
    return doc;
}

/// The series of the study. Container: a box 8 d0 x 8 d0 with walls (n_b = 64.4, one layer
/// of 64 beads), beads of d0 = 1 mm, eps = 0.95 (eps_w = 0.975), f = 50 Hz, frictionless.
/// ED is the workhorse (the fluidised regime is where it is fast and where the paper's ED
/// and MD agree); MD points check it. ED's TC model runs with t_c = 2e-6 s as a collapse
/// guard only (the paper's ED has t_c = 0).
std::vector<Series> study_series(bool quick) {
    auto pick = [&](auto full, auto q) { return quick ? q : full; };
    std::vector<Series> v;
    Series s;
    s.id = "ed_speed";
    s.label = "ED, N = 128 (2 layers), box 8 d0 x 8 d0";
    s.engine = "ed";
    s.marker = "x";
    s.contact_time = 2e-6;
    s.speeds = pick(std::vector<double>{0.2, 0.25, 0.32, 0.4, 0.5, 0.63, 0.8, 1.0},
                    std::vector<double>{0.25, 0.4, 0.63, 1.0});
    v.push_back(s);

    s = Series{};
    s.id = "ed_count";
    s.label = fmt::format("ED, A0 omega = {} m/s, box 8 d0 x 8 d0", kCountSeriesSpeed);
    s.engine = "ed";
    s.marker = "x";
    s.contact_time = 2e-6;
    s.counts = pick(std::vector<int>{32, 48, 64, 96, 128, 192, 256, 384, 512},
                    std::vector<int>{32, 64, 128, 256});
    v.push_back(s);

    s = Series{};
    s.id = "md_speed";
    s.label = "MD, N = 128, t_c = 5e-5 s";
    s.engine = "md";
    s.marker = "o";
    s.filled = false;
    s.speeds = pick(std::vector<double>{0.25, 0.5, 1.0}, std::vector<double>{0.5});
    v.push_back(s);
    if (quick) return v;

    s = Series{};
    s.id = "md_count";
    s.label = fmt::format("MD, A0 omega = {} m/s, t_c = 5e-5 s", kCountSeriesSpeed);
    s.engine = "md";
    s.marker = "o";
    s.filled = false;
    s.counts = {64, 256};
    v.push_back(s);

    s = Series{};
    s.id = "ed_count_cylinder";
    s.label = fmt::format("ED, A0 omega = {} m/s, cylinder R = 4.5 d0", kCountSeriesSpeed);
    s.engine = "ed";
    s.marker = "+";
    s.shape = "cylinder";
    s.size_d0 = 4.5;
    s.contact_time = 2e-6;
    s.counts = {32, 64, 128, 256, 512};
    v.push_back(s);

    s = Series{};
    s.id = "md_friction_speed";
    s.label = "MD with friction mu = 0.5, N = 128";
    s.engine = "md";
    s.marker = "s";
    s.friction = 0.5;
    s.speeds = {0.25, 0.5, 1.0};
    v.push_back(s);

    s = Series{};
    s.id = "md_friction_count";
    s.label = fmt::format("MD with friction mu = 0.5, A0 omega = {} m/s", kCountSeriesSpeed);
    s.engine = "md";
    s.marker = "s";
    s.friction = 0.5;
    s.counts = {64, 256};
    v.push_back(s);
    return v;
}

// ------------------------------------------------------------------ running

struct SeriesRuns {
    Series series;
    std::vector<RunRecord> records;
};

/// Plans, writes and runs every series (analysis/series_sweeps.hpp) and returns each
/// series' stored records.
std::vector<SeriesRuns> run_series(const std::vector<Series>& list, Cycles cyc,
                                   const StudyOptions& o, StudyResult& result,
                                   const std::function<void(std::size_t, std::size_t)>& progress) {
    std::vector<SeriesSweep> sweeps;
    for (const auto& s : list)
        sweeps.push_back({s.id, s.label, " of vibrobed study 3d", base_document(s, cyc), {axis_of(s)}, false});
    auto r = run_series_sweeps(sweeps, {o.out_dir, o.jobs, o.cancel, o.retry_failed}, progress);
    result.failures = std::move(r.failures);
    result.unexpected_failures = r.unexpected_failures;
    std::vector<SeriesRuns> out;
    for (std::size_t k = 0; k < list.size(); ++k) out.push_back({list[k], std::move(r.records[k])});
    return out;
}

// ------------------------------------------------------------------ fits and figure

const Observables& obs(const RunRecord& r) { return r.summary.observables; }

/// An unknown value as JSON null, not 0.
nlohmann::json optional_json(const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

/// N of a stored run (its resolved scenario).
double count_of(const RunRecord& r) { return r.scenario.at("particles").at("count").get<double>(); }

/// Points used in fits: fluidised (alpha > 1, both rises > 0, with known errors), beds of
/// about one layer or more (N >= 0.9 n_b: below, the beads hardly meet each other and the
/// rise crosses over to that of single balls, e.g. N = 32 in the 8 d0 box, half a layer,
/// rises 7 times more than N = 64; docs/3d.md); MD also with binary collisions (sigma > 2)
/// and penetrations below 0.1 d0 (as `vibrobed paper`).
bool fit_worthy(const RunRecord& r) {
    const auto& o = obs(r);
    // Known, positive errors: a run is never given a made-up weight.
    return o.alpha > 1.0 && o.delta_h > 0.0 && o.delta_h_mean > 0.0 &&
           o.delta_h_error.value_or(0.0) > 0.0 && o.h_cm_mean_error.value_or(0.0) > 0.0 &&
           count_of(r) >= 0.9 * o.n_b &&
           (r.summary.engine == EngineKind::ed ||
            (o.sigma.value_or(0.0) > 2.0 && o.max_overlap_over_d.value_or(1.0) < 0.1));
}

/// x of a record on the series' axis: A0 omega [m/s] or N.
double x_of(const Series& s, const RunRecord& r) {
    return s.axis() == "speed" ? obs(r).A0_omega : count_of(r);
}

struct Points {
    std::vector<double> x, y, e;
};

/// (x, delta_h) or (x, delta_h_mean) with their standard errors.
Points points(const SeriesRuns& sr, bool mean, bool fit_only) {
    Points p;
    for (const auto& r : sr.records) {
        if (fit_only && !fit_worthy(r)) continue;
        const auto& o = obs(r);
        const double y = mean ? o.delta_h_mean : o.delta_h;
        if (!(y > 0.0)) continue;
        p.x.push_back(x_of(sr.series, r));
        p.y.push_back(y);
        // h_cm0 is exact, so the error of delta_h is that of h_cm.
        const auto err = mean ? o.h_cm_mean_error : o.delta_h_error;
        p.e.push_back(std::max(err.value_or(0.0), 1e-12));
    }
    return p;
}

nlohmann::json fit_json(const PowerLawFit& f) {
    return {{"exponent", f.exponent.value},
            {"exponent_error", f.exponent.error},
            {"prefactor", f.prefactor.value},
            {"prefactor_error", f.prefactor.error},
            {"n", f.quality.n},
            {"reduced_chi2", f.quality.reduced_chi2}};
}

std::string versus(double v, double e, const char* who, double ref, double ref_err) {
    const double z = std::abs(v - ref) / std::hypot(e, ref_err);
    const std::string lead = *who ? fmt::format("{} ", who) : std::string();
    return ref_err > 0.0 ? fmt::format("{}{:.3f} +- {:.3f}: {:.1f} sigma", lead, ref, ref_err, z)
                         : fmt::format("{}{:.3f}", lead, ref);
}

nlohmann::json loglog_panel(const std::string& title, const std::string& xlabel,
                            const std::string& ylabel) {
    return {{"title", title},
            {"xlabel", xlabel},
            {"ylabel", ylabel},
            {"xscale", "log"},
            {"yscale", "log"},
            {"series", nlohmann::json::array()},
            {"lines", nlohmann::json::array()},
            {"legend", "best"}};
}

StudyResult study_3d(const StudyOptions& o,
                     const std::function<void(std::size_t, std::size_t)>& progress) {
    StudyResult res;
    const Cycles cyc = o.quick ? Cycles{50, 300} : Cycles{200, 2000};
    const auto runs = run_series(study_series(o.quick), cyc, o, res, progress);

    auto speed_panel = loglog_panel("(a) vs plate speed, N = 128 in a box 8 d0 x 8 d0",
                                    "A0 omega [m/s]", "h_cm - h_cm0 [m]");
    auto count_panel = loglog_panel(
        fmt::format("(b) vs N in a fixed container, A0 omega = {} m/s", kCountSeriesSpeed), "N",
        "h_cm - h_cm0 [m]");
    nlohmann::json profile_panel = {{"title", "(c) rho/rho0 vs h/h_cm (ED, phase zero)"},
                                    {"xlabel", "h / h_cm"},
                                    {"ylabel", "rho / rho0"},
                                    {"yscale", "log"},
                                    {"series", nlohmann::json::array()},
                                    {"lines", nlohmann::json::array()}};
    // The references: the 2D paper (Fig. 2(b): 1.495 +- 0.009; Fig. 4(b): -0.90 +- 0.01),
    // the 1D column (Eq. 4: 2 and -1), Yang & Candela in 3D (time-averaged, N varied in a
    // fixed container: 1.0 +- 0.2 and -0.5 +- 0.1).
    struct Ref {
        double paper2d, paper2d_err, column, yc, yc_err;
    };
    const Ref speed_ref{1.495, 0.009, 2.0, 1.0, 0.2};
    const Ref count_ref{-0.90, 0.01, -1.0, -0.5, 0.1};
    for (const auto& sr : runs) {
        const Series& s = sr.series;
        auto& panel = s.axis() == "speed" ? speed_panel : count_panel;
        const Ref& ref = s.axis() == "speed" ? speed_ref : count_ref;
        for (const bool mean : {false, true}) {
            const Points all = points(sr, mean, false);
            const std::string what = mean ? "time-averaged" : "phase zero";
            auto ser = figure_series(s.label + ", " + what, all.x, all.y, all.e,
                                     mean ? (s.marker == "x" ? "+" : "s") : s.marker,
                                     mean ? false : s.filled);
            panel["series"].push_back(ser);
            const Points fit = points(sr, mean, true);
            if (fit.x.size() < 3) continue;
            const auto f = fit_power_law(fit.x, fit.y, fit.e);
            const std::string key = s.id + (mean ? "_mean" : "_phase0");
            res.results["fits"][key] = fit_json(f);
            res.results["fits"][key]["series"] = s.label;
            res.results["fits"][key]["observable"] = mean ? "delta_h_mean" : "delta_h";
            res.summary.push_back(fmt::format(
                "{} ({}): exponent of {} = {:.3f} +- {:.3f} ({} points); 2D paper {}; 1D "
                "column (Eq. 4) {:.0f}; Yang & Candela (3D, time-averaged) {}",
                s.label, what, s.axis() == "speed" ? "A0 omega" : "N", f.exponent.value,
                f.exponent.error, f.quality.n,
                versus(f.exponent.value, f.exponent.error, "", ref.paper2d, ref.paper2d_err),
                ref.column, versus(f.exponent.value, f.exponent.error, "", ref.yc, ref.yc_err)));
            const double x0 = *std::min_element(fit.x.begin(), fit.x.end());
            const double x1 = *std::max_element(fit.x.begin(), fit.x.end());
            panel["lines"].push_back(
                power_line(fmt::format("{} {} fit: slope {:.2f}", s.engine,
                                       mean ? "mean" : "phase 0", f.exponent.value),
                           f.prefactor.value, f.exponent.value, x0, x1, mean ? ":" : "--"));
        }
        if (s.id == "ed_count")
            for (const auto& r : sr.records) {
                const ProfileTable p = parse_profile_csv(r.profile_csv);
                std::vector<double> x, y;
                for (std::size_t k = 0; k < p.size(); ++k)
                    if (p.rho_over_rho0[k] > 0.0) {
                        x.push_back(p.h_over_hcm[k]);
                        y.push_back(p.rho_over_rho0[k]);
                    }
                auto ps = figure_series(fmt::format("N = {:.0f}", count_of(r)), x, y, {}, ".");
                ps["connect"] = true;
                ps["size"] = 3;
                profile_panel["series"].push_back(ps);
            }
    }
    // The collapse of every fluidised ED point of the box: delta_h = C (A0 omega)^a X^b.
    for (const bool mean : {false, true}) {
        std::vector<double> v, x, y, e;
        for (const auto& sr : runs) {
            if (sr.series.engine != "ed" || sr.series.shape != "box") continue;
            for (const auto& r : sr.records) {
                if (!fit_worthy(r)) continue;
                v.push_back(obs(r).A0_omega);
                x.push_back(obs(r).X);
                y.push_back(mean ? obs(r).delta_h_mean : obs(r).delta_h);
                const auto err = mean ? obs(r).h_cm_mean_error : obs(r).delta_h_error;
                e.push_back(std::max(err.value_or(0.0), 1e-12));
            }
        }
        if (y.size() < 4) continue;
        const auto c = fit_collapse(v, x, y, e);
        const std::string key = mean ? "ed_collapse_mean" : "ed_collapse_phase0";
        res.results["fits"][key] = {{"a", c.exponent_x1.value}, {"a_error", c.exponent_x1.error},
                                    {"b", c.exponent_x2.value}, {"b_error", c.exponent_x2.error},
                                    {"C", c.prefactor.value},   {"C_error", c.prefactor.error},
                                    {"C_unit", "m (m/s)^-a"},
                                    {"n", c.quality.n}};
        res.summary.push_back(fmt::format(
            "ED collapse ({}): h_cm - h_cm0 = C (A0 omega)^a X^b with a = {:.3f} +- {:.3f}, "
            "b = {:.3f} +- {:.3f}, C = {:.4g} +- {:.2g} m (m/s)^-a (2D paper: a = 1.5, b = -1, "
            "C = 0.02 s^1.5 m^-0.5)",
            mean ? "time-averaged" : "phase zero", c.exponent_x1.value, c.exponent_x1.error,
            c.exponent_x2.value, c.exponent_x2.error, c.prefactor.value, c.prefactor.error));
    }
    std::vector<double> lx, ly;
    for (int k = 0; k <= 60; ++k) {
        lx.push_back(0.1 * k);
        ly.push_back(std::exp(-0.1 * k));
    }
    profile_panel["lines"].push_back(
        {{"label", "exp(-h/h_cm)"}, {"x", lx}, {"y", ly}, {"style", "-"}});
    // The runs themselves, for docs/3d.md and for checking.
    for (const auto& sr : runs)
        for (const auto& r : sr.records) {
            const auto& ob = obs(r);
            res.results["runs"].push_back({{"series", sr.series.id},
                                           {"engine", engine_name(r.summary.engine)},
                                           {"N", count_of(r)},
                                           {"A0_omega", ob.A0_omega},
                                           {"alpha", ob.alpha},
                                           {"X", ob.X},
                                           {"n_b", ob.n_b},
                                           {"h_cm0", ob.h_cm0},
                                           {"delta_h", ob.delta_h},
                                           {"delta_h_error", optional_json(ob.delta_h_error)},
                                           {"delta_h_mean", ob.delta_h_mean},
                                           {"delta_h_mean_error", optional_json(ob.h_cm_mean_error)},
                                           {"sigma", optional_json(ob.sigma)},
                                           {"max_overlap_over_d", ob.max_overlap_over_d ? nlohmann::json(*ob.max_overlap_over_d)
                                                                          : nlohmann::json(nullptr)},
                                           {"fit_worthy", fit_worthy(r)}});
        }
    draw_figure({{"title", fmt::format("vibrobed study 3d{}: h_cm - h_cm0 of a 3D bed "
                                       "(eps = {}, f = {} Hz, d0 = 1 mm)",
                                       o.quick ? " --quick" : "", kRestitution, kFrequency)},
                 {"columns", 3},
                 {"panels", {speed_panel, count_panel, profile_panel}},
                 {"width", 16.0},
                 {"height", 5.5}},
                (fs::path(o.out_dir) / "study3d").string());
    return res;
}

} // namespace

const std::vector<std::string>& study_names() {
    static const std::vector<std::string> names = {"3d"};
    return names;
}

StudyResult run_study(const std::string& name, const StudyOptions& o,
                      const std::function<void(std::size_t, std::size_t)>& progress) {
    if (name != "3d") throw InputError("study", "\"" + name + "\"", "must be one of: 3d");
    prepare_sweep_directory(o.out_dir); // bad input (exit 2) names --out
    StudyResult res = study_3d(o, progress);
    res.results["study"] = name;
    res.results["quick"] = o.quick;
    res.results["failures"] = res.failures;
    res.results["summary"] = res.summary;
    write_file_atomic((fs::path(o.out_dir) / "study3d-results.json").string(),
                      res.results.dump(2) + "\n");
    return res;
}

} // namespace vibrobed

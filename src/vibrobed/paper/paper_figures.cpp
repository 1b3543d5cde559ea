#include "vibrobed/paper/paper_figures.hpp"

#include "vibrobed/analysis/fit.hpp"
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/run_directory.hpp"
#include "vibrobed/analysis/series_sweeps.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/analysis/sweep_runner.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/profile_table.hpp"
#include "vibrobed/io/scenario_document.hpp"
#include "vibrobed/io/state_csv.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/paper/figure_plot.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <optional>

namespace vibrobed {
namespace {

namespace fs = std::filesystem;
constexpr double d0 = 1e-3; // the paper's bead diameter [m]

struct Cycles {
    std::int64_t transient;
    std::int64_t measure;
};

/// The bed of one series: the paper's fixed parameters (Tables I and II).
struct Bed {
    EngineKind engine = EngineKind::md;
    std::int64_t count = 50;
    double width_over_d = 13.0;
    bool periodic = false;
    double restitution = 0.92;
    /// epsilon_w; unset: the default (1 + eps)/2.
    std::optional<double> wall_restitution;
    double contact_time = 7e-5;
    double polydispersity = 0.0;
    /// Fixed [drive] keys, e.g. {"frequency", 40.0}.
    std::vector<std::pair<std::string, double>> drive;
};

/// One series of runs: a bed and the axes varied over it.
struct Series {
    std::string id;     ///< file-safe name
    std::string label;  ///< legend text (the paper's symbol and parameters)
    std::string marker; ///< matplotlib marker
    bool filled = true;
    /// Profile legends (Figs. 3, 5): this text, then the varied values.
    std::string legend;
    Bed bed;
    std::vector<SweepAxis> vary;
    bool zip = false;
};

SweepAxis list_axis(std::string key, const std::vector<double>& values) {
    SweepAxis a{std::move(key), {}, 0};
    for (const double v : values) a.values.push_back(parameter_value(v));
    return a;
}
SweepAxis count_axis(const std::vector<std::int64_t>& counts) {
    SweepAxis a{"particles.count", {}, 0};
    for (const auto n : counts) a.values.push_back(parameter_value(n));
    return a;
}
/// Whether a range's ends are whole numbers. Such ranges are rounded to integers, the
/// sweep-file rule for integer ends (docs/sweeps.md), which the paper's series have always
/// followed (e.g. the ED alphas 2, 8, 28, 106, 400), so their run ids stay as they were.
bool integral_ends(double a, double b) { return a == std::floor(a) && b == std::floor(b); }
/// count log-spaced values in [a, b]; one value: their geometric mean.
SweepAxis log_axis(std::string key, double a, double b, std::size_t count) {
    if (count == 1) return list_axis(std::move(key), {std::sqrt(a * b)});
    return {key, range_values(key, a, b, count, true, integral_ends(a, b)), 0};
}
/// count linearly spaced values in [a, b]; one value: the middle.
SweepAxis linear_axis(std::string key, double a, double b, std::size_t count) {
    if (count == 1) return list_axis(std::move(key), {0.5 * (a + b)});
    return {key, range_values(key, a, b, count, false, integral_ends(a, b)), 0};
}

/// The base scenario of a series: the bed, the run protocol, and each varied key at its
/// first value (so the scenario runs on its own; every point overrides those keys).
ScenarioDocument base_document(const Series& s, Cycles cyc) {
    const Bed& b = s.bed;
    ScenarioDocument doc;
    doc.set("engine", engine_name(b.engine));
    doc.set("seed", 1);
    doc.set("particles.count", b.count);
    doc.set("particles.diameter", d0);
    doc.set("particles.polydispersity", b.polydispersity);
    doc.set("box.width", b.width_over_d * d0);
    doc.set("box.sides", b.periodic ? "periodic" : "walls");
    for (const auto& [k, v] : b.drive) doc.set("drive." + k, v);
    doc.set("contact.restitution", b.restitution);
    doc.set("contact.contact_time", b.contact_time);
    if (b.wall_restitution) doc.set("contact.wall_restitution", *b.wall_restitution);
    doc.set("run.transient_cycles", cyc.transient);
    doc.set("run.measure_cycles", cyc.measure);
    doc.set("run.samples_per_cycle", 8);
    for (const auto& a : s.vary) doc.set(a.key, a.values.front().json);
    return doc;
}

struct SeriesRuns {
    Series series;
    std::vector<RunRecord> records;
};

/// Plans, writes and runs every series (analysis/series_sweeps.hpp) and returns each
/// series' stored records.
std::vector<SeriesRuns> run_series(const std::vector<Series>& list, Cycles cyc,
                                   const PaperOptions& o, PaperResult& result,
                                   const std::function<void(std::size_t, std::size_t)>& progress) {
    std::vector<SeriesSweep> sweeps;
    for (const auto& s : list) sweeps.push_back({s.id, s.label, "", base_document(s, cyc), s.vary, s.zip});
    auto r = run_series_sweeps(sweeps, {o.out_dir, o.jobs, o.cancel, o.retry_failed}, progress);
    result.failures = std::move(r.failures);
    result.unexpected_failures = r.unexpected_failures;
    std::vector<SeriesRuns> out;
    for (std::size_t k = 0; k < list.size(); ++k) out.push_back({list[k], std::move(r.records[k])});
    return out;
}

const Observables& obs(const RunRecord& r) { return r.summary.observables; }
double or_nan(const std::optional<double>& v) { return v.value_or(std::nan("")); }

/// The paper's selection for fits: fluidised (alpha > 1, delta_h > 0), binary collisions
/// (sigma > 2), and a penetration small enough for the linear model: x_max < 0.1 d0 (a
/// fifth of the radius; the paper dropped "the values where x_max was found to be too
/// large", i.e. comparable to the radius). And a known error (docs/sweeps.md: a run too
/// short for block averaging is never given a made-up weight). LAMMPS runs report neither
/// collisions nor penetrations (docs/lammps.md): for them sigma is the paper's own estimate
/// l/(v_bar t_c) and the penetration is not checked.
bool fit_worthy(const RunRecord& r) {
    const auto& o = obs(r);
    const bool lammps = r.summary.engine == EngineKind::lammps;
    const double sigma = lammps ? or_nan(o.sigma_paper_estimate) : or_nan(o.sigma);
    return o.alpha > 1.0 && o.delta_h > 0.0 && o.delta_h_error && *o.delta_h_error > 0.0 &&
           (r.summary.engine == EngineKind::ed ||
            (sigma > 2.0 && (!o.max_overlap_over_d || *o.max_overlap_over_d < 0.1)));
}

nlohmann::json fit_json(const PowerLawFit& f) {
    return {{"exponent", f.exponent.value}, {"exponent_error", f.exponent.error},
            {"prefactor", f.prefactor.value}, {"prefactor_error", f.prefactor.error},
            {"n", f.quality.n}, {"reduced_chi2", f.quality.reduced_chi2}};
}

std::string cmp(double v, double e, double paper, double paper_err) {
    const double z = std::abs(v - paper) / std::hypot(e, paper_err);
    return fmt::format("{:.3f} +- {:.3f} (paper {:.3f} +- {:.3f}: {:.1f} sigma)", v, e, paper,
                       paper_err, z);
}

/// Points (x, y = delta_h / (A0 omega)^scale_exponent, error of y; NaN where unknown) of a
/// series' runs with delta_h > 0 (log axes); only the fit-worthy runs when fit_only.
struct Points {
    std::vector<double> x, y, e;
    void append(const Points& p) {
        x.insert(x.end(), p.x.begin(), p.x.end());
        y.insert(y.end(), p.y.begin(), p.y.end());
        e.insert(e.end(), p.e.begin(), p.e.end());
    }
};
Points collect(const SeriesRuns& sr, double Observables::*xkey, bool fit_only,
               double scale_exponent = 0.0) {
    Points p;
    for (const auto& r : sr.records) {
        if (fit_only && !fit_worthy(r)) continue;
        const auto& o = obs(r);
        if (!(o.delta_h > 0.0)) continue;
        const double scale = scale_exponent != 0.0 ? std::pow(o.A0_omega, scale_exponent) : 1.0;
        p.x.push_back(o.*xkey);
        p.y.push_back(o.delta_h / scale);
        p.e.push_back(o.delta_h_error ? *o.delta_h_error / scale : std::nan(""));
    }
    return p;
}

/// An empty log-log panel; the legend goes outside the axes (to the right) when it would
/// cover points.
nlohmann::json loglog_panel(const std::string& title, const std::string& xlabel,
                            const std::string& ylabel, const std::string& legend = "best") {
    return {{"title", title},   {"xlabel", xlabel},
            {"ylabel", ylabel}, {"xscale", "log"},
            {"yscale", "log"},  {"series", nlohmann::json::array()},
            {"lines", nlohmann::json::array()}, {"legend", legend}};
}

// ---------------------------------------------------------------- Fig. 2 (Table I)

std::vector<Series> fig2_series(bool quick) {
    auto n = [&](std::size_t full, std::size_t q) { return quick ? q : full; };
    /// One row of Table I: walls (L = 13 d0) or periodic (L = 14 d0), N = 50, eps = 0.92.
    auto row = [](std::string id, std::string label, std::string marker, bool filled,
                  bool periodic, double tc, std::pair<std::string, double> drive, SweepAxis vary) {
        Series s;
        s.id = std::move(id);
        s.label = std::move(label);
        s.marker = std::move(marker);
        s.filled = filled;
        s.bed.periodic = periodic;
        s.bed.width_over_d = periodic ? 14.0 : 13.0;
        s.bed.contact_time = tc;
        s.bed.drive = {std::move(drive)};
        s.vary = {std::move(vary)};
        return s;
    };
    const char* A = "drive.amplitude";
    const char* F = "drive.frequency";
    const std::pair<std::string, double> f40{"frequency", 40.0}, f100{"frequency", 100.0};
    auto amp = [](double a) { return std::pair<std::string, double>{"amplitude", a}; };
    std::vector<Series> v = {
        row("t1_f40_tc7e-4", "◁ f=40 Hz, t_c=7e-4 s", "<", false, false, 7e-4, f40,
            log_axis(A, 0.08e-3, 5.9e-3, n(7, 4))),
        row("t1_f40_tc7e-4_w005", "● as ◁, w = 0.05", "o", true, false, 7e-4, f40,
            log_axis(A, 0.08e-3, 5.9e-3, n(7, 3))),
        row("t1_f40_tc7e-5", "▲ f=40 Hz, t_c=7e-5 s", "^", true, false, 7e-5, f40,
            log_axis(A, 3.1e-3, 7.0e-3, n(4, 3))),
        row("t1_f100_tc7e-4", "◇ f=100 Hz, t_c=7e-4 s", "D", false, false, 7e-4, f100,
            log_axis(A, 0.01e-3, 0.32e-3, n(5, 3))),
        row("t1_f100_tc7e-5", "◇ f=100 Hz, t_c=7e-5 s", "D", false, false, 7e-5, f100,
            log_axis(A, 1.25e-3, 4.34e-3, n(4, 3))),
        row("t1_A063_tc2.2e-4", "○ A0=0.63 d0, f=20-57 Hz", "o", false, false, 2.2e-4,
            amp(0.63e-3), linear_axis(F, 20.0, 57.0, n(4, 3))),
        row("t1_A055_tc7e-5", "○ A0=0.55 d0, f=60-90 Hz", "o", false, false, 7e-5, amp(0.55e-3),
            linear_axis(F, 60.0, 90.0, n(3, 2))),
        row("t1_A050_tc2.2e-5", "○ A0=0.50 d0, f=100-141 Hz", "o", false, false, 2.2e-5,
            amp(0.50e-3), linear_axis(F, 100.0, 141.0, n(3, 2))),
        row("t1_p_A055_tc7e-5", "■ periodic L=14 d0, A0=0.55 d0, f=60-90 Hz", "s", true, true,
            7e-5, amp(0.55e-3), linear_axis(F, 60.0, 90.0, n(3, 2))),
        row("t1_p_A050_tc2.2e-5", "■ periodic, A0=0.50 d0, f=100-141 Hz", "s", true, true,
            2.2e-5, amp(0.50e-3), linear_axis(F, 100.0, 141.0, n(3, 2))),
        row("t1_p_A016_tc2.2e-4", "□ periodic, A0=0.16 d0, f=40-98 Hz", "s", false, true, 2.2e-4,
            amp(0.16e-3), linear_axis(F, 40.0, 98.0, n(4, 3))),
        // Table I gives 5e-6 < A0/d0 < 1e-4 for this row; read as A0/d0 that is A0 = 5 nm to
        // 0.1 um and alpha = 0.003 to 0.06, where a bed never leaves the plate and cannot
        // appear on Fig. 2(a)'s log axes. As A0 in metres (5e-3 to 0.1 d0, alpha = 3.2 to
        // 64) the row is the paper's "extremely small amplitudes (and high frequencies)"
        // inside the figure's alpha range (docs/reproduction.md).
        row("t1_p_f400_tc2.2e-4", "+ periodic, f=400 Hz, A0=5e-3..0.1 d0", "+", false, true,
            2.2e-4, {"frequency", 400.0}, log_axis(A, 5e-6, 1e-4, n(3, 2))),
    };
    v[1].bed.polydispersity = 0.05;
    Series ed = row("ed_f100", "× ED, f=100 Hz, eps_w=0.96", "x", true, false,
                    2.2e-6, // TC model as a collapse guard only: the paper's ED has t_c = 0
                    f100, log_axis("drive.acceleration", 2.0, 400.0, n(9, 5)));
    ed.bed.engine = EngineKind::ed;
    ed.bed.wall_restitution = 0.96;
    v.push_back(ed);
    return v;
}

/// The power law y = c x^a drawn over the points' x range.
nlohmann::json fitted_line(const std::string& label, const PowerLawFit& f,
                           const std::vector<double>& x, const std::string& style = "--") {
    return power_line(label, f.prefactor.value, f.exponent.value,
                      *std::min_element(x.begin(), x.end()), *std::max_element(x.begin(), x.end()),
                      style);
}

PaperResult fig2(const PaperOptions& o, const std::function<void(std::size_t, std::size_t)>& pr) {
    PaperResult res;
    const Cycles cyc = o.quick ? Cycles{50, 300} : Cycles{200, 2000};
    const auto runs = run_series(fig2_series(o.quick), cyc, o, res, pr);
    // Thirteen series: the legend sits beside panel (a), not on its points.
    auto pa = loglog_panel(R"((a) $h_{cm} - h_{cm0}$ vs $\alpha$ (N = 50, $\varepsilon$ = 0.92; Table I))",
                           R"($\alpha = A_0\omega^2/g$)", R"($h_{cm} - h_{cm0}$ [m])", "outside");
    auto pb = loglog_panel(R"((b) vs $A_0\omega$: MD (Table I) and ED)", R"($A_0\omega$ [m/s])",
                           R"($h_{cm} - h_{cm0}$ [m])", "upper left");
    Points fit, ed, all;
    for (const auto& sr : runs) {
        const Points p = collect(sr, &Observables::alpha, false);
        pa["series"].push_back(figure_series(sr.series.label, p.x, p.y, {}, sr.series.marker,
                                             sr.series.filled));
        if (sr.series.bed.engine == EngineKind::ed)
            ed.append(collect(sr, &Observables::A0_omega, true));
        else {
            fit.append(collect(sr, &Observables::A0_omega, true));
            all.append(collect(sr, &Observables::A0_omega, false));
        }
    }
    pb["series"].push_back(figure_series("MD, all points", all.x, all.y, {}, ".", true));
    pb["series"].push_back(figure_series("MD, used in the fit", fit.x, fit.y, fit.e, "o", false));
    pb["series"].push_back(figure_series("ED", ed.x, ed.y, ed.e, "x", true));
    if (fit.x.size() >= 3) {
        const auto f = fit_power_law(fit.x, fit.y, fit.e);
        res.results["md_fit_vs_A0_omega"] = fit_json(f);
        res.summary.push_back("Fig. 2(b) MD slope of h_cm - h_cm0 vs A0 omega: " +
                              cmp(f.exponent.value, f.exponent.error, 1.495, 0.009) +
                              fmt::format(", {} points", f.quality.n));
        pb["lines"].push_back(
            fitted_line(fmt::format("MD fit, slope {:.3f}", f.exponent.value), f, fit.x));
    }
    if (ed.x.size() >= 3) {
        const auto f = fit_power_law(ed.x, ed.y, ed.e);
        res.results["ed_fit_vs_A0_omega"] = fit_json(f);
        res.summary.push_back("Fig. 2(b) ED slope: " +
                              cmp(f.exponent.value, f.exponent.error, 1.495, 0.009) +
                              fmt::format(", {} points", f.quality.n));
    }
    draw_figure({{"title", "Fig. 2"}, {"columns", 2}, {"panels", {pa, pb}}, {"width", 13.0},
                 {"height", 5.0}},
                (fs::path(o.out_dir) / "fig2").string());
    return res;
}

// ---------------------------------------------------------------- Fig. 4 (Table II)

std::vector<Series> fig4_series(bool quick) {
    auto pick = [&](std::vector<double> full, std::vector<double> q) { return quick ? q : full; };
    auto pickn = [&](std::vector<std::int64_t> full, std::vector<std::int64_t> q) {
        return quick ? q : full;
    };
    auto md = [](std::string id, std::string label, std::string marker, bool filled,
                 std::int64_t n, double f, double alpha, double tc, std::vector<SweepAxis> vary,
                 bool zip = false) {
        Series x;
        x.id = std::move(id);
        x.label = std::move(label);
        x.marker = std::move(marker);
        x.filled = filled;
        x.bed.count = n;
        x.bed.contact_time = tc;
        x.bed.drive = {{"frequency", f}, {"acceleration", alpha}};
        x.vary = std::move(vary);
        x.zip = zip;
        return x;
    };
    const char* eps = "contact.restitution";
    std::vector<Series> v;
    v.push_back(md("t2_n50_f40_a10", "▽ N=50, f=40 Hz, alpha=10", "v", false, 50, 40, 10, 7e-5,
                   {list_axis(eps, pick({0.5, 0.7, 0.8, 0.9, 0.95, 0.9825}, {0.6, 0.9, 0.95}))}));
    v.push_back(md("t2_n50_f100_a10", "▴ N=50, f=100 Hz, alpha=10", "^", true, 50, 100, 10, 7e-5,
                   {list_axis(eps, pick({0.94, 0.96, 0.98, 0.99}, {0.96}))}));
    v.push_back(md("t2_n50_f100_a50", "○ N=50, f=100 Hz, alpha=50", "o", false, 50, 100, 50, 7e-5,
                   {list_axis(eps, pick({0.7, 0.8, 0.9, 0.925}, {0.8}))}));
    v.push_back(md("t2_n100_f100_a10", "◇ N=100, f=100 Hz, alpha=10", "D", false, 100, 100, 10,
                   7e-5, {list_axis(eps, pick({0.2, 0.5, 0.8, 0.9, 0.97}, {0.9}))}));
    v.push_back(md("t2_n100_f100_a50", "+ N=100, f=100 Hz, alpha=50", "+", true, 100, 100, 50,
                   7e-5, {list_axis(eps, pick({0.2, 0.5, 0.8, 0.925}, {0.8}))}));
    Series s = md("t2_eps096_f40_a10", "□ eps=0.96, f=40 Hz, alpha=10", "s", false, 50, 40, 10,
                  7e-5, {count_axis(pickn({15, 30, 60, 120, 250}, {30, 120}))});
    s.bed.restitution = 0.96;
    v.push_back(s);
    s = md("t2_eps098_f100_a10", "⬡ eps=0.98, f=100 Hz, alpha=10, t_c=3e-5 s", "h", false, 50,
           100, 10, 3e-5, {count_axis(pickn({40, 80, 160}, {80}))});
    s.bed.restitution = 0.98;
    v.push_back(s);
    if (!quick) {
        s = md("t2_eps09_f100_a50", "■ eps=0.9, f=100 Hz, alpha=50", "s", true, 50, 100, 50, 7e-5,
               {count_axis({175, 250})});
        s.bed.restitution = 0.9;
        v.push_back(s);
        s = md("t2_mixed", "◆ (N, eps, alpha) = (100, .96, 100), (200, .98, 100), (400, .99, 50)",
               "D", true, 50, 100, 10, 7e-5,
               {count_axis({100, 200, 400}), list_axis(eps, {0.96, 0.98, 0.99}),
                list_axis("drive.acceleration", {100.0, 100.0, 50.0})},
               true);
        s.bed.drive = {{"frequency", 100.0}};
        v.push_back(s);
    }
    for (double alpha : {10.0, 50.0}) {
        Series e;
        e.id = fmt::format("ed_f100_a{}", alpha);
        e.label = fmt::format("× ED, alpha={}, eps=0.96, eps_w=0.98", alpha);
        e.marker = "x";
        e.bed.engine = EngineKind::ed;
        e.bed.restitution = 0.96;
        e.bed.wall_restitution = 0.98;
        e.bed.contact_time = 2.2e-6; // TC model as a collapse guard only (paper: t_c = 0)
        e.bed.drive = {{"frequency", 100.0}, {"acceleration", alpha}};
        e.vary = {count_axis(pickn({10, 25, 50, 100, 150, 205}, {25, 100}))};
        v.push_back(e);
    }
    return v;
}

PaperResult fig4(const PaperOptions& o, const std::function<void(std::size_t, std::size_t)>& pr) {
    PaperResult res;
    const Cycles cyc = o.quick ? Cycles{50, 300} : Cycles{200, 2000};
    const auto runs = run_series(fig4_series(o.quick), cyc, o, res, pr);
    auto pa = loglog_panel(R"((a) $h_{cm} - h_{cm0}$ vs $X$ (L = 13 $d_0$; Table II))",
                           R"($X = (N/n_b)(1 - \varepsilon)$)", R"($h_{cm} - h_{cm0}$ [m])", "outside");
    auto pb = loglog_panel(R"((b) scaled by $(A_0\omega)^{3/2}$: MD and ED)", R"($X$)",
                           R"($(h_{cm} - h_{cm0})/(A_0\omega)^{3/2}$ [s$^{3/2}$ m$^{-1/2}$])",
                           "lower left");
    Points fit, ed, all;
    std::vector<double> cx1, cx2, cy, ce; // collapse fit: A0 omega, X, delta_h
    for (const auto& sr : runs) {
        const Points p = collect(sr, &Observables::X, false);
        pa["series"].push_back(figure_series(sr.series.label, p.x, p.y, {}, sr.series.marker,
                                             sr.series.filled));
        const Points scaled = collect(sr, &Observables::X, false, 1.5);
        if (sr.series.bed.engine == EngineKind::ed) {
            ed.append(scaled);
            continue;
        }
        all.append(scaled);
        for (const auto& r : sr.records) {
            const auto& ob = obs(r);
            // The paper: for X > 2 the values no longer follow an algebraic law.
            if (!fit_worthy(r) || !(ob.X < 2.0)) continue;
            const double s15 = std::pow(ob.A0_omega, 1.5);
            fit.x.push_back(ob.X);
            fit.y.push_back(ob.delta_h / s15);
            fit.e.push_back(*ob.delta_h_error / s15);
            cx1.push_back(ob.A0_omega);
            cx2.push_back(ob.X);
            cy.push_back(ob.delta_h);
            ce.push_back(*ob.delta_h_error);
        }
    }
    pb["series"].push_back(figure_series("MD, all points", all.x, all.y, {}, ".", true));
    pb["series"].push_back(figure_series("MD, X < 2 (fitted)", fit.x, fit.y, fit.e, "o", false));
    pb["series"].push_back(figure_series("ED", ed.x, ed.y, ed.e, "x", true));
    if (fit.x.size() >= 3) {
        const auto f = fit_power_law(fit.x, fit.y, fit.e);
        res.results["md_fit_scaled_vs_X"] = fit_json(f);
        res.summary.push_back("Fig. 4(b) MD slope of (h_cm - h_cm0)/(A0 omega)^1.5 vs X: " +
                              cmp(f.exponent.value, f.exponent.error, -0.90, 0.01) +
                              fmt::format(", {} points", f.quality.n));
        const double x0 = *std::min_element(fit.x.begin(), fit.x.end());
        const double x1 = *std::max_element(fit.x.begin(), fit.x.end());
        pb["lines"].push_back(fitted_line(fmt::format("MD fit, slope {:.2f}", f.exponent.value),
                                          f, fit.x));
        pb["lines"].push_back(power_line(R"(Eq. 15: $0.02\,X^{-1}$)", 0.02, -1.0, x0, x1, "-"));
    }
    if (cy.size() >= 4) {
        const auto c = fit_collapse(cx1, cx2, cy, ce);
        res.results["md_collapse"] = {
            {"a", c.exponent_x1.value}, {"a_error", c.exponent_x1.error},
            {"b", c.exponent_x2.value}, {"b_error", c.exponent_x2.error},
            {"C", c.prefactor.value},   {"C_error", c.prefactor.error},
            {"C_unit", "m (m/s)^-a"},
            {"n", c.quality.n}};
        res.summary.push_back(fmt::format(
            "Fig. 4 MD collapse delta_h = C (A0 omega)^a X^b: a = {:.3f} +- {:.3f} (paper 1.5), "
            "b = {:.3f} +- {:.3f} (paper -0.90 / -1), C = {:.4f} +- {:.4f} m (m/s)^-a (paper 0.02 "
            "s^1.5 m^-0.5)",
            c.exponent_x1.value, c.exponent_x1.error, c.exponent_x2.value, c.exponent_x2.error,
            c.prefactor.value, c.prefactor.error));
    }
    if (ed.x.size() >= 3) {
        // Every ED point with a known error (the X < 2 cut is the MD fit's).
        Points ef;
        for (std::size_t k = 0; k < ed.x.size(); ++k)
            if (ed.e[k] > 0.0) {
                ef.x.push_back(ed.x[k]);
                ef.y.push_back(ed.y[k]);
                ef.e.push_back(ed.e[k]);
            }
        if (ef.x.size() >= 3) {
            const auto f = fit_power_law(ef.x, ef.y, ef.e);
            res.results["ed_fit_scaled_vs_X"] = fit_json(f);
            res.summary.push_back("Fig. 4(b) ED slope: " +
                                  cmp(f.exponent.value, f.exponent.error, -0.90, 0.01) +
                                  fmt::format(", {} points", f.quality.n));
        }
    }
    draw_figure({{"title", "Fig. 4"}, {"columns", 2}, {"panels", {pa, pb}}, {"width", 13.0},
                 {"height", 5.0}},
                (fs::path(o.out_dir) / "fig4").string());
    return res;
}

// ---------------------------------------------------------------- Figs. 3, 5: profiles

/// A short legend label for a run: the series' label, the varied parameter by its symbol
/// (A0 in d0), and alpha.
std::string point_label(const std::string& series_label, const RunRecord& r) {
    std::string label = series_label;
    auto add = [&label](const std::string& part) { label += (label.empty() ? "" : ", ") + part; };
    bool has_alpha = false;
    for (const auto& [k, v] : r.params.items()) {
        if (k == "drive.amplitude") add(fmt::format("$A_0$ = {:.3g} $d_0$", v.get<double>() / d0));
        else if (k == "contact.restitution") add(fmt::format(R"($\varepsilon$ = {})", v.dump()));
        else if (k == "particles.count") add(fmt::format("N = {}", v.dump()));
        else if (k == "drive.acceleration") {
            add(fmt::format(R"($\alpha$ = {})", v.dump()));
            has_alpha = true;
        } else
            add(fmt::format("{} = {}", k, v.dump()));
    }
    if (!has_alpha) add(fmt::format(R"($\alpha$ = {:.3g})", obs(r).alpha));
    return label;
}

PaperResult profile_figure(const std::string& name, const std::vector<Series>& list,
                           const std::string& title, const PaperOptions& o,
                           const std::function<void(std::size_t, std::size_t)>& pr) {
    PaperResult res;
    const Cycles cyc = o.quick ? Cycles{50, 300} : Cycles{200, 2000};
    const auto runs = run_series(list, cyc, o, res, pr);
    nlohmann::json p = {{"title", title},
                        {"xlabel", R"($h/h_{cm}$)"},
                        {"ylabel", R"($\rho/\rho_0$)"},
                        {"yscale", "log"},
                        {"series", nlohmann::json::array()},
                        {"lines", nlohmann::json::array()},
                        {"legend", "lower left"}};
    for (const auto& sr : runs)
        for (const auto& r : sr.records) {
            const ProfileTable t = parse_profile_csv(r.profile_csv);
            std::vector<double> x, y;
            for (std::size_t k = 0; k < t.size(); ++k)
                if (t.rho_over_rho0[k] > 0.0) {
                    x.push_back(t.h_over_hcm[k]);
                    y.push_back(t.rho_over_rho0[k]);
                }
            std::string label = sr.series.label;
            for (const auto& [k, v] : r.params.items()) label += fmt::format(", {}={}", k, v.dump());
            auto s = figure_series(point_label(sr.series.legend, r), x, y, {}, sr.series.marker,
                                   sr.series.filled);
            s["connect"] = true;
            s["size"] = 3;
            p["series"].push_back(s);
            res.results["runs"].push_back({{"label", label},
                                           {"h_cm_phase0", obs(r).h_cm_phase0},
                                           {"delta_h", obs(r).delta_h},
                                           {"X", obs(r).X},
                                           {"alpha", obs(r).alpha}});
        }
    std::vector<double> lx, ly;
    for (int k = 0; k <= 60; ++k) {
        lx.push_back(0.1 * k);
        ly.push_back(std::exp(-0.1 * k));
    }
    p["lines"].push_back({{"label", R"($\exp(-h/h_{cm})$)"}, {"x", lx}, {"y", ly}, {"style", "-"}});
    draw_figure({{"panels", {p}}, {"width", 6.5}, {"height", 4.8}},
                (fs::path(o.out_dir) / name).string());
    res.summary.push_back(fmt::format("{}: {} density profiles drawn", name, p["series"].size()));
    return res;
}

std::vector<Series> fig3_series() {
    std::vector<Series> v;
    Series s;
    s.id = "fig3_f40";
    s.label = "f=40 Hz";
    s.legend = "f = 40 Hz";
    s.marker = "s";
    s.bed.drive = {{"frequency", 40.0}};
    s.vary = {list_axis("drive.amplitude", {0.93e-3, 2.17e-3, 4.7e-3})};
    v.push_back(s);
    s.id = "fig3_f100";
    s.label = "f=100 Hz";
    s.legend = "f = 100 Hz";
    s.marker = "D";
    s.bed.drive = {{"frequency", 100.0}};
    s.vary = {list_axis("drive.amplitude", {0.5e-3, 1.24e-3})};
    v.push_back(s);
    return v;
}

std::vector<Series> fig5_series() {
    Series s;
    s.id = "fig5";
    s.label = "N=50, A0=1.55 d0, f=40 Hz";
    s.marker = "o";
    s.bed.drive = {{"frequency", 40.0}, {"amplitude", 1.55e-3}};
    s.vary = {list_axis("contact.restitution", {0.6, 0.8, 0.9, 0.95})};
    return {s};
}

// ---------------------------------------------------------------- Fig. 1: snapshots

PaperResult fig1(const PaperOptions& o, const std::function<void(std::size_t, std::size_t)>& pr) {
    PaperResult res;
    const Cycles cyc = o.quick ? Cycles{50, 200} : Cycles{200, 2000};
    const std::vector<double> alphas = {0.0, 1.0, 2.0, 5.0, 10.0};
    const std::vector<double> paper_sigma = {std::nan(""), 37.0, 52.0, 74.0, 120.0};
    Series s;
    s.id = "fig1";
    s.label = "N=50, L=13 d0, eps=0.92, t_c=7e-5 s, f=40 Hz";
    s.bed.drive = {{"frequency", 40.0}};
    s.vary = {list_axis("drive.acceleration", alphas)};
    const auto runs = run_series({s}, cyc, o, res, pr);

    // Snapshots at the end of each run (phase zero; the run directory's final.csv) and the
    // phase-zero profiles. All snapshot panels share one height scale.
    struct Panel {
        double alpha;
        ParticleState<2> state;
        const RunRecord* record;
    };
    std::vector<Panel> panels;
    double top = 0.0;
    for (const auto& r : runs.front().records) {
        const auto alpha = r.params.at("drive.acceleration").get<double>();
        const auto final_csv = fs::path(run_directory_path(o.out_dir, r.run_id)) / "final.csv";
        if (!fs::exists(final_csv)) {
            res.failures.push_back(fmt::format("alpha = {}: {} is missing (a run stored by an "
                                               "earlier version); its snapshot is left out",
                                               alpha, final_csv.string()));
            continue;
        }
        Panel p{alpha, state_of<2>(read_state_csv(final_csv.string(), 2, "final.csv")), &r};
        for (std::size_t i = 0; i < p.state.size(); ++i)
            top = std::max(top, p.state.position[i].z() + 0.5 * p.state.diameter[i]);
        panels.push_back(std::move(p));
    }
    nlohmann::json figure_panels = nlohmann::json::array();
    nlohmann::json prof = {{"xlabel", "h [m]"},
                           {"ylabel", R"($\rho$ [1/m])"},
                           {"series", nlohmann::json::array()},
                           {"legend", "upper right"}};
    const char letters[] = "abcdefghij";
    std::size_t letter = 0;
    for (const auto& p : panels) {
        const auto& ob = obs(*p.record);
        std::vector<double> x, z, rad;
        for (std::size_t i = 0; i < p.state.size(); ++i) {
            x.push_back(p.state.position[i][0]);
            z.push_back(p.state.position[i].z());
            rad.push_back(0.5 * p.state.diameter[i]);
        }
        figure_panels.push_back({{"title", fmt::format(R"(({}) $\alpha$ = {})", letters[letter++], p.alpha)},
                                 {"discs",
                                  {{"x", x}, {"z", z}, {"r", rad}, {"width", 13 * d0},
                                   {"height", top}}}});
        const ProfileTable t = parse_profile_csv(p.record->profile_csv);
        std::vector<double> h, rho;
        for (std::size_t k = 0; k < t.size(); ++k)
            if (t.rho[k] > 0.0) {
                h.push_back(t.h[k]);
                rho.push_back(t.rho[k]);
            }
        // alpha = 0 and 1 give the same profile (the bed does not leave the plate): the first
        // is drawn as larger rings so that both remain visible.
        auto series = p.alpha == 0.0
                          ? figure_series(R"($\alpha$ = 0)", h, rho, {}, "o", false)
                          : figure_series(fmt::format(R"($\alpha$ = {})", p.alpha), h, rho, {}, ".", true);
        if (p.alpha == 0.0) series["size"] = 8;
        series["connect"] = true;
        prof["series"].push_back(series);
        const auto k = static_cast<std::size_t>(
            std::find(alphas.begin(), alphas.end(), p.alpha) - alphas.begin());
        const double paper = k < paper_sigma.size() ? paper_sigma[k] : std::nan("");
        const nlohmann::json obs_json = ob;
        res.results["runs"].push_back(
            {{"alpha", p.alpha},
             {"delta_h", ob.delta_h},
             {"sigma", obs_json["sigma"]},
             {"sigma_paper_estimate", obs_json["sigma_paper_estimate"]},
             {"paper_sigma", std::isnan(paper) ? nlohmann::json(nullptr) : nlohmann::json(paper)}});
        res.summary.push_back(fmt::format(
            "Fig. 1 alpha = {:>4}: h_cm - h_cm0 = {:.3e} m, sigma (paper's estimate) = {}{}, "
            "sigma measured = {}",
            p.alpha, ob.delta_h,
            ob.sigma_paper_estimate ? fmt::format("{:.0f}", *ob.sigma_paper_estimate) : "n/a",
            std::isnan(paper) ? std::string() : fmt::format(" (paper {:.0f})", paper),
            ob.sigma ? fmt::format("{:.1f}", *ob.sigma) : "n/a"));
    }
    prof["title"] = fmt::format("({}) number density at phase zero", letters[letter]);
    figure_panels.push_back(prof);
    // One row: the snapshots (narrow, one height scale) and the profiles beside them.
    std::vector<double> ratios(figure_panels.size(), 1.0);
    ratios.back() = 4.0;
    draw_figure({{"title", R"(Fig. 1: N = 50, L = 13 $d_0$, $\varepsilon$ = 0.92, $t_c$ = 7e-5 s, )"
                           R"(f = 40 Hz, at phase zero)"},
                 {"columns", figure_panels.size()},
                 {"width_ratios", ratios},
                 {"panels", figure_panels},
                 {"width", 12.0},
                 {"height", 4.8}},
                (fs::path(o.out_dir) / "fig1").string());
    return res;
}

} // namespace

const std::vector<std::string>& paper_figure_names() {
    static const std::vector<std::string> names = {"fig1", "fig2", "fig3", "fig4", "fig5"};
    return names;
}

PaperResult run_paper_figure(const std::string& figure, const PaperOptions& o,
                             const std::function<void(std::size_t, std::size_t)>& progress) {
    prepare_sweep_directory(o.out_dir); // bad input (exit 2) names --out
    PaperResult res;
    if (figure == "fig1") res = fig1(o, progress);
    else if (figure == "fig2") res = fig2(o, progress);
    else if (figure == "fig3")
        res = profile_figure("fig3", fig3_series(),
                             R"(Fig. 3: $\rho/\rho_0$ vs $h/h_{cm}$, N = 50, $\varepsilon$ = 0.92, )"
                             R"($\alpha$ = 6-50)", o,
                             progress);
    else if (figure == "fig4") res = fig4(o, progress);
    else if (figure == "fig5")
        res = profile_figure("fig5", fig5_series(),
                             R"(Fig. 5: $\rho/\rho_0$ vs $h/h_{cm}$, N = 50, $A_0$ = 1.55 $d_0$, f = 40 Hz )"
                             R"(($\alpha$ = 10))", o,
                             progress);
    else
        throw InputError(
            fmt::format("paper {}: must be one of fig1, fig2, fig3, fig4, fig5", figure));
    res.results["figure"] = figure;
    res.results["quick"] = o.quick;
    res.results["failures"] = res.failures;
    res.results["summary"] = res.summary;
    write_file_atomic((fs::path(o.out_dir) / (figure + "-results.json")).string(),
                      res.results.dump(2) + "\n");
    return res;
}

} // namespace vibrobed

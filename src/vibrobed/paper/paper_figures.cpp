#include "vibrobed/paper/paper_figures.hpp"

#include "vibrobed/analysis/fit.hpp"
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/sweep_runner.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/paper/figure_plot.hpp"
#include "vibrobed/runner/run.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace vibrobed {
namespace {

namespace fs = std::filesystem;
constexpr double d0 = 1e-3; // the paper's bead diameter [m]

/// One series of runs: a base scenario (as TOML) and the sweep axes over it.
struct Series {
    std::string id;     ///< file-safe name
    std::string label;  ///< legend text (the paper's symbol and parameters)
    std::string marker; ///< matplotlib marker
    bool filled = true;
    std::string engine = "md";
    int count = 50;
    double width_over_d = 13.0;
    bool periodic = false;
    double restitution = 0.92;
    double wall_restitution = 0.0; ///< 0: the default (1 + eps)/2
    double contact_time = 7e-5;
    double polydispersity = 0.0;
    std::string drive;             ///< fixed [drive] lines, e.g. "frequency = 40.0"
    std::string vary;              ///< [vary] lines
    bool zip = false;
};

struct Cycles {
    int transient;
    int measure;
};

std::string fmt_num(double v) { return fmt::format("{}", v); }

std::string base_toml(const Series& s, Cycles cyc) {
    std::string t;
    t += fmt::format("# Base scenario of series '{}': {}\nengine = \"{}\"\nseed = 1\n\n", s.id,
                     s.label, s.engine);
    t += fmt::format("[particles]\ncount = {}\ndiameter = {}\npolydispersity = {}\n\n", s.count,
                     fmt_num(d0), fmt_num(s.polydispersity));
    t += fmt::format("[box]\nwidth = {}\nsides = \"{}\"\n\n", fmt_num(s.width_over_d * d0),
                     s.periodic ? "periodic" : "walls");
    if (!s.drive.empty()) {
        // A varied drive key also gets a value here (overridden by every point), so that
        // the base scenario is complete on its own.
        std::string drive = s.drive;
        for (const auto& [key, placeholder] :
             {std::pair<std::string, std::string>{"amplitude", "1e-3"}, {"frequency", "50.0"},
              {"acceleration", "10.0"}})
            if (s.vary.find("\"drive." + key + "\"") != std::string::npos &&
                drive.find(key + " =") == std::string::npos)
                drive += "\n" + key + " = " + placeholder;
        t += "[drive]\n" + drive + "\n\n";
    }
    t += fmt::format("[contact]\nrestitution = {}\ncontact_time = {}\n", fmt_num(s.restitution),
                     fmt_num(s.contact_time));
    if (s.wall_restitution > 0.0)
        t += fmt::format("wall_restitution = {}\n", fmt_num(s.wall_restitution));
    t += fmt::format("\n[run]\ntransient_cycles = {}\nmeasure_cycles = {}\nsamples_per_cycle = 8\n",
                     cyc.transient, cyc.measure);
    return t;
}

std::string sweep_toml(const Series& s) {
    return fmt::format("# Series '{}': {}\nbase = \"../scenarios/{}.toml\"\ncombine = \"{}\"\n\n"
                       "[vary]\n{}\n",
                       s.id, s.label, s.id, s.zip ? "zip" : "product", s.vary);
}

struct SeriesRuns {
    Series series;
    std::vector<RunRecord> records;
};

/// Writes the scenario and sweep files of every series, plans them, runs what is missing
/// into OUT/sweep.sqlite and returns each series' stored records.
std::vector<SeriesRuns> run_series(const std::vector<Series>& list, Cycles cyc,
                                   const PaperOptions& o, PaperResult& result,
                                   const std::function<void(std::size_t, std::size_t)>& progress) {
    fs::create_directories(fs::path(o.out_dir) / "scenarios");
    fs::create_directories(fs::path(o.out_dir) / "sweeps");
    std::vector<std::vector<std::string>> ids(list.size());
    std::vector<PlannedRun> plan;
    std::map<std::string, bool> seen;
    for (std::size_t k = 0; k < list.size(); ++k) {
        const auto& s = list[k];
        const auto scen = fs::path(o.out_dir) / "scenarios" / (s.id + ".toml");
        const auto sweep = fs::path(o.out_dir) / "sweeps" / (s.id + ".toml");
        write_file_atomic(scen.string(), base_toml(s, cyc));
        write_file_atomic(sweep.string(), sweep_toml(s));
        for (auto& p : plan_sweep(load_sweep_file(sweep.string()))) {
            ids[k].push_back(p.run_id);
            if (!seen[p.run_id]) {
                seen[p.run_id] = true;
                plan.push_back(std::move(p));
            }
        }
    }
    SweepOptions so;
    so.out_dir = o.out_dir;
    so.jobs = o.jobs;
    const std::size_t total = plan.size();
    const auto report = run_sweep(plan, so, [&](const SweepProgress& p) {
        if (progress) progress(total - p.to_run + p.finished + p.failed, total);
    });
    result.failures = report.failures;
    for (const auto& kind : report.failure_kinds)
        result.unexpected_failures += kind != "simulation";
    ResultsStore store(store_path_for(o.out_dir), ResultsStore::Mode::read_only);
    std::vector<SeriesRuns> out;
    for (std::size_t k = 0; k < list.size(); ++k) {
        SeriesRuns sr{list[k], {}};
        for (const auto& id : ids[k])
            if (auto r = store.get(id)) sr.records.push_back(std::move(*r));
        out.push_back(std::move(sr));
    }
    return out;
}

const Observables& obs(const RunRecord& r) { return r.summary.observables; }
double or_nan(const std::optional<double>& v) { return v.value_or(std::nan("")); }

/// The paper's selection for fits: fluidised (alpha > 1, delta_h > 0), binary collisions
/// (sigma > 2), and a penetration small enough for the linear model: x_max < 0.1 d0 (a
/// fifth of the radius; the paper dropped "the values where x_max was found to be too
/// large", i.e. comparable to the radius).
bool fit_worthy(const RunRecord& r) {
    const auto& o = obs(r);
    return o.alpha > 1.0 && o.delta_h > 0.0 &&
           (r.engine == "ed" || (or_nan(o.sigma) > 2.0 && o.max_overlap_over_d < 0.1));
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

// ---------------------------------------------------------------- Fig. 2 (Table I)

std::vector<Series> fig2_series(bool quick) {
    auto n = [&](int full, int q) { return quick ? q : full; };
    auto logv = [](const char* key, double a, double b, int c) {
        return c == 1 ? fmt::format("\"{}\" = [{}]", key, fmt_num(std::sqrt(a * b)))
                      : fmt::format("\"{}\" = {{ log = [{}, {}], count = {} }}", key, fmt_num(a),
                                    fmt_num(b), c);
    };
    auto linv = [](const char* key, double a, double b, int c) {
        return c == 1 ? fmt::format("\"{}\" = [{}]", key, fmt_num(0.5 * (a + b)))
                      : fmt::format("\"{}\" = {{ range = [{}, {}], count = {} }}", key, fmt_num(a),
                                    fmt_num(b), c);
    };
    /// One row of Table I: walls (L = 13 d0) or periodic (L = 14 d0), N = 50, eps = 0.92.
    auto row = [](std::string id, std::string label, std::string marker, bool filled,
                  bool periodic, double tc, std::string drive, std::string vary) {
        Series s;
        s.id = std::move(id);
        s.label = std::move(label);
        s.marker = std::move(marker);
        s.filled = filled;
        s.periodic = periodic;
        s.width_over_d = periodic ? 14.0 : 13.0;
        s.contact_time = tc;
        s.drive = std::move(drive);
        s.vary = std::move(vary);
        return s;
    };
    const char* A = "drive.amplitude";
    const char* F = "drive.frequency";
    std::vector<Series> v = {
        row("t1_f40_tc7e-4", "◁ f=40 Hz, t_c=7e-4 s", "<", false, false, 7e-4,
            "frequency = 40.0", logv(A, 0.08e-3, 5.9e-3, n(7, 4))),
        row("t1_f40_tc7e-4_w005", "● as ◁, w = 0.05", "o", true, false, 7e-4,
            "frequency = 40.0", logv(A, 0.08e-3, 5.9e-3, n(7, 3))),
        row("t1_f40_tc7e-5", "▲ f=40 Hz, t_c=7e-5 s", "^", true, false, 7e-5,
            "frequency = 40.0", logv(A, 3.1e-3, 7.0e-3, n(4, 3))),
        row("t1_f100_tc7e-4", "◇ f=100 Hz, t_c=7e-4 s", "D", false, false, 7e-4,
            "frequency = 100.0", logv(A, 0.01e-3, 0.32e-3, n(5, 3))),
        row("t1_f100_tc7e-5", "◇ f=100 Hz, t_c=7e-5 s", "D", false, false, 7e-5,
            "frequency = 100.0", logv(A, 1.25e-3, 4.34e-3, n(4, 3))),
        row("t1_A063_tc2.2e-4", "○ A0=0.63 d0, f=20-57 Hz", "o", false, false, 2.2e-4,
            "amplitude = 0.63e-3", linv(F, 20.0, 57.0, n(4, 3))),
        row("t1_A055_tc7e-5", "○ A0=0.55 d0, f=60-90 Hz", "o", false, false, 7e-5,
            "amplitude = 0.55e-3", linv(F, 60.0, 90.0, n(3, 2))),
        row("t1_A050_tc2.2e-5", "○ A0=0.50 d0, f=100-141 Hz", "o", false, false, 2.2e-5,
            "amplitude = 0.50e-3", linv(F, 100.0, 141.0, n(3, 2))),
        row("t1_p_A055_tc7e-5", "■ periodic L=14 d0, A0=0.55 d0, f=60-90 Hz", "s", true, true,
            7e-5, "amplitude = 0.55e-3", linv(F, 60.0, 90.0, n(3, 2))),
        row("t1_p_A050_tc2.2e-5", "■ periodic, A0=0.50 d0, f=100-141 Hz", "s", true, true,
            2.2e-5, "amplitude = 0.50e-3", linv(F, 100.0, 141.0, n(3, 2))),
        row("t1_p_A016_tc2.2e-4", "□ periodic, A0=0.16 d0, f=40-98 Hz", "s", false, true, 2.2e-4,
            "amplitude = 0.16e-3", linv(F, 40.0, 98.0, n(4, 3))),
        row("t1_p_f400_tc2.2e-4", "+ periodic, f=400 Hz, A0=5e-6..1e-4 d0", "+", false, true,
            2.2e-4, "frequency = 400.0", logv(A, 5e-9, 1e-7, n(3, 2))),
    };
    v[1].polydispersity = 0.05;
    Series ed = row("ed_f100", "× ED, f=100 Hz, eps_w=0.96", "x", true, false,
                    2.2e-6, // TC model as a collapse guard only: the paper's ED has t_c = 0
                    "frequency = 100.0", logv("drive.acceleration", 2.0, 400.0, n(9, 5)));
    ed.engine = "ed";
    ed.wall_restitution = 0.96;
    v.push_back(ed);
    return v;
}

void collect_xy(const SeriesRuns& sr, double Observables::*xkey, std::vector<double>& x,
                std::vector<double>& y, std::vector<double>& e, bool fit_only,
                double y_scale_exp = 0.0) {
    for (const auto& r : sr.records) {
        if (fit_only && !fit_worthy(r)) continue;
        const double dh = obs(r).delta_h;
        if (!(dh > 0.0)) continue;
        const double scale = y_scale_exp != 0.0 ? std::pow(obs(r).A0_omega, y_scale_exp) : 1.0;
        x.push_back(obs(r).*xkey);
        y.push_back(dh / scale);
        e.push_back(std::max(or_nan(obs(r).delta_h_error), 1e-12) / scale);
    }
}

/// An empty log-log panel.
nlohmann::json loglog_panel(const std::string& title, const std::string& xlabel,
                            const std::string& ylabel) {
    return {{"title", title},   {"xlabel", xlabel},
            {"ylabel", ylabel}, {"xscale", "log"},
            {"yscale", "log"},  {"series", nlohmann::json::array()},
            {"lines", nlohmann::json::array()}, {"legend", "upper left"}};
}

PaperResult fig2(const PaperOptions& o, const std::function<void(std::size_t, std::size_t)>& pr) {
    PaperResult res;
    const Cycles cyc = o.quick ? Cycles{50, 300} : Cycles{200, 2000};
    const auto runs = run_series(fig2_series(o.quick), cyc, o, res, pr);
    auto pa = loglog_panel("(a) h_cm - h_cm0 vs alpha (N=50, eps=0.92; Table I)",
                           "alpha = A0 omega^2 / g", "h_cm - h_cm0 [m]");
    auto pb = loglog_panel("(b) vs A0 omega: MD (Table I) and ED", "A0 omega [m/s]",
                           "h_cm - h_cm0 [m]");
    std::vector<double> fx, fy, fe, ex, ey, ee, allx, ally, alle;
    for (const auto& sr : runs) {
        std::vector<double> x, y, e;
        collect_xy(sr, &Observables::alpha, x, y, e, false);
        pa["series"].push_back(figure_series(sr.series.label, x, y, {}, sr.series.marker,
                                             sr.series.filled));
        if (sr.series.engine == "ed") collect_xy(sr, &Observables::A0_omega, ex, ey, ee, true);
        else {
            collect_xy(sr, &Observables::A0_omega, fx, fy, fe, true);
            collect_xy(sr, &Observables::A0_omega, allx, ally, alle, false);
        }
    }
    pb["series"].push_back(figure_series("MD, all points", allx, ally, {}, ".", true));
    pb["series"].push_back(figure_series("MD, used in the fit", fx, fy, fe, "o", false));
    pb["series"].push_back(figure_series("ED", ex, ey, ee, "x", true));
    if (fx.size() >= 3) {
        const auto f = fit_power_law(fx, fy, fe);
        res.results["md_fit_vs_A0_omega"] = fit_json(f);
        res.summary.push_back("Fig. 2(b) MD slope of h_cm - h_cm0 vs A0 omega: " +
                              cmp(f.exponent.value, f.exponent.error, 1.495, 0.009) +
                              fmt::format(", {} points", f.quality.n));
        pb["lines"].push_back(power_line(fmt::format("MD fit, slope {:.3f}", f.exponent.value),
                                         f.prefactor.value, f.exponent.value,
                                         *std::min_element(fx.begin(), fx.end()),
                                         *std::max_element(fx.begin(), fx.end())));
    }
    if (ex.size() >= 3) {
        const auto f = fit_power_law(ex, ey, ee);
        res.results["ed_fit_vs_A0_omega"] = fit_json(f);
        res.summary.push_back("Fig. 2(b) ED slope: " +
                              cmp(f.exponent.value, f.exponent.error, 1.495, 0.009) +
                              fmt::format(", {} points", f.quality.n));
    }
    draw_figure({{"title", "Fig. 2"}, {"columns", 2}, {"panels", {pa, pb}}},
                (fs::path(o.out_dir) / "fig2").string());
    return res;
}

// ---------------------------------------------------------------- Fig. 4 (Table II)

std::vector<Series> fig4_series(bool quick) {
    auto pick = [&](const std::string& full, const std::string& q) { return quick ? q : full; };
    std::vector<Series> v;
    Series s;
    auto md = [&](std::string id, std::string label, std::string marker, bool filled, int n,
                  double f, double alpha, double tc, std::string vary, bool zip = false) {
        Series x;
        x.id = std::move(id);
        x.label = std::move(label);
        x.marker = std::move(marker);
        x.filled = filled;
        x.count = n;
        x.contact_time = tc;
        x.drive = fmt::format("frequency = {}\nacceleration = {}", fmt_num(f), fmt_num(alpha));
        x.vary = std::move(vary);
        x.zip = zip;
        return x;
    };
    v.push_back(md("t2_n50_f40_a10", "▽ N=50, f=40 Hz, alpha=10", "v", false, 50, 40, 10, 7e-5,
                   pick("\"contact.restitution\" = [0.5, 0.7, 0.8, 0.9, 0.95, 0.9825]",
                        "\"contact.restitution\" = [0.6, 0.9, 0.95]")));
    v.push_back(md("t2_n50_f100_a10", "▴ N=50, f=100 Hz, alpha=10", "^", true, 50, 100, 10, 7e-5,
                   pick("\"contact.restitution\" = [0.94, 0.96, 0.98, 0.99]",
                        "\"contact.restitution\" = [0.96]")));
    v.push_back(md("t2_n50_f100_a50", "○ N=50, f=100 Hz, alpha=50", "o", false, 50, 100, 50, 7e-5,
                   pick("\"contact.restitution\" = [0.7, 0.8, 0.9, 0.925]",
                        "\"contact.restitution\" = [0.8]")));
    v.push_back(md("t2_n100_f100_a10", "◇ N=100, f=100 Hz, alpha=10", "D", false, 100, 100, 10,
                   7e-5,
                   pick("\"contact.restitution\" = [0.2, 0.5, 0.8, 0.9, 0.97]",
                        "\"contact.restitution\" = [0.9]")));
    v.push_back(md("t2_n100_f100_a50", "+ N=100, f=100 Hz, alpha=50", "+", true, 100, 100, 50,
                   7e-5,
                   pick("\"contact.restitution\" = [0.2, 0.5, 0.8, 0.925]",
                        "\"contact.restitution\" = [0.8]")));
    s = md("t2_eps096_f40_a10", "□ eps=0.96, f=40 Hz, alpha=10", "s", false, 50, 40, 10, 7e-5,
           pick("\"particles.count\" = [15, 30, 60, 120, 250]", "\"particles.count\" = [30, 120]"));
    s.restitution = 0.96;
    v.push_back(s);
    s = md("t2_eps098_f100_a10", "⬡ eps=0.98, f=100 Hz, alpha=10, t_c=3e-5 s", "h", false, 50, 100,
           10, 3e-5,
           pick("\"particles.count\" = [40, 80, 160]", "\"particles.count\" = [80]"));
    s.restitution = 0.98;
    v.push_back(s);
    if (!quick) {
        s = md("t2_eps09_f100_a50", "■ eps=0.9, f=100 Hz, alpha=50", "s", true, 50, 100, 50, 7e-5,
               "\"particles.count\" = [175, 250]");
        s.restitution = 0.9;
        v.push_back(s);
        s = md("t2_mixed", "◆ (N, eps, alpha) = (100, .96, 100), (200, .98, 100), (400, .99, 50)",
               "D", true, 50, 100, 10, 7e-5,
               "\"particles.count\" = [100, 200, 400]\n\"contact.restitution\" = [0.96, 0.98, "
               "0.99]\n\"drive.acceleration\" = [100.0, 100.0, 50.0]",
               true);
        s.drive = "frequency = 100.0";
        v.push_back(s);
    }
    for (double alpha : {10.0, 50.0}) {
        Series e;
        e.id = fmt::format("ed_f100_a{}", alpha);
        e.label = fmt::format("× ED, alpha={}, eps=0.96, eps_w=0.98", alpha);
        e.marker = "x";
        e.engine = "ed";
        e.restitution = 0.96;
        e.wall_restitution = 0.98;
        e.contact_time = 2.2e-6; // TC model as a collapse guard only (paper: t_c = 0)
        e.drive = fmt::format("frequency = 100.0\nacceleration = {}", fmt_num(alpha));
        e.vary = pick("\"particles.count\" = [10, 25, 50, 100, 150, 205]",
                      "\"particles.count\" = [25, 100]");
        v.push_back(e);
    }
    return v;
}

PaperResult fig4(const PaperOptions& o, const std::function<void(std::size_t, std::size_t)>& pr) {
    PaperResult res;
    const Cycles cyc = o.quick ? Cycles{50, 300} : Cycles{200, 2000};
    const auto runs = run_series(fig4_series(o.quick), cyc, o, res, pr);
    auto pa = loglog_panel("(a) h_cm - h_cm0 vs X (L = 13 d0; Table II)",
                           "X = (N/n_b)(1 - eps)", "h_cm - h_cm0 [m]");
    auto pb = loglog_panel("(b) scaled by (A0 omega)^(3/2): MD and ED", "X",
                           "(h_cm - h_cm0)/(A0 omega)^1.5 [s^1.5 m^-0.5]");
    std::vector<double> fx, fy, fe, ex, ey, ee, allx, ally;
    std::vector<double> cx1, cx2, cy, ce; // collapse fit: A0 omega, X, delta_h
    for (const auto& sr : runs) {
        std::vector<double> x, y, e;
        collect_xy(sr, &Observables::X, x, y, e, false);
        pa["series"].push_back(figure_series(sr.series.label, x, y, {}, sr.series.marker,
                                             sr.series.filled));
        std::vector<double> sx, sy, se;
        collect_xy(sr, &Observables::X, sx, sy, se, false, 1.5);
        if (sr.series.engine == "ed") {
            ex.insert(ex.end(), sx.begin(), sx.end());
            ey.insert(ey.end(), sy.begin(), sy.end());
            ee.insert(ee.end(), se.begin(), se.end());
            continue;
        }
        allx.insert(allx.end(), sx.begin(), sx.end());
        ally.insert(ally.end(), sy.begin(), sy.end());
        for (const auto& r : sr.records) {
            // The paper: for X > 2 the values no longer follow an algebraic law.
            if (!fit_worthy(r) || !(obs(r).X < 2.0)) continue;
            const double s15 = std::pow(obs(r).A0_omega, 1.5);
            fx.push_back(obs(r).X);
            fy.push_back(obs(r).delta_h / s15);
            fe.push_back(std::max(or_nan(obs(r).delta_h_error), 1e-12) / s15);
            cx1.push_back(obs(r).A0_omega);
            cx2.push_back(obs(r).X);
            cy.push_back(obs(r).delta_h);
            ce.push_back(std::max(or_nan(obs(r).delta_h_error), 1e-12));
        }
    }
    pb["series"].push_back(figure_series("MD, all points", allx, ally, {}, ".", true));
    pb["series"].push_back(figure_series("MD, X < 2 (fitted)", fx, fy, fe, "o", false));
    pb["series"].push_back(figure_series("ED", ex, ey, ee, "x", true));
    if (fx.size() >= 3) {
        const auto f = fit_power_law(fx, fy, fe);
        res.results["md_fit_scaled_vs_X"] = fit_json(f);
        res.summary.push_back("Fig. 4(b) MD slope of (h_cm - h_cm0)/(A0 omega)^1.5 vs X: " +
                              cmp(f.exponent.value, f.exponent.error, -0.90, 0.01) +
                              fmt::format(", {} points", f.quality.n));
        const double x0 = *std::min_element(fx.begin(), fx.end());
        const double x1 = *std::max_element(fx.begin(), fx.end());
        pb["lines"].push_back(power_line(fmt::format("MD fit, slope {:.2f}", f.exponent.value),
                                         f.prefactor.value, f.exponent.value, x0, x1, "--"));
        pb["lines"].push_back(power_line("Eq. 15: 0.02 X^-1", 0.02, -1.0, x0, x1, "-"));
    }
    if (cy.size() >= 4) {
        const auto c = fit_collapse(cx1, cx2, cy, ce);
        res.results["md_collapse"] = {
            {"a", c.exponent_x1.value}, {"a_error", c.exponent_x1.error},
            {"b", c.exponent_x2.value}, {"b_error", c.exponent_x2.error},
            {"C", c.prefactor.value},   {"C_error", c.prefactor.error},
            {"n", c.quality.n}};
        res.summary.push_back(fmt::format(
            "Fig. 4 MD collapse delta_h = C (A0 omega)^a X^b: a = {:.3f} +- {:.3f} (paper 1.5), "
            "b = {:.3f} +- {:.3f} (paper -0.90 / -1), C = {:.4f} +- {:.4f} (paper 0.02)",
            c.exponent_x1.value, c.exponent_x1.error, c.exponent_x2.value, c.exponent_x2.error,
            c.prefactor.value, c.prefactor.error));
    }
    if (ex.size() >= 3) {
        const auto f = fit_power_law(ex, ey, ee);
        res.results["ed_fit_scaled_vs_X"] = fit_json(f);
        res.summary.push_back("Fig. 4(b) ED slope: " +
                              cmp(f.exponent.value, f.exponent.error, -0.90, 0.01) +
                              fmt::format(", {} points", f.quality.n));
    }
    draw_figure({{"title", "Fig. 4"}, {"columns", 2}, {"panels", {pa, pb}}},
                (fs::path(o.out_dir) / "fig4").string());
    return res;
}

// ---------------------------------------------------------------- Figs. 3, 5: profiles

/// (h/h_cm, rho/rho0) of a stored profile.csv, bins with rho > 0.
void profile_points(const std::string& csv, std::vector<double>& x, std::vector<double>& y) {
    std::istringstream in(csv);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || line[0] == 'h') continue;
        double h = 0, rho = 0, hx = 0, ry = 0;
        if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &h, &rho, &hx, &ry) == 4 && ry > 0.0) {
            x.push_back(hx);
            y.push_back(ry);
        }
    }
}

PaperResult profile_figure(const std::string& name, const std::vector<Series>& list,
                           const std::string& title, const PaperOptions& o,
                           const std::function<void(std::size_t, std::size_t)>& pr) {
    PaperResult res;
    const Cycles cyc = o.quick ? Cycles{50, 300} : Cycles{200, 2000};
    const auto runs = run_series(list, cyc, o, res, pr);
    nlohmann::json p = {{"title", title},
                        {"xlabel", "h / h_cm"},
                        {"ylabel", "rho / rho0"},
                        {"yscale", "log"},
                        {"series", nlohmann::json::array()},
                        {"lines", nlohmann::json::array()}};
    for (const auto& sr : runs)
        for (const auto& r : sr.records) {
            std::vector<double> x, y;
            profile_points(r.profile_csv, x, y);
            std::string label = sr.series.label;
            for (const auto& [k, v] : r.params.items()) label += fmt::format(", {}={}", k, v.dump());
            auto s = figure_series(label, x, y, {}, sr.series.marker, sr.series.filled);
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
    p["lines"].push_back({{"label", "exp(-h/h_cm)"}, {"x", lx}, {"y", ly}, {"style", "-"}});
    draw_figure({{"panels", {p}}, {"width", 6.0}, {"height", 4.5}},
                (fs::path(o.out_dir) / name).string());
    res.summary.push_back(fmt::format("{}: {} density profiles drawn", name, p["series"].size()));
    return res;
}

std::vector<Series> fig3_series() {
    std::vector<Series> v;
    Series s;
    s.id = "fig3_f40";
    s.label = "f=40 Hz";
    s.marker = "s";
    s.drive = "frequency = 40.0";
    s.vary = "\"drive.amplitude\" = [0.93e-3, 2.17e-3, 4.7e-3]";
    v.push_back(s);
    s.id = "fig3_f100";
    s.label = "f=100 Hz";
    s.marker = "D";
    s.drive = "frequency = 100.0";
    s.vary = "\"drive.amplitude\" = [0.5e-3, 1.24e-3]";
    v.push_back(s);
    return v;
}

std::vector<Series> fig5_series() {
    Series s;
    s.id = "fig5";
    s.label = "N=50, A0=1.55 d0, f=40 Hz";
    s.marker = "o";
    s.drive = "frequency = 40.0\namplitude = 1.55e-3";
    s.vary = "\"contact.restitution\" = [0.6, 0.8, 0.9, 0.95]";
    return {s};
}

// ---------------------------------------------------------------- Fig. 1: snapshots

PaperResult fig1(const PaperOptions& o, const std::function<void(std::size_t, std::size_t)>& pr) {
    PaperResult res;
    const Cycles cyc = o.quick ? Cycles{50, 200} : Cycles{200, 2000};
    const std::vector<double> alphas = {0.0, 1.0, 2.0, 5.0, 10.0};
    const std::vector<double> paper_sigma = {std::nan(""), 37.0, 52.0, 74.0, 120.0};
    fs::create_directories(fs::path(o.out_dir) / "scenarios");
    struct Out {
        Snapshot<2> last;
        Observables obs;
        std::string profile;
        std::string error;
        bool unexpected = false;
    };
    std::vector<Out> outs(alphas.size());
    std::vector<RunConfig> configs;
    for (double a : alphas) {
        Series s;
        s.id = fmt::format("fig1_alpha{}", a);
        s.label = fmt::format("alpha = {}", a);
        s.drive = a > 0.0 ? fmt::format("frequency = 40.0\nacceleration = {}", fmt_num(a))
                          : "frequency = 40.0\namplitude = 0.0";
        std::string text = base_toml(s, cyc) + fmt::format("\n[output]\nsnapshot_interval = {}\n",
                                                            cyc.measure);
        const auto path = fs::path(o.out_dir) / "scenarios" / (s.id + ".toml");
        write_file_atomic(path.string(), text);
        configs.push_back(load_scenario_file(path.string()));
    }
    std::mutex mu;
    std::size_t next = 0, done = 0;
    auto worker = [&] {
        while (true) {
            std::size_t k;
            {
                std::lock_guard lock(mu);
                if (next >= configs.size()) return;
                k = next++;
            }
            try {
                RunCallbacks cb;
                cb.frame = [&outs, k](const Snapshot<2>& s, std::size_t) { outs[k].last = s; };
                const auto r = run_scenario(configs[k], cb);
                outs[k].obs = r.observables;
                outs[k].profile = profile_csv(r.measurement, resolved_json(configs[k]));
            } catch (const SimulationError& e) {
                outs[k].error = e.what();
            } catch (const std::exception& e) {
                outs[k].error = e.what();
                outs[k].unexpected = true;
            }
            std::lock_guard lock(mu);
            if (pr) pr(++done, configs.size());
        }
    };
    const std::size_t jobs = o.jobs ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    for (std::size_t j = 0; j < std::min(jobs, configs.size()); ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();

    nlohmann::json panels = nlohmann::json::array();
    nlohmann::json prof = {{"title", "(b) number density at phase zero"},
                           {"xlabel", "h [m]"},
                           {"ylabel", "rho [1/m]"},
                           {"series", nlohmann::json::array()}};
    for (std::size_t k = 0; k < alphas.size(); ++k) {
        const auto& out = outs[k];
        if (!out.error.empty()) {
            res.failures.push_back(fmt::format("alpha = {}: {}", alphas[k], out.error));
            res.unexpected_failures += out.unexpected;
            continue;
        }
        std::vector<double> x, z, r;
        for (std::size_t i = 0; i < out.last.size(); ++i) {
            x.push_back(out.last.position[i][0]);
            z.push_back(out.last.position[i].z());
            r.push_back(0.5 * out.last.diameter[i]);
        }
        panels.push_back({{"title", fmt::format("(a) alpha = {}", alphas[k])},
                          {"discs",
                           {{"x", x}, {"z", z}, {"r", r}, {"width", 13 * d0},
                            {"plate", out.last.plate_position}}}});
        std::vector<double> h, rho;
        std::istringstream in(out.profile);
        std::string line;
        while (std::getline(in, line)) {
            double a = 0, b = 0, c = 0, dd = 0;
            if (line[0] != '#' && line[0] != 'h' &&
                std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &a, &b, &c, &dd) == 4 && b > 0) {
                h.push_back(a);
                rho.push_back(b);
            }
        }
        auto s = figure_series(fmt::format("alpha = {}", alphas[k]), h, rho, {}, ".", true);
        s["connect"] = true;
        prof["series"].push_back(s);
        const double sig = or_nan(out.obs.sigma_paper_estimate);
        const nlohmann::json obs_json = out.obs;
        res.results["runs"].push_back({{"alpha", alphas[k]},
                                       {"delta_h", out.obs.delta_h},
                                       {"sigma", obs_json["sigma"]},
                                       {"sigma_paper_estimate", obs_json["sigma_paper_estimate"]},
                                       {"paper_sigma", std::isnan(paper_sigma[k])
                                                           ? nlohmann::json(nullptr)
                                                           : nlohmann::json(paper_sigma[k])}});
        res.summary.push_back(fmt::format(
            "Fig. 1 alpha = {:>4}: h_cm - h_cm0 = {:.3e} m, sigma (paper's estimate) = {:.0f}{}, "
            "sigma measured = {}",
            alphas[k], out.obs.delta_h, sig,
            std::isnan(paper_sigma[k]) ? std::string() : fmt::format(" (paper {:.0f})", paper_sigma[k]),
            obs_json["sigma"].dump()));
    }
    panels.push_back(prof);
    draw_figure({{"title", "Fig. 1: N=50, L=13 d0, eps=0.92, t_c=7e-5 s, f=40 Hz, phase zero"},
                 {"columns", 3},
                 {"panels", panels},
                 {"width", 12.0},
                 {"height", 8.0}},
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
    fs::create_directories(o.out_dir);
    PaperResult res;
    if (figure == "fig1") res = fig1(o, progress);
    else if (figure == "fig2") res = fig2(o, progress);
    else if (figure == "fig3")
        res = profile_figure("fig3", fig3_series(),
                             "Fig. 3: rho/rho0 vs h/h_cm, N=50, eps=0.92 (alpha 6-50)", o, progress);
    else if (figure == "fig4") res = fig4(o, progress);
    else if (figure == "fig5")
        res = profile_figure("fig5", fig5_series(),
                             "Fig. 5: rho/rho0 vs h/h_cm, N=50, alpha=10, eps=0.6-0.95", o,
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

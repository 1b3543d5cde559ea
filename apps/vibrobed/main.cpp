// vibrobed command line: argument parsing, exit codes, progress, signal handlers; everything
// else is in the library. Exit status: 0 ok, 2 bad input (InputError, bad arguments), 3
// physics breakdown (SimulationError), 128 + N stopped by signal N (SIGINT, SIGTERM,
// SIGUSR1: the runs in flight saved their checkpoints), 1 anything else.
#include "analysis_commands.hpp"
#include "cli_checks.hpp"
#include "lammps_commands.hpp"
#include "vibrobed/io/trajectory.hpp"
#include "vibrobed/io/checkpoint.hpp"
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/store_fit.hpp"
#include "vibrobed/analysis/sweep_runner.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/output_check.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/state_csv.hpp"
#include "vibrobed/io/text_file.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/paper/figure_plot.hpp"
#include "vibrobed/paper/paper_figures.hpp"
#include "vibrobed/runner/run.hpp"
#include "vibrobed/runner/run_output.hpp"
#include "vibrobed/study/study_3d.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>
#include <unistd.h>

namespace {

using namespace vibrobed;
namespace fs = std::filesystem;

/// Set by SIGINT, SIGTERM, SIGHUP (the terminal closed) and SIGUSR1; the runs watch it (core/cancel.hpp), finish the step
/// or event in hand, checkpoint and stop.
CancelToken stop_request;

extern "C" void on_stop_signal(int sig) {
    // A second SIGINT stops at once (the checkpoint of the first may be what takes long).
    if (stop_request.requested()) {
        if (sig == SIGINT) _exit(128 + SIGINT);
        return;
    }
    stop_request.request(sig);
}

void install_stop_handlers() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGUSR1}) sigaction(sig, &sa, nullptr);
    // A file-size limit (ulimit -f) makes a write fail with EFBIG, which is reported and
    // cleaned up as any write error, instead of killing the process mid-file.
    std::signal(SIGXFSZ, SIG_IGN);
}

struct CommonArgs {
    std::string scenario;
    std::string engine;
    std::vector<std::string> sets;
    /// --threads (run only): run.threads, when given (the scenario reader checks it).
    std::int64_t threads = 0;
    bool threads_given = false;
    bool force = false;
};

RunConfig load(const CommonArgs& a) {
    std::vector<std::string> overrides = a.sets;
    if (!a.engine.empty()) overrides.push_back("engine=\"" + a.engine + "\"");
    if (a.threads_given) overrides.push_back(fmt::format("run.threads={}", a.threads));
    return load_scenario_file(a.scenario, overrides);
}

/// A progress line with ETA on a terminal, shown once a run has taken two seconds.
class Progress {
  public:
    explicit Progress(bool enabled) : enabled_(enabled), start_(clock::now()) {}
    void update(double fraction) {
        if (!enabled_) return;
        const auto now = clock::now();
        const double elapsed = std::chrono::duration<double>(now - start_).count();
        if (elapsed < 2.0 || std::chrono::duration<double>(now - last_).count() < 0.25) return;
        last_ = now;
        const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
        const int width = 30;
        const int filled = static_cast<int>(fraction * width);
        std::fprintf(stderr, "\r[%s%s] %5.1f%%  elapsed %s  ETA %s ",
                     std::string(static_cast<std::size_t>(filled), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - filled), ' ').c_str(),
                     100.0 * fraction, hms(elapsed).c_str(), hms(eta).c_str());
        std::fflush(stderr);
        shown_ = true;
    }
    void finish() {
        if (shown_) std::fprintf(stderr, "\r%80s\r", "");
    }

  private:
    using clock = std::chrono::steady_clock;
    static std::string hms(double s) {
        const auto t = static_cast<long>(s + 0.5);
        return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60)
                         : fmt::format("{}m{:02}s", t / 60, t % 60);
    }
    bool enabled_;
    bool shown_ = false;
    clock::time_point start_;
    clock::time_point last_{};
};

std::string default_out_dir(const std::string& scenario, EngineKind engine) {
    const std::string base = fs::path(scenario).stem().string() + "-" + engine_name(engine) + ".out";
    // (The error_code forms: a name too long for the file system is bad input, below.)
    const auto taken = [](const std::string& d) {
        std::error_code ec;
        const bool there = fs::exists(d, ec);
        if (ec && ec != std::errc::no_such_file_or_directory)
            throw InputError(fmt::format("the default output directory {} cannot be used ({}); "
                                         "give --out",
                                         d, ec.message()));
        return there;
    };
    if (!taken(base)) return base;
    for (int k = 2;; ++k) {
        const std::string d = fmt::format("{}.{}", base, k);
        if (!taken(d)) return d;
    }
}

nlohmann::json resources_json(const ResourceEstimate& e) {
    nlohmann::json parts = nlohmann::json::object();
    for (const auto& p : e.memory) parts[p.what] = p.amount;
    return {{"memory_bytes", e.memory_bytes},
            {"memory_parts_bytes", parts},
            {"work", e.work},
            {"work_unit", e.work_unit},
            {"output_bytes", e.output_bytes}};
}

int cmd_check(const CommonArgs& a, bool json) {
    const RunConfig c = load(a);
    const PreflightReport pre = preflight(c, default_limits(a.force));
    const DerivedParameters d = derived_parameters(c);
    for (const auto& w : pre.warnings) std::cerr << "warning: " << w << '\n';
    if (json) {
        nlohmann::json j;
        j["scenario"] = resolved_json(c);
        j["derived"] = d;
        j["resources"] = resources_json(pre.estimate);
        std::cout << j.dump(2) << '\n';
        return 0;
    }
    std::cout << fmt::format("{}: valid ({} engine, N = {})\n", a.scenario, engine_name(c.engine),
                             pre.beads);
    for (const auto& row : derived_rows(d))
        std::cout << fmt::format("  {:<10} {:>11} {:<6} {} ({})\n", row.symbol,
                                 row.value ? format_quantity(*row.value, row.integer) : "n/a",
                                 std::string_view(row.unit) == "1" ? "" : row.unit, row.meaning,
                                 row.name);
    std::cout << fmt::format("  {:<10} memory {}, {:.3g} {}, output {} (estimated)\n", "resources",
                             byte_text(pre.estimate.memory_bytes), pre.estimate.work,
                             pre.estimate.work_unit, byte_text(pre.estimate.output_bytes));
    return 0;
}

/// "1.6e-04", or "n/a" for an unknown error.
std::string error_text(const std::optional<double>& e) {
    return e ? fmt::format("{:.1e}", *e) : std::string("n/a");
}

/// What a finished run prints: its warnings on stderr, the main observables on stdout.
void print_result(const RunResult& r, const std::string& out_dir) {
    for (const auto& w : r.warnings) std::cerr << "warning: " << w << '\n';
    const Observables& o = r.observables;
    std::cout << fmt::format("h_cm - h_cm0 = {:.4e} +- {} m  (h_cm = {:.4e} m at phase zero, "
                             "h_cm0 = {:.4e} m)\n",
                             o.delta_h, error_text(o.delta_h_error), o.h_cm_phase0,
                             o.h_cm0);
    if (!o.delta_h_error)
        std::cout << fmt::format("(error unknown: block averaging needs at least {} measured "
                                 "cycles)\n",
                                 min_blocks_for_error);
    std::cout << fmt::format("A0 omega = {:.4g} m/s, alpha = {:.4g}, X = {:.4g}, sigma = {}, "
                             "max overlap = {} d0, {:.1f} s\n",
                             o.A0_omega, o.alpha, o.X,
                             o.sigma ? fmt::format("{:.3g}", *o.sigma) : std::string("n/a"),
                             o.max_overlap_over_d ? fmt::format("{:.3g}", *o.max_overlap_over_d)
                                                  : std::string("n/a"),
                             r.wall_seconds);
    std::cout << "results in " << out_dir << '\n';
}

/// Runs into out_dir; a stop signal ends it with 128 + N after its checkpoint.
int run_and_report(const RunConfig& c, const std::string& out_dir, bool quiet,
                   const CheckpointFile* resume) {
    Progress progress(!quiet && isatty(STDERR_FILENO));
    RunCallbacks cb;
    cb.progress = [&](double f) { progress.update(f); };
    cb.cancel = &stop_request;
    cb.resume = resume;
    RunOutput where;
    RunResult r;
    try {
        r = run_into_directory(c, out_dir, cb, &where);
    } catch (const Cancelled& e) {
        progress.finish();
        const fs::path dir(out_dir);
        std::cerr << fmt::format("stopped by signal {}: the state is saved in {} and what was "
                                 "measured so far in {}; continue with: vibrobed resume {}\n",
                                 e.reason(), (dir / "checkpoint").string(),
                                 (dir / "summary.partial.json").string(), out_dir);
        return 128 + e.reason();
    } catch (...) {
        progress.finish();
        throw;
    }
    progress.finish();
    if (!where.error.empty()) {
        if (!where.dir.empty()) {
            std::cerr << fmt::format("error: {}; the results were written to {} instead{}\n",
                                     where.error, where.dir,
                                     where.trajectory_lost ? " (the trajectory is lost)" : "");
        } else {
            std::cerr << fmt::format("error: {}; summary.json follows on standard output\n",
                                     where.error);
            std::cout << where.summary_json;
        }
        return 2;
    }
    print_result(r, out_dir);
    return 0;
}

int cmd_run(const CommonArgs& a, std::string out_dir, bool quiet) {
    const RunConfig c = load(a);
    preflight(c, default_limits(a.force));
    if (out_dir.empty()) out_dir = default_out_dir(a.scenario, c.engine);
    if (c.engine == EngineKind::lammps) return run_on_lammps(c, out_dir);
    return run_and_report(c, out_dir, quiet, nullptr);
}

/// `vibrobed resume DIR`: the checkpoint is read and checked, and the configuration it
/// gives checked as a run's is (preflight), before anything in DIR changes.
int cmd_resume(const std::string& dir, std::vector<std::string> sets, bool allow_other,
               std::optional<std::int64_t> threads, bool force, bool quiet) {
    const std::string path = (fs::path(dir) / "checkpoint").string();
    const CheckpointFile f = read_checkpoint_file(path);
    const auto differences = check_checkpoint_machine(f, path, allow_other);
    if (threads) sets.push_back(fmt::format("run.threads={}", *threads));
    const RunConfig c = resume_config(f, sets, path);
    preflight(c, default_limits(force));
    for (const auto& d : differences)
        std::cerr << "warning: the checkpoint comes from another build or CPU (" << d
                  << "): the run continues, but no longer bit for bit as it would have where "
                     "it was written\n";
    return run_and_report(c, dir, quiet, &f);
}

int cmd_paper(const std::string& figure, PaperOptions o, bool quiet) {
    const std::vector<std::string> figs =
        figure == "all" ? paper_figure_names() : std::vector<std::string>{figure};
    if (figure != "all" &&
        std::find(paper_figure_names().begin(), paper_figure_names().end(), figure) ==
            paper_figure_names().end())
        throw InputError(fmt::format("paper {}: must be fig1, fig2, fig3, fig4, fig5 or all", figure));
    const std::string base_out = o.out_dir;
    std::size_t unexpected = 0;
    std::string first_unexpected;
    for (const auto& f : figs) {
        o.out_dir = base_out.empty() ? fmt::format("paper-{}{}", f, o.quick ? "-quick" : "")
                                     : (figs.size() > 1 ? (fs::path(base_out) / f).string() : base_out);
        Progress progress(!quiet && isatty(STDERR_FILENO));
        const auto r = run_paper_figure(f, o, [&](std::size_t done, std::size_t total) {
            progress.update(total ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
        });
        progress.finish();
        for (const auto& line : r.summary) std::cout << line << '\n';
        // By design, a point whose run breaks down physically (beads pass through each
        // other: x_max comparable to the radius at long t_c and high alpha, which the paper
        // met too) is left out of the figure and its fits, and the output says so; any
        // other failure is an error (exit 3, as `sweep`).
        for (const auto& fail : r.failures)
            std::cerr << "point left out (run failed): " << fail << '\n';
        if (!r.failures.empty())
            std::cout << fmt::format("{}: {} point(s) left out by design: their runs failed ({} a "
                                     "physics breakdown; listed on stderr and as \"failures\" in "
                                     "{}/{}-results.json)\n",
                                     f, r.failures.size(),
                                     r.unexpected_failures
                                         ? fmt::format("{} not", r.unexpected_failures)
                                         : std::string("each"),
                                     o.out_dir, f);
        if (r.unexpected_failures && first_unexpected.empty()) first_unexpected = r.failures.back();
        unexpected += r.unexpected_failures;
        std::cout << fmt::format("{}: {}/{}.png, .svg; numbers in {}/{}-results.json\n", f,
                                 o.out_dir, f, o.out_dir, f);
    }
    if (unexpected)
        throw SimulationError(fmt::format("{} run(s) failed for another reason than a physics "
                                          "breakdown (listed above; one: {}); rerun with --retry-failed to "
                                          "retry them",
                                          unexpected, first_unexpected));
    return 0;
}

int cmd_study(const std::string& name, StudyOptions o, bool quiet) {
    if (o.out_dir.empty()) o.out_dir = fmt::format("study-{}{}", name, o.quick ? "-quick" : "");
    Progress progress(!quiet && isatty(STDERR_FILENO));
    const auto r = run_study(name, o, [&](std::size_t done, std::size_t total) {
        progress.update(total ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
    });
    progress.finish();
    for (const auto& line : r.summary) std::cout << line << '\n';
    // As `paper`: a point whose run breaks down physically is left out by design and the
    // output says so; any other failure is an error (exit 3).
    for (const auto& fail : r.failures)
        std::cerr << "point left out (run failed): " << fail << '\n';
    if (!r.failures.empty())
        std::cout << fmt::format("study {}: {} point(s) left out: their runs failed (listed on "
                                 "stderr and as \"failures\" in {}/study3d-results.json)\n",
                                 name, r.failures.size(), o.out_dir);
    std::cout << fmt::format("study {}: {}/study3d.png, .svg; numbers in {}/study3d-results.json\n",
                             name, o.out_dir, o.out_dir);
    if (r.unexpected_failures)
        throw SimulationError(fmt::format("{} run(s) failed for another reason than a physics "
                                          "breakdown (listed above); rerun with --retry-failed to retry them",
                                          r.unexpected_failures));
    return 0;
}

int cmd_plot(const std::string& dir, const std::string& x, const std::string& y,
             const std::string& where, std::string out, bool linear) {
    ResultsStore store(store_path_for(dir), ResultsStore::Mode::read_only);
    // The labels are the user's text: a '$' (json_extract(..., '$.key')) is a dollar sign,
    // not matplotlib's mathtext.
    auto literal = [](const std::string& s) {
        std::string text;
        for (const char ch : s) {
            if (ch == '$') text += '\\';
            text += ch;
        }
        return text;
    };
    nlohmann::json panel = {{"xlabel", literal(quantity_label(x))},
                            {"ylabel", literal(quantity_label(y))},
                            {"xscale", linear ? "linear" : "log"},
                            {"yscale", linear ? "linear" : "log"},
                            {"series", nlohmann::json::array()}};
    std::size_t n = 0, with_x = 0, with_y = 0, off_log_axes = 0;
    for (const char* engine : {"md", "ed", "lammps"}) {
        std::vector<double> xs, ys;
        // A bare name is a column, a summary field or a scenario key (store_quantity_sql);
        // anything else is an SQL expression on the runs table.
        const std::string xs_sql = store_quantity_sql(x).value_or(x);
        const std::string ys_sql = store_quantity_sql(y).value_or(y);
        for (const auto& row : store.select_numbers({xs_sql, ys_sql}, where, {"--x", "--y"},
                                                    fmt::format("engine = '{}'", engine))) {
            with_x += row[0].has_value();
            with_y += row[1].has_value();
            if (!row[0] || !row[1]) continue;
            if (!linear && (*row[0] <= 0 || *row[1] <= 0)) {
                ++off_log_axes;
                continue;
            }
            xs.push_back(*row[0]);
            ys.push_back(*row[1]);
        }
        n += xs.size();
        if (!xs.empty())
            panel["series"].push_back(figure_series(engine, xs, ys, {},
                                                    engine[0] == 'm'   ? "o"
                                                    : engine[0] == 'e' ? "x"
                                                                       : "s"));
    }
    // A name no run has a value for is the option's fault (a misspelt key, say).
    for (const auto& [count, option, name] : {std::tuple{with_x, "--x", &x}, std::tuple{with_y, "--y", &y}})
        if (count == 0)
            throw InputError(fmt::format("{} {}: no stored run in {} has a value for it (a store "
                                         "column, summary.json field, scenario key or SQL "
                                         "expression)",
                                         option, *name, dir));
    if (n == 0) throw InputError(fmt::format("plot {}: no stored run has both {} and {}{}", dir, x, y,
                                             linear ? "" : " > 0 (log axes)"));
    if (out.empty()) {
        // The names as a file name: an SQL expression ("delta_h / A0_omega") may hold '/',
        // spaces or quotes; anything but letters, digits, '.', '-' and '_' becomes '_'.
        std::string name = fmt::format("plot-{}-vs-{}", y, x);
        for (char& ch : name)
            if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '-' && ch != '_')
                ch = '_';
        out = (fs::path(dir) / name).string();
    }
    {
        // The files go next to BASE: its directory must be there and writable.
        const fs::path parent = fs::path(out).parent_path().empty() ? fs::path(".")
                                                                    : fs::path(out).parent_path();
        std::error_code ec;
        if (!fs::is_directory(parent, ec) || ::access(parent.c_str(), W_OK) != 0)
            throw InputError(fmt::format("--out {}: {} is not a writable directory", out,
                                         parent.string()));
    }
    draw_figure({{"panels", {panel}}, {"width", 5.5}, {"height", 4.2}}, out);
    std::cout << fmt::format("{} points: {}.png, {}.svg ({}.json: the numbers; {}.py: the script)\n",
                             n, out, out, out, out);
    if (off_log_axes > 0)
        std::cout << fmt::format("{} run(s) with a value <= 0 left off the log axes (--linear "
                                 "shows them)\n",
                                 off_log_axes);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"vibrobed: vibrated granular beds by soft-sphere MD and event-driven dynamics"};
    app.set_version_flag("--version", std::string(vibrobed::version));
    app.require_subcommand(1);

    CommonArgs run_args, check_args;
    std::string out_dir;
    bool quiet = false, json = false;
    auto add_common = [](CLI::App* sub, CommonArgs& a) {
        sub->add_option("scenario", a.scenario, "scenario file (TOML)")
            ->check(non_empty())
            ->required();
        sub->add_option("--engine", a.engine, "override the scenario's engine")
            ->check(CLI::IsMember({"md", "ed", "lammps"}));
        sub->add_option("--set", a.sets, "override a key: key.path=value (TOML value)");
        sub->add_flag("--force", a.force,
                      "run although the estimated memory or work exceeds its limit "
                      "(docs/reliability.md)");
    };
    auto* run = app.add_subcommand("run", "run one simulation and write its results");
    add_common(run, run_args);
    run->add_option("--out", out_dir,
                    "output directory (new or empty; default: a fresh "
                    "<scenario>-<engine>.out[.N])")
        ->check(non_empty());
    run->add_flag("--quiet", quiet, "no progress line");
    auto* threads = run->add_option("--threads", run_args.threads,
                                    "threads of the run (run.threads; 0 = every core, the "
                                    "default); results do not depend on it");
    std::string resume_dir;
    std::vector<std::string> resume_sets;
    bool resume_other = false, resume_quiet = false, resume_force = false;
    std::optional<std::int64_t> resume_threads;
    auto* resume = app.add_subcommand(
        "resume", "continue a stopped run (or extend a finished one) from DIR/checkpoint, bit "
                  "for bit");
    resume->add_option("dir", resume_dir, "the run's output directory")->required();
    resume->add_option("--set", resume_sets,
                       "change run.measure_cycles (to extend the run), run.threads or an "
                       "output.* key");
    resume->add_option("--threads", resume_threads,
                       "threads of the resumed run (run.threads; 0 = every core); results do "
                       "not depend on it");
    resume->add_flag("--force", resume_force,
                     "resume although the estimated memory or work exceeds its limit "
                     "(docs/reliability.md)");
    resume->add_flag("--allow-different-machine", resume_other,
                     "continue a checkpoint from another build or CPU (no longer the same bits)");
    resume->add_flag("--quiet", resume_quiet, "no progress line");
    auto* check = app.add_subcommand("check", "validate a scenario and print derived parameters");
    add_common(check, check_args);
    check->add_flag("--json", json, "print JSON");

    std::string paper_figure;
    PaperOptions paper_options;
    bool paper_quiet = false;
    auto* paper = app.add_subcommand("paper", "reproduce a figure of the paper: run its series, "
                                              "fit, draw PNG and SVG");
    paper->add_option("figure", paper_figure, "fig1, fig2, fig3, fig4, fig5 or all")->required();
    paper->add_flag("--quick", paper_options.quick, "fewer points and cycles (minutes)");
    paper
        ->add_option("--out", paper_options.out_dir,
                     "output directory (default paper-FIG[-quick]; an existing one is resumed)")
        ->check(non_empty());
    paper->add_option("--jobs", paper_options.jobs, "worker threads (default: all cores)")
        ->check(positive_count());
    paper->add_flag("--quiet", paper_quiet, "no progress line");
    paper->add_flag("--retry-failed", paper_options.retry_failed,
                    "rerun the runs this build failed before (skipped by default)");

    std::string study_name;
    StudyOptions study_options;
    bool study_quiet = false;
    auto* study = app.add_subcommand("study", "a study beyond the paper (3d: the scaling of "
                                              "h_cm - h_cm0 in 3D beds): sweeps, fits, figures");
    study->add_option("name", study_name, "3d")->required()->check(CLI::IsMember(study_names()));
    study->add_flag("--quick", study_options.quick, "fewer points and cycles (minutes)");
    study->add_option("--out", study_options.out_dir,
                      "output directory (default study-NAME[-quick]; an existing one is resumed)")
        ->check(non_empty());
    study->add_option("--jobs", study_options.jobs, "worker threads (default: all cores)")
        ->check(positive_count());
    study->add_flag("--quiet", study_quiet, "no progress line");
    study->add_flag("--retry-failed", study_options.retry_failed,
                    "rerun the runs this build failed before (skipped by default)");

    std::string plot_dir, plot_x = "A0_omega", plot_y = "delta_h", plot_where, plot_out;
    bool plot_linear = false;
    auto* plot = app.add_subcommand("plot", "plot two stored observables of a sweep directory");
    plot->add_option("dir", plot_dir, "sweep directory (with sweep.sqlite)")
        ->check(non_empty())
        ->required();
    plot->add_option("--x", plot_x, "x: a store column, summary field, scenario key or SQL expression (default A0_omega)")
        ->check(non_empty());
    plot->add_option("--y", plot_y, "y: a store column, summary field, scenario key or SQL expression (default delta_h)")
        ->check(non_empty());
    plot->add_option("--where", plot_where, "SQL condition on the runs table");
    plot->add_option("--out", plot_out, "output base name (default DIR/plot-Y-vs-X)")
        ->check(non_empty());
    plot->add_flag("--linear", plot_linear, "linear axes (default log-log)");

    std::function<int()> analysis_action;
    vibrobed::add_analysis_commands(app, analysis_action, &stop_request);
    std::function<int()> lammps_action;
    vibrobed::add_lammps_commands(app, lammps_action);

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "error: " << e.what() << '\n';
        return 2;
    }
    run_args.threads_given = threads->count() > 0;
    // The CLI, not the library, owns the process's signals.
    install_stop_handlers();
    paper_options.cancel = &stop_request;
    study_options.cancel = &stop_request;
    const int status = [&]() -> int {
    try {
        if (*run) return cmd_run(run_args, out_dir, quiet);
        if (*resume)
            return cmd_resume(resume_dir, resume_sets, resume_other, resume_threads,
                              resume_force, resume_quiet);
        if (*check) return cmd_check(check_args, json);
        if (*paper) return cmd_paper(paper_figure, paper_options, paper_quiet);
        if (*study) return cmd_study(study_name, study_options, study_quiet);
        if (*plot) return cmd_plot(plot_dir, plot_x, plot_y, plot_where, plot_out, plot_linear);
        if (analysis_action) return analysis_action();
        if (lammps_action) return lammps_action();
    } catch (const vibrobed::InputError& e) {
        std::cerr << "error: " << e.what() << '\n';
        return 2;
    } catch (const vibrobed::SimulationError& e) {
        std::cerr << "simulation error: " << e.what() << '\n';
        return 3;
    } catch (const vibrobed::Cancelled& e) {
        // A sweep or figure: every run in flight saved its checkpoint; a rerun resumes them.
        std::cerr << fmt::format("stopped by signal {}: the runs in flight saved their "
                                 "checkpoints; run the same command again to continue\n",
                                 e.reason());
        return 128 + e.reason();
    } catch (const std::runtime_error& e) {
        // A file, store or system error (a full disk, say): not bad input, not a bug.
        std::cerr << "error: " << e.what() << '\n';
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "internal error: " << e.what() << '\n';
        return 1;
    }
    return 1;
    }();
    // What was printed for a pipe or file must have arrived (a full disk, /dev/full).
    std::cout.flush();
    if (!std::cout) {
        std::cerr << "error: the standard output could not be written\n";
        return status == 0 ? 1 : status;
    }
    return status;
}

#include "analysis_commands.hpp"
#include "cli_checks.hpp"

#include "vibrobed/analysis/fit.hpp"
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/slurm_script.hpp"
#include "vibrobed/analysis/store_fit.hpp"
#include "vibrobed/analysis/sweep_runner.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/text_file.hpp"
#include "vibrobed/io/writers.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <unistd.h>

namespace vibrobed {
namespace {
namespace fs = std::filesystem;

struct SweepArgs {
    std::string sweep_file;
    std::string out_dir;
    std::size_t jobs = 0;
    std::string shard;
    bool no_store = false;
    std::string store;
    bool quiet = false;
    bool dry_run = false;
    bool force = false;
    bool retry_failed = false;
};

struct SlurmArgs {
    std::string sweep_file;
    std::string out_dir;
    std::size_t tasks = 0;
    std::size_t runs_per_task = 1;
    std::size_t cpus_per_task = 1;
    std::vector<std::string> sbatch_options;
    bool force = false;
    bool retry_failed = false;
};

struct CollectArgs {
    std::string out_dir;
    std::string store;
};

struct FitArgs {
    std::string dir;
    std::string store;
    std::string x = "A0_omega";
    std::string x2 = "X";
    std::string y = "delta_h";
    std::string y_error;
    std::string where;
    bool collapse = false;
    bool json = false;
};

std::string hms(double s) {
    const auto t = static_cast<long>(s + 0.5);
    return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60)
                     : fmt::format("{}m{:02}s", t / 60, t % 60);
}

std::string default_sweep_dir(const std::string& sweep_file) {
    return fs::path(sweep_file).stem().string() + ".sweep";
}

int cmd_sweep(const SweepArgs& a, const CancelToken* cancel) {
    const SweepSpec spec = load_sweep_file(a.sweep_file);
    const ResourceLimits limits = default_limits(a.force);
    std::vector<PlannedRun> plan = plan_sweep(spec, limits, cancel);
    const std::size_t total = plan.size();
    std::string shard_note;
    if (!a.shard.empty()) {
        const auto [i, n] = parse_shard(a.shard);
        plan = select_shard(plan, i, n);
        shard_note = fmt::format(" (shard {}/{} of {})", i, n, total);
    }
    if (a.dry_run) {
        for (const auto& p : plan)
            std::cout << fmt::format("{} {} {}\n", p.run_id, engine_name(p.config.engine),
                                     p.point.params.dump());
        std::cout << fmt::format("{} runs{}\n", plan.size(), shard_note);
        return 0;
    }
    SweepOptions o;
    o.out_dir = a.out_dir.empty() ? default_sweep_dir(a.sweep_file) : a.out_dir;
    o.jobs = a.jobs;
    o.use_store = !a.no_store;
    o.store_path = a.store;
    o.cancel = cancel;
    o.limits = limits;
    o.retry_failed = a.retry_failed;
    const bool tty = !a.quiet && isatty(STDERR_FILENO);
    bool shown = false;
    auto progress = [&](const SweepProgress& p) {
        if (!tty) return;
        const std::size_t done = p.finished + p.failed;
        const int width = 30;
        const int filled = p.to_run ? static_cast<int>(width * done / p.to_run) : width;
        std::fprintf(stderr, "\r[%s%s] %zu/%zu runs%s  elapsed %s  ETA %s ",
                     std::string(static_cast<std::size_t>(filled), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), done,
                     p.to_run, p.failed ? fmt::format(" ({} failed)", p.failed).c_str() : "",
                     hms(p.elapsed).c_str(), hms(p.eta).c_str());
        std::fflush(stderr);
        shown = true;
    };
    const SweepReport r = run_sweep(plan, o, progress);
    if (shown) std::fprintf(stderr, "\n");
    if (!r.jobs_note.empty()) std::cerr << "note: " << r.jobs_note << '\n';
    std::cout << fmt::format("{} runs{}: {} already done, {} recovered from run directories, "
                             "{} ran, {} failed{} ({} of those that ran resumed from checkpoints)\n",
                             r.planned, shard_note, r.already_done, r.recovered, r.ran, r.failed,
                             r.elsewhere ? fmt::format(", {} run by another process (rerun to pick "
                                                       "up any it did not finish)",
                                                       r.elsewhere)
                                         : std::string(),
                             r.resumed);
    if (r.failed_before)
        std::cout << fmt::format("{} runs not rerun: this build failed them before (--retry-failed "
                                 "reruns them)\n",
                                 r.failed_before);
    std::cout << "results in " << o.out_dir
              << (o.use_store ? " (store " + store_path_for(o.out_dir, o.store_path) + ")" : "")
              << '\n';
    if (r.failed || r.failed_before) {
        for (const auto& f : r.failures) std::cerr << "failed: " << f << '\n';
        throw SimulationError(fmt::format("{} of {} runs failed (first: {}); rerun with "
                                          "--retry-failed to retry them",
                                          r.failed + r.failed_before, r.planned,
                                          r.failures.front()));
    }
    return 0;
}

std::string self_executable() {
    std::error_code ec;
    const auto p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? std::string("vibrobed") : p.string();
}

/// The memory of one array task [bytes] from the sbatch options: --mem=SIZE, or
/// --mem-per-cpu=SIZE times the CPUs per task (SIZE in MB, or with a K, M, G or T suffix);
/// nullopt if not given (or --mem=0, "all of the node").
std::optional<double> slurm_task_memory(const SlurmArgs& a) {
    for (const auto& opt : a.sbatch_options) {
        for (const std::string flag : {"--mem", "--mem-per-cpu"}) {
            // --mem=SIZE or --mem SIZE (both are sbatch's).
            if (opt.rfind(flag, 0) != 0 || opt.size() == flag.size() ||
                (opt[flag.size()] != '=' && opt[flag.size()] != ' '))
                continue;
            const std::size_t at = opt.find_first_not_of(' ', flag.size() + 1);
            const std::string v = at == std::string::npos ? std::string() : opt.substr(at);
            std::size_t used = 0;
            double x = 0.0;
            try {
                x = std::stod(v, &used);
            } catch (const std::exception&) {
                throw InputError(fmt::format("--sbatch-option {}: not a memory size", opt));
            }
            const std::string unit = v.substr(used);
            const double scale = unit.empty() || unit == "M" || unit == "m" ? 1024.0 * 1024
                                 : unit == "K" || unit == "k"               ? 1024.0
                                 : unit == "G" || unit == "g"               ? 1024.0 * 1024 * 1024
                                 : unit == "T" || unit == "t" ? 1024.0 * 1024 * 1024 * 1024
                                                              : -1.0;
            if (scale < 0.0 || !(x >= 0.0))
                throw InputError(
                    fmt::format("--sbatch-option {}: not a memory size (SIZE[K|M|G|T])", opt));
            if (x == 0.0) return std::nullopt;
            return x * scale * (flag == "--mem" ? 1.0 : static_cast<double>(a.cpus_per_task));
        }
    }
    return std::nullopt;
}

int cmd_slurm(const SlurmArgs& a) {
    // Each option becomes one #SBATCH line: a line break in it would be a shell command.
    for (const auto& opt : a.sbatch_options)
        for (const char ch : opt)
            if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
                throw InputError(fmt::format("--sbatch-option {:?}: a control character (a line "
                                             "break) is not allowed in an #SBATCH line",
                                             opt));
    const SweepSpec spec = load_sweep_file(a.sweep_file);
    // Each run must fit the memory of the array task it runs in; without --mem the nodes'
    // memory is unknown here and only the work is checked.
    ResourceLimits limits = default_limits(a.force);
    limits.memory_bytes = slurm_task_memory(a);
    limits.memory_source = "of an array task (--sbatch-option --mem)";
    const std::size_t runs = plan_sweep(spec, limits).size();
    if (!limits.memory_bytes && !a.force)
        std::cout << "note: memory not checked: the compute nodes' memory is unknown here (give "
                     "--sbatch-option=--mem=SIZE to check every run against it)\n";
    SlurmOptions o;
    o.executable = self_executable();
    o.sweep_file = fs::absolute(a.sweep_file).lexically_normal().string();
    o.out_dir = fs::absolute(a.out_dir).lexically_normal().string();
    o.tasks = slurm_task_count(runs, a.tasks, a.runs_per_task);
    o.cpus_per_task = a.cpus_per_task;
    o.sbatch_options = a.sbatch_options;
    o.retry_failed = a.retry_failed;
    if (o.out_dir.find_first_of("\"\n") != std::string::npos)
        throw InputError(fmt::format("--out {}: a '\"' or line break cannot be written into the "
                                     "#SBATCH lines",
                                     o.out_dir));
    const auto script = (fs::path(o.out_dir) / "sweep.sbatch").string();
    const std::string text = slurm_script(o);
    // An existing script may belong to an array that is queued or running (with another
    // task count): it is kept unless this one is the same.
    if (std::error_code ec; fs::exists(script, ec) && read_text_file(script, "Slurm script") != text)
        throw InputError(fmt::format("--out {}: sweep.sbatch exists and differs (an array of "
                                     "this directory may be queued or running); remove it to "
                                     "write a new one, or choose another --out",
                                     o.out_dir));
    prepare_sweep_directory(o.out_dir);
    fs::create_directories(fs::path(o.out_dir) / "slurm");
    write_file_atomic(script, text);
    fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
    std::cout << fmt::format("{}: {} runs in {} array tasks\n", script, runs, o.tasks);
    if (o.tasks > 1000)
        std::cout << fmt::format("note: {} array tasks exceed Slurm's default MaxArraySize "
                                 "(1001): use --tasks or --runs-per-task for fewer, longer tasks\n",
                                 o.tasks);
    std::cout << fmt::format("submit: sbatch {}\nthen:   vibrobed sweep collect {}\n", script,
                             o.out_dir);
    return 0;
}

int cmd_collect(const CollectArgs& a) {
    if (!fs::is_directory(a.out_dir))
        throw InputError(fmt::format("{}: not a sweep directory", a.out_dir));
    // A sweep directory has runs/ (sweep, sweep slurm); a run's own directory, or any
    // other, gets no store made in it.
    if (!fs::is_directory(fs::path(a.out_dir) / "runs"))
        throw InputError(fmt::format("{}: not a sweep directory (it has no runs/; a sweep or "
                                     "sweep slurm makes one)",
                                     a.out_dir));
    ResultsStore store(store_path_for(a.out_dir, a.store));
    const CollectReport r = collect_run_directories(a.out_dir, store);
    for (const auto& w : r.invalid) std::cerr << "warning: skipped " << w << '\n';
    std::cout << fmt::format("{}: {} runs added, {} already stored, {} incomplete, {} invalid; {} in "
                             "the store\n",
                             store.path(), r.added, r.already_stored, r.incomplete, r.invalid.size(),
                             store.size());
    return 0;
}

int cmd_fit(const FitArgs& a) {
    StoreFitRequest req;
    req.dir = a.dir;
    req.store = a.store;
    req.x = a.x;
    req.y = a.y;
    req.x2 = a.x2;
    req.y_error = a.y_error;
    req.where = a.where;
    req.collapse = a.collapse;
    const StoreFit f = fit_store(req);
    if (a.json) {
        std::cout << f.json.dump(2) << '\n';
        return 0;
    }
    const auto& q = f.quality;
    const std::string weighting =
        !f.y_error.empty() ? ", weighted by " + f.y_error + "/" + a.y
        : f.unweighted_for_lack_of_errors
            ? fmt::format(", unweighted: no run has a known {}",
                          a.y_error.empty() ? a.y + "_error" : a.y_error)
            : ", unweighted";
    std::cout << fmt::format("fit {}  ({} runs{}{})\n", f.model, q.n, weighting,
                             a.where.empty() ? "" : ", where " + a.where);
    // C carries y's unit over x's (and x2's) to the fitted powers, in SI.
    const auto known = prefactor_unit(a.y, a.x, a.collapse ? std::optional(a.x2) : std::nullopt);
    const std::string c_unit = known ? *known : "unit unknown";
    std::cout << fmt::format("  {:<6} {:>14} {:>14}\n", "param", "value", "std. error");
    for (const auto& [name, p] : f.parameters)
        std::cout << fmt::format("  {:<6} {:>14.6g} {:>14.3g}{}\n", name, p.value, p.error,
                                 name == "C" ? "  [" + c_unit + "]" : "");
    std::cout << fmt::format("  chi2 = {:.4g}, dof = {}, reduced chi2 = {:.4g}{}\n", q.chi2, q.dof,
                             q.reduced_chi2,
                             q.errors_scaled ? " (errors scaled by sqrt(reduced chi2))" : "");
    if (f.skipped_rows_with_null)
        std::cout << fmt::format("  {} runs skipped (a value is null)\n", f.skipped_rows_with_null);
    if (f.skipped_rows_without_error)
        std::cout << fmt::format("  {} runs skipped (error unknown: too few measured cycles)\n",
                                 f.skipped_rows_without_error);
    return 0;
}

} // namespace

void add_analysis_commands(CLI::App& app, std::function<int()>& action,
                           const CancelToken* cancel) {
    auto sweep_args = std::make_shared<SweepArgs>();
    auto slurm_args = std::make_shared<SlurmArgs>();
    auto collect_args = std::make_shared<CollectArgs>();
    auto fit_args = std::make_shared<FitArgs>();

    auto* sweep = app.add_subcommand("sweep", "run a parameter sweep (docs/sweeps.md) into a "
                                              "results store; rerun to resume");
    sweep->add_option("sweep_file", sweep_args->sweep_file, "sweep file (TOML)")
        ->check(non_empty());
    sweep->add_option("--out", sweep_args->out_dir, "sweep directory (default <sweep>.sweep)")
        ->check(non_empty());
    sweep->add_option("--jobs,-j", sweep_args->jobs, "worker threads (default: all cores)")
        ->check(positive_count());
    sweep->add_option("--shard", sweep_args->shard, "run only shard i/n (points with index mod n == i)");
    auto* no_store = sweep->add_flag("--no-store", sweep_args->no_store,
                                     "write run directories only, not the SQLite store (cluster tasks)");
    sweep->add_option("--store", sweep_args->store, "store file (default DIR/sweep.sqlite)")
        ->check(non_empty())
        ->excludes(no_store);
    sweep->add_flag("--quiet", sweep_args->quiet, "no progress line");
    sweep->add_flag("--dry-run", sweep_args->dry_run, "validate and list the runs, run nothing");
    sweep->add_flag("--force", sweep_args->force,
                    "run although a run's estimated memory or work exceeds its limit");
    sweep->add_flag("--retry-failed", sweep_args->retry_failed,
                    "rerun the runs this build failed before (skipped by default)");

    auto* slurm = sweep->add_subcommand("slurm", "write DIR/sweep.sbatch, a Slurm job array of shards");
    slurm->add_option("sweep_file", slurm_args->sweep_file, "sweep file (TOML)")
        ->check(non_empty())
        ->required();
    slurm
        ->add_option("--out", slurm_args->out_dir, "sweep directory (on the cluster's shared disk)")
        ->check(non_empty())
        ->required();
    auto* tasks =
        slurm->add_option("--tasks", slurm_args->tasks, "array tasks n")->check(positive_count());
    slurm
        ->add_option("--runs-per-task", slurm_args->runs_per_task,
                     "runs per array task (default 1; n = ceil(runs / K))")
        ->check(positive_count())
        ->excludes(tasks);
    slurm->add_option("--cpus-per-task", slurm_args->cpus_per_task, "worker threads per task")
        ->check(positive_count());
    slurm->add_flag("--force", slurm_args->force, "do not check the runs' memory and work");
    slurm->add_flag("--retry-failed", slurm_args->retry_failed,
                    "the tasks rerun the runs this build failed before");
    slurm->add_option("--sbatch-option", slurm_args->sbatch_options,
                      "extra #SBATCH line, e.g. --sbatch-option=--time=02:00:00");

    auto* collect = sweep->add_subcommand("collect", "merge finished run directories into the store");
    collect->add_option("dir", collect_args->out_dir, "sweep directory")
        ->check(non_empty())
        ->required();
    collect->add_option("--store", collect_args->store, "store file (default DIR/sweep.sqlite)")
        ->check(non_empty());

    auto* fit = app.add_subcommand("fit", "fit power laws y = C x^a (or the collapse "
                                          "C x^a x2^b) to a sweep's results");
    fit->add_option("dir", fit_args->dir, "sweep directory")->check(non_empty())->required();
    fit->add_option("--store", fit_args->store, "store file (default DIR/sweep.sqlite)")
        ->check(non_empty());
    fit->add_option("--x", fit_args->x, "abscissa (column or summary field; default A0_omega)");
    fit->add_option("--y", fit_args->y, "ordinate (default delta_h)");
    fit->add_option("--x2", fit_args->x2, "second variable of --collapse (default X)");
    fit->add_option("--y-error", fit_args->y_error,
                    "error of y (default <y>_error if present; \"none\": unweighted)");
    fit->add_option("--where", fit_args->where, "SQL condition on the runs table, e.g. "
                                                "\"engine='md' AND alpha > 5\"");
    fit->add_flag("--collapse", fit_args->collapse, "fit y = C x^a x2^b");
    fit->add_flag("--json", fit_args->json, "print JSON");

    sweep->callback([&action, sweep, slurm, collect, sweep_args, slurm_args, collect_args, cancel] {
        if (*slurm) action = [slurm_args] { return cmd_slurm(*slurm_args); };
        else if (*collect) action = [collect_args] { return cmd_collect(*collect_args); };
        else
            action = [sweep_args, cancel] {
                if (sweep_args->sweep_file.empty())
                    throw InputError("sweep: a sweep file is required (or: sweep slurm, sweep collect)");
                return cmd_sweep(*sweep_args, cancel);
            };
        (void)sweep;
    });
    fit->callback([&action, fit_args] { action = [fit_args] { return cmd_fit(*fit_args); }; });
}

} // namespace vibrobed

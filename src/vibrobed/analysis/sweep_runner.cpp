#include "vibrobed/analysis/sweep_runner.hpp"

#include "vibrobed/analysis/run_claim.hpp"
#include "vibrobed/analysis/run_directory.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/checkpoint.hpp"
#include "vibrobed/io/output_check.hpp"
#include "vibrobed/io/text_file.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/lammps/lammps_run.hpp"
#include "vibrobed/runner/run.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>

namespace vibrobed {
namespace fs = std::filesystem;

std::string store_path_for(const std::string& out_dir, const std::string& store_path) {
    return store_path.empty() ? (fs::path(out_dir) / "sweep.sqlite").string() : store_path;
}

void prepare_sweep_directory(const std::string& out_dir) {
    std::error_code ec;
    if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))
        throw InputError(fmt::format("--out {}: exists and is not a directory", out_dir));
    try {
        create_directories_durably((fs::path(out_dir) / "runs").string());
    } catch (const std::runtime_error& e) {
        throw InputError(fmt::format("--out {}: cannot be created ({})", out_dir, e.what()));
    }
}

namespace {

/// A run directory's record; nullopt if incomplete or unreadable (then it is rerun and
/// overwritten).
std::optional<RunRecord> finished_directory(const std::string& out_dir, const std::string& id) {
    try {
        return read_run_directory(run_directory_path(out_dir, id));
    } catch (const InputError&) {
        return std::nullopt;
    }
}

/// The checkpoint of an interrupted run in its run directory, if there is one this build
/// continues bit for bit (anything else: the run starts afresh).
std::optional<CheckpointFile> usable_checkpoint(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return std::nullopt;
    try {
        CheckpointFile f = read_checkpoint_file(path);
        if (!check_checkpoint_machine(f, path, true).empty()) return std::nullopt;
        return f;
    } catch (const InputError&) {
        return std::nullopt;
    }
}

RunRecord execute(const PlannedRun& p, const std::string& out_dir, const CancelToken* cancel,
                  bool& resumed) {
    RunRecord r;
    r.run_id = p.run_id;
    r.engine = engine_name(p.config.engine);
    r.version = version;
    r.scenario = p.scenario;
    r.inputs = p.inputs;
    r.params = p.point.params;
    r.point_index = static_cast<std::int64_t>(p.point.index);
    r.started_at = utc_now_iso8601();
    if (p.config.engine == EngineKind::lammps) {
        // LAMMPS runs in the run directory's lammps/ (its deck and output stay there).
        const auto dir = fs::path(run_directory_path(out_dir, p.run_id)) / "lammps";
        const LammpsImport run = run_lammps(p.config, dir.string(), cancel);
        r.finished_at = utc_now_iso8601();
        r.summary = lammps_summary(run);
        r.summary.scenario = p.scenario;
        r.profile_csv = profile_csv(run.result.measurement, p.scenario);
        if (p.config.output.timeseries)
            r.timeseries_csv = timeseries_csv(run.result.measurement, p.scenario);
        r.final_csv = std::visit([&](const auto& s) { return final_state_csv(s, p.scenario); },
                                 run.result.final_state);
        return r;
    }
    RunCallbacks callbacks;
    callbacks.cancel = cancel;
    // A run in flight saves its state in its run directory (every
    // output.checkpoint_interval cycles or about every 10 minutes, and when cancelled); the
    // next invocation of the sweep continues it from there.
    const fs::path dir = run_directory_path(out_dir, p.run_id);
    create_directories_durably(dir.string());
    callbacks.checkpoint.path = (dir / "checkpoint").string();
    callbacks.checkpoint.interval_cycles = p.config.output.checkpoint_interval;
    const auto saved = usable_checkpoint(callbacks.checkpoint.path);
    if (saved) callbacks.resume = &*saved;
    resumed = saved.has_value();
    // One point per core: a point uses one thread unless run.threads says otherwise.
    RunConfig config = p.config;
    if (!config.run.threads) config.run.threads = 1;
    const RunResult result = run_scenario(config, callbacks);
    r.finished_at = utc_now_iso8601();
    r.summary = make_summary(p.config, result);
    r.profile_csv = profile_csv(result.measurement, p.scenario);
    if (p.config.output.timeseries)
        r.timeseries_csv = timeseries_csv(result.measurement, p.scenario);
    r.final_csv = std::visit([&](const auto& s) { return final_state_csv(s, p.scenario); },
                             result.final_state);
    return r;
}

} // namespace

CollectReport collect_run_directories(const std::string& out_dir, ResultsStore& store,
                                      std::string_view source) {
    CollectReport rep;
    const fs::path runs = fs::path(out_dir) / "runs";
    if (!fs::is_directory(runs)) return rep;
    const auto stored = store.run_ids();
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(runs))
        if (e.is_directory()) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    for (const auto& d : dirs) {
        if (stored.count(d.filename().string())) {
            ++rep.already_stored;
            continue;
        }
        std::optional<RunRecord> rec;
        try {
            rec = read_run_directory(d.string());
        } catch (const InputError& e) {
            rep.invalid.push_back(e.what());
            continue;
        }
        if (!rec) {
            ++rep.incomplete;
            continue;
        }
        if (store.insert(*rec, source)) ++rep.added;
        else ++rep.already_stored;
    }
    return rep;
}

SweepReport run_sweep(const std::vector<PlannedRun>& plan, const SweepOptions& o,
                      const std::function<void(const SweepProgress&)>& progress) {
    SweepReport rep;
    rep.planned = plan.size();
    // What existed before: a sweep refused below (no space) takes away only what it made.
    std::error_code existed_ec;
    const fs::path runs_dir = fs::path(o.out_dir) / "runs";
    const std::string store_file = store_path_for(o.out_dir, o.store_path);
    const bool out_existed = fs::exists(o.out_dir, existed_ec);
    const bool runs_existed = fs::exists(runs_dir, existed_ec);
    const bool store_existed = fs::exists(store_file, existed_ec);
    prepare_sweep_directory(o.out_dir);
    std::unique_ptr<ResultsStore> store;
    std::vector<const PlannedRun*> todo;
    // vibrobed's engines are deterministic: a run this build failed fails again the same
    // way, so it is skipped (and reported as failed) unless retry_failed. LAMMPS runs
    // depend on another program and its installation, and are always retried.
    const std::string build = checkpoint_build_identity().dump();
    auto failed_here = [&](const PlannedRun& p, const std::optional<RunFailure>& f) {
        if (o.retry_failed || !f || f->build != build || p.config.engine == EngineKind::lammps)
            return false;
        ++rep.failed_before;
        rep.failures.push_back(p.run_id + ": " + f->message +
                               " (failed before with this build; not rerun)");
        rep.failure_kinds.push_back(f->kind);
        return true;
    };
    if (o.use_store) {
        store = std::make_unique<ResultsStore>(store_file);
        const auto stored = store->run_ids();
        const auto failed = store->failures();
        for (const auto& p : plan) {
            if (stored.count(p.run_id)) {
                ++rep.already_done;
                continue;
            }
            // Finished and written by an earlier invocation that died before committing.
            if (auto rec = finished_directory(o.out_dir, p.run_id)) {
                store->insert(*rec, "resume");
                ++rep.recovered;
                continue;
            }
            const auto f = failed.find(p.run_id);
            if (failed_here(p, f == failed.end() ? std::nullopt : std::optional(f->second)))
                continue;
            todo.push_back(&p);
        }
    } else {
        for (const auto& p : plan) {
            if (finished_directory(o.out_dir, p.run_id)) ++rep.already_done;
            else if (!failed_here(p, read_run_error(o.out_dir, p.run_id))) todo.push_back(&p);
        }
    }

    std::size_t jobs = o.jobs ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
    jobs = std::min(jobs, std::max<std::size_t>(1, todo.size()));
    // Space for what the runs write (run directories, and the store holds it again) and
    // memory for jobs runs at once: fewer workers if the largest runs would not fit.
    double output = 0.0, largest = 0.0;
    for (const auto* p : todo) {
        output += (o.use_store ? 2.0 : 1.0) * p->estimate.output_bytes;
        largest = std::max(largest, p->estimate.memory_bytes);
    }
    if (!todo.empty()) {
        try {
            check_output_directory(o.out_dir, output, "--out");
        } catch (const InputError&) {
            store.reset();
            if (o.use_store && !store_existed)
                for (const char* suffix : {"", "-journal", "-wal", "-shm"})
                    fs::remove(store_file + suffix, existed_ec);
            if (!runs_existed) fs::remove(runs_dir, existed_ec); // only if empty
            if (!out_existed) fs::remove(o.out_dir, existed_ec);
            throw;
        }
    }
    if (!o.limits.force && o.limits.memory_bytes && largest > 0.0) {
        const auto fit =
            static_cast<std::size_t>(std::max(1.0, std::floor(*o.limits.memory_bytes / largest)));
        if (fit < jobs) {
            rep.jobs_note = fmt::format("{} workers instead of {}: the largest run needs about {} "
                                        "of the {} {}",
                                        fit, jobs, byte_text(largest),
                                        byte_text(*o.limits.memory_bytes), o.limits.memory_source);
            jobs = fit;
        }
    }
    rep.jobs = jobs;
    std::atomic<std::size_t> next{0};
    std::mutex mutex; // guards store, rep and progress
    SweepProgress prog;
    prog.to_run = todo.size();
    const auto start = std::chrono::steady_clock::now();
    std::exception_ptr fatal;
    bool cancelled = false;

    auto finish = [&](bool ok) {
        ok ? ++prog.finished : ++prog.failed;
        const std::size_t done = prog.finished + prog.failed;
        prog.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        prog.eta = prog.elapsed / static_cast<double>(done) * static_cast<double>(prog.to_run - done);
        if (progress) progress(prog);
    };
    auto worker = [&] {
        while (true) {
            const std::size_t k = next.fetch_add(1);
            if (k >= todo.size()) return;
            const PlannedRun& p = *todo[k];
            std::string kind, message;
            try {
                // Claim the run; another process (a second sweep on this directory, another
                // shard) may hold it, or may have finished it since the plan was made.
                const RunClaim claim(o.out_dir, p.run_id);
                bool elsewhere = !claim.claimed();
                if (!elsewhere) {
                    const std::lock_guard lock(mutex);
                    if (store && store->contains(p.run_id))
                        elsewhere = true;
                    else if (auto rec = finished_directory(o.out_dir, p.run_id)) {
                        if (store) store->insert(*rec, "resume");
                        elsewhere = true;
                    }
                }
                if (elsewhere) {
                    const std::lock_guard lock(mutex);
                    ++rep.elsewhere;
                    finish(true);
                    continue;
                }
                // What a process killed while writing this run's files left behind (a
                // checkpoint's temporary among them; the checkpoint itself stays).
                remove_stale_temporaries(run_directory_path(o.out_dir, p.run_id));
                bool resumed = false;
                RunRecord r = execute(p, o.out_dir, o.cancel, resumed);
                write_run_directory(o.out_dir, r);
                // Complete: the checkpoint is no longer needed (a sweep never extends a run;
                // more cycles are another run id).
                std::error_code ec;
                fs::remove(fs::path(run_directory_path(o.out_dir, p.run_id)) / "checkpoint", ec);
                const std::lock_guard lock(mutex);
                if (store) store->insert(r, "pool");
                ++rep.ran;
                if (resumed) ++rep.resumed;
                finish(true);
                continue;
            } catch (const Cancelled&) {
                // Stopped on request: the run saved its checkpoint and is not recorded; the
                // next invocation continues it from the checkpoint.
                const std::lock_guard lock(mutex);
                cancelled = true;
                next = todo.size();
                return;
            } catch (const SimulationError& e) {
                kind = "simulation";
                message = e.what();
            } catch (const InputError& e) {
                kind = "input";
                message = e.what();
            } catch (const std::exception& e) {
                // Store or file-system trouble: stop handing out work.
                const std::lock_guard lock(mutex);
                if (!fatal) fatal = std::current_exception();
                next = todo.size();
                return;
            }
            const std::lock_guard lock(mutex);
            try {
                write_run_error(o.out_dir, p.run_id, RunFailure{kind, message, build});
                if (store)
                    store->record_failure(p.run_id, engine_name(p.config.engine),
                                          p.point.params.dump(), kind, message, build);
            } catch (const std::exception&) {
                if (!fatal) fatal = std::current_exception();
                next = todo.size();
            }
            ++rep.failed;
            rep.failures.push_back(p.run_id + ": " + message);
            rep.failure_kinds.push_back(kind);
            finish(false);
        }
    };
    {
        std::vector<std::jthread> pool;
        for (std::size_t t = 0; t < jobs; ++t) pool.emplace_back(worker);
    }
    if (fatal) std::rethrow_exception(fatal);
    if (cancelled) throw Cancelled(o.cancel ? o.cancel->reason() : 1);
    return rep;
}

} // namespace vibrobed

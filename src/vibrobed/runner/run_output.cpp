#include "vibrobed/runner/run_output.hpp"

#include "vibrobed/io/output_check.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/trajectory.hpp"
#include "vibrobed/io/trajectory_xyz.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/runner/preflight.hpp"

#include <cstdlib>
#include <filesystem>
#include <unistd.h>
#include <fmt/format.h>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>
#include <variant>
#include <vector>

namespace vibrobed {

namespace {

namespace fs = std::filesystem;
using Files = std::vector<std::pair<std::string, std::string>>;

/// A fresh directory for results that could not be written where asked: $TMPDIR, /tmp or
/// the working directory. Empty if none can be made.
std::string rescue_directory() {
    std::vector<std::string> bases;
    if (const char* t = std::getenv("TMPDIR"); t && *t) bases.emplace_back(t);
    bases.emplace_back("/tmp");
    bases.emplace_back(".");
    for (const auto& b : bases) {
        std::string templ = (fs::path(b) / "vibrobed-results-XXXXXX").string();
        if (::mkdtemp(templ.data())) return templ;
    }
    return {};
}

/// Writes the files into dir (each atomically, in order: summary.json last). Returns the
/// first error ("" on success).
std::string write_outputs(const std::string& dir, const Files& files) {
    try {
        for (const auto& [name, content] : files)
            write_file_atomic((fs::path(dir) / name).string(), content);
    } catch (const std::exception& e) {
        return e.what();
    }
    return {};
}

} // namespace

RunResult run_into_directory(const RunConfig& c, const std::string& out_dir,
                             const RunCallbacks& callbacks, RunOutput* where) {
    // A resumed run continues in its own directory; a new one needs a new or empty one.
    const bool resuming = callbacks.resume != nullptr;
    // One process writes a run directory at a time: a second run (or resume) into it is
    // refused while the first holds the claim, and a new run checks again, under the claim,
    // that the directory is still empty (another run may have filled it meanwhile).
    std::vector<std::string> created;
    const std::unique_ptr<DirectoryLock> claim =
        resuming ? std::make_unique<DirectoryLock>(out_dir, "resume")
                 : claim_new_directory(out_dir, "--out", &created);
    const auto scenario_json = resolved_json(c);
    const fs::path dir(out_dir);
    std::optional<AnyTrajectoryWriter> trajectory;
    RunResult r;
    try {
        check_output_directory(out_dir, estimate_resources(c, false).output_bytes,
                               resuming ? "resume" : "--out");
        // A writer of the run's dimension (io/trajectory.hpp), fed with the runner's frames.
        if (c.output.snapshot_interval > 0) {
            const std::size_t earlier =
                resuming ? callbacks.resume->header["progress"].value("trajectory_frames",
                                                                      std::size_t{0})
                         : 0;
            // A resumed run continues the frames written up to its checkpoint (resume_config
            // admits only xyz then).
            if (earlier > 0) trajectory.emplace(out_dir, trajectory_info(c), earlier);
            else trajectory.emplace(c.output.trajectory, out_dir, trajectory_info(c));
        }
        RunCallbacks cb = callbacks;
        cb.frame = [&](const AnySnapshot& s, std::size_t cycle) {
            if (trajectory) trajectory->write(s, cycle);
            if (callbacks.frame) callbacks.frame(s, cycle);
        };
        if (cb.checkpoint.path.empty()) {
            cb.checkpoint.path = (dir / "checkpoint").string();
            cb.checkpoint.interval_cycles = c.output.checkpoint_interval;
        }
        cb.interrupted = [&](const RunResult& partial) {
            // What was measured so far; summary.json keeps its meaning (a complete run).
            write_file_atomic((dir / "summary.partial.json").string(),
                              partial_summary_json(c, partial).dump(2) + "\n");
            if (callbacks.interrupted) callbacks.interrupted(partial);
        };
        r = run_scenario(c, cb);
    } catch (const Cancelled&) {
        // Stopped on request: the checkpoint, summary.partial.json and the trajectory's
        // temporary (the frames so far, which a resume continues) stay.
        throw;
    } catch (...) {
        // Nothing of a failed new run is left behind: its checkpoint, the trajectory's
        // temporaries and this process's unfinished temporaries go, and the directories the
        // run made (a new --out and its new parents) if nothing else is in them. Files
        // someone else put there while the run went on stay. A failed resume leaves the
        // directory as it was, with the checkpoints it wrote.
        trajectory.reset();
        if (!resuming) {
            std::error_code ec;
            const std::string own = fmt::format(".{}-", ::getpid());
            for (const auto& e : fs::directory_iterator(out_dir, ec)) {
                const std::string name = e.path().filename().string();
                const bool temporary = name.ends_with(".tmp") && name.find(own) != std::string::npos;
                if (name == "checkpoint" || name == "snapshots.xyz.tmp" ||
                    name == "trajectory.h5.tmp" || name == "trajectory.tmp" || temporary)
                    fs::remove_all(e.path(), ec);
            }
            remove_created_directories(created); // each only if empty
        }
        throw;
    }

    // Every result is in memory until it is written; if out_dir fails, somewhere else.
    Files files;
    files.emplace_back("profile.csv", profile_csv(r.measurement, scenario_json));
    if (c.output.timeseries)
        files.emplace_back("timeseries.csv", timeseries_csv(r.measurement, scenario_json));
    files.emplace_back("final.csv",
                       std::visit([&](const auto& s) { return final_state_csv(s, scenario_json); },
                                  r.final_state));
    // Last: a directory with summary.json is complete.
    files.emplace_back("summary.json", summary_json(c, r).dump(2) + "\n");

    RunOutput out;
    out.dir = out_dir;
    out.summary_json = files.back().second;
    if (trajectory) try {
            trajectory->commit();
        } catch (const std::exception& e) {
            out.error = e.what();
            out.trajectory_lost = true;
        }
    if (out.error.empty()) out.error = write_outputs(out_dir, files);
    if (!out.error.empty()) {
        const std::string rescue = rescue_directory();
        const std::string again =
            rescue.empty() ? "no directory could be made" : write_outputs(rescue, files);
        out.dir = again.empty() ? rescue : std::string();
        if (!where)
            throw std::runtime_error(
                again.empty()
                    ? fmt::format("{}; the results were written to {} instead{}", out.error,
                                  rescue, out.trajectory_lost ? " (the trajectory is lost)" : "")
                    : fmt::format("{}, and elsewhere too ({}); the results are lost", out.error,
                                  again));
        if (!again.empty()) out.error += fmt::format(", and elsewhere too ({})", again);
    }
    if (out.error.empty()) {
        // A partial summary of an earlier interruption is superseded, and so are the
        // temporaries of a trajectory the resumed run did not continue (it was resumed with
        // output.snapshot_interval = 0): the frames of a stopped run that will never be
        // committed. A committed trajectory of the shorter run stays (its frames are this
        // run's first ones).
        std::error_code ec;
        bool removed = fs::remove(dir / "summary.partial.json", ec);
        if (resuming && !trajectory)
            for (const char* tmp : {"snapshots.xyz.tmp", "trajectory.h5.tmp", "trajectory.tmp"})
                removed = fs::remove_all(dir / tmp, ec) > 0 || removed;
        if (removed) sync_path(out_dir);
    }
    if (where) *where = std::move(out);
    return r;
}

nlohmann::json partial_summary_json(const RunConfig& c, const RunResult& r) {
    nlohmann::json j = summary_json(c, r);
    // Stopped before the first measured sample: the averages are unknown, not 0 (h_cm 0 and
    // delta_h = -h_cm0 would read as a measurement).
    if (r.measurement.samples == 0)
        for (const char* k : {"h_cm_phase0", "h_cm_phase0_error", "h_cm_mean", "h_cm_mean_error",
                              "delta_h", "delta_h_error", "delta_h_mean", "kinetic_energy",
                              "potential_energy", "elastic_energy", "mean_square_speed",
                              "rotational_energy", "translational_temperature",
                              "rotational_temperature", "temperature_ratio", "mean_spin",
                              "spin_rms", "t_ev", "sigma", "sigma_paper_estimate"})
            if (j.contains(k)) j[k] = nullptr;
    j["complete"] = false;
    j["progress"] = {{"transient_cycles_done", r.transient_cycles_done},
                     {"measure_cycles_done", r.measure_cycles_done},
                     {"transient_cycles", c.run.transient_cycles},
                     {"measure_cycles", c.run.measure_cycles}};
    return j;
}

} // namespace vibrobed

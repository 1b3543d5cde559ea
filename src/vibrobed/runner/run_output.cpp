#include "vibrobed/runner/run_output.hpp"

#include "vibrobed/io/output_check.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/trajectory.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/runner/preflight.hpp"

#include <cstdlib>
#include <filesystem>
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
    const bool created = prepare_output_directory(out_dir);
    const auto scenario_json = resolved_json(c);
    std::optional<AnyTrajectoryWriter> trajectory;
    RunResult r;
    try {
        check_output_directory(out_dir, estimate_resources(c, false).output_bytes);
        // A writer of the run's dimension (io/trajectory.hpp), fed with the runner's frames.
        if (c.output.snapshot_interval > 0)
            trajectory.emplace(c.output.trajectory, out_dir, trajectory_info(c));
        RunCallbacks cb = callbacks;
        cb.frame = [&](const AnySnapshot& s, std::size_t cycle) {
            if (trajectory) trajectory->write(s, cycle);
            if (callbacks.frame) callbacks.frame(s, cycle);
        };
        r = run_scenario(c, cb);
    } catch (...) {
        // Nothing of a failed run is left behind: the directory was empty (or new) before
        // the run, so whatever is in it now (a trajectory's temporaries) is the run's.
        trajectory.reset();
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(out_dir, ec)) fs::remove_all(e.path(), ec);
        if (created) fs::remove(out_dir, ec);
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
    if (where) *where = std::move(out);
    return r;
}

} // namespace vibrobed

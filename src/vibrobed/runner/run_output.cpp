#include "vibrobed/runner/run_output.hpp"

#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/trajectory.hpp"
#include "vibrobed/io/trajectory_xyz.hpp"
#include "vibrobed/io/writers.hpp"

#include <filesystem>
#include <memory>

namespace vibrobed {

RunResult run_into_directory(const RunConfig& c, const std::string& out_dir,
                             const RunCallbacks& callbacks) {
    namespace fs = std::filesystem;
    // A resumed run continues in its own directory; a new one needs a new or empty one.
    if (!callbacks.resume) prepare_output_directory(out_dir);
    const auto scenario_json = resolved_json(c);
    const fs::path dir(out_dir);
    std::unique_ptr<TrajectoryWriter<2>> trajectory;
    if (c.output.snapshot_interval > 0) {
        const std::size_t earlier =
            callbacks.resume
                ? callbacks.resume->header["progress"].value("trajectory_frames", std::size_t{0})
                : 0;
        // A resumed run continues the frames written up to its checkpoint (resume_config
        // admits only xyz then).
        if (earlier > 0)
            trajectory = std::make_unique<XyzWriter<2>>(
                (dir / trajectory_file_name("xyz")).string(), trajectory_info(c), earlier);
        else
            trajectory = make_trajectory_writer<2>(c.output.trajectory, out_dir, trajectory_info(c));
    }
    RunCallbacks cb = callbacks;
    cb.frame = [&](const Snapshot<2>& s, std::size_t cycle) {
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
    RunResult r = run_scenario(c, cb);
    write_file_atomic((dir / "profile.csv").string(), profile_csv(r.measurement, scenario_json));
    if (c.output.timeseries)
        write_file_atomic((dir / "timeseries.csv").string(),
                          timeseries_csv(r.measurement, scenario_json));
    if (const auto* final2 = std::get_if<Snapshot<2>>(&r.final_state))
        write_file_atomic((dir / "final.csv").string(), final_state_csv(*final2));
    if (trajectory) trajectory->commit();
    // Last: a directory with summary.json is complete.
    write_file_atomic((dir / "summary.json").string(), summary_json(c, r).dump(2) + "\n");
    // A partial summary of an earlier interruption is superseded.
    std::error_code ec;
    if (fs::remove(dir / "summary.partial.json", ec)) sync_path(out_dir);
    return r;
}

nlohmann::json partial_summary_json(const RunConfig& c, const RunResult& r) {
    nlohmann::json j = summary_json(c, r);
    j["complete"] = false;
    j["progress"] = {{"transient_cycles_done", r.transient_cycles_done},
                     {"measure_cycles_done", r.measure_cycles_done},
                     {"transient_cycles", c.run.transient_cycles},
                     {"measure_cycles", c.run.measure_cycles}};
    return j;
}

} // namespace vibrobed

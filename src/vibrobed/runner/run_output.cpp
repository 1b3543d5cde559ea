#include "vibrobed/runner/run_output.hpp"

#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/trajectory.hpp"
#include "vibrobed/io/writers.hpp"

#include <filesystem>
#include <memory>
#include <optional>

namespace vibrobed {

RunResult run_into_directory(const RunConfig& c, const std::string& out_dir,
                             const RunCallbacks& callbacks) {
    namespace fs = std::filesystem;
    prepare_output_directory(out_dir);
    const auto scenario_json = resolved_json(c);
    const fs::path dir(out_dir);
    // A writer of the run's dimension (io/trajectory.hpp), fed with the runner's frames.
    std::optional<AnyTrajectoryWriter> trajectory;
    if (c.output.snapshot_interval > 0)
        trajectory.emplace(c.output.trajectory, out_dir, trajectory_info(c));
    RunCallbacks cb = callbacks;
    cb.frame = [&](const AnySnapshot& s, std::size_t cycle) {
        if (trajectory) trajectory->write(s, cycle);
        if (callbacks.frame) callbacks.frame(s, cycle);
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
    return r;
}

} // namespace vibrobed

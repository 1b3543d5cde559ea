#pragma once
// A Slurm job-array script for a sweep: task i of n runs shard i/n with --no-store, so each
// task writes only its own run directories; `vibrobed sweep collect DIR` then fills the store.
#include <cstddef>
#include <string>
#include <vector>

namespace vibrobed {

struct SlurmOptions {
    /// Absolute paths: the vibrobed executable, the sweep file and the sweep directory.
    std::string executable;
    std::string sweep_file;
    std::string out_dir;
    /// Array tasks n (>= 1): #SBATCH --array=0-(n-1).
    std::size_t tasks = 1;
    /// Worker threads per task (#SBATCH --cpus-per-task and --jobs).
    std::size_t cpus_per_task = 1;
    /// Extra "#SBATCH ..." lines, e.g. "--time=02:00:00", "--partition=short".
    std::vector<std::string> sbatch_options;
    /// The tasks rerun the runs this build failed before (sweep --retry-failed).
    bool retry_failed = false;
};

/// Number of array tasks: tasks if given (> 0), else ceil(runs / runs_per_task); at most
/// runs and at least 1. Throws InputError for runs_per_task = 0 without tasks.
std::size_t slurm_task_count(std::size_t runs, std::size_t tasks, std::size_t runs_per_task);

/// The sbatch script text (bash). Logs go to DIR/slurm/%A_%a.{out,err}.
std::string slurm_script(const SlurmOptions& options);

/// A string quoted for bash ('...' with embedded ' escaped).
std::string shell_quote(const std::string& s);

} // namespace vibrobed

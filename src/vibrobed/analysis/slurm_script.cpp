#include "vibrobed/analysis/slurm_script.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace vibrobed {

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::size_t slurm_task_count(std::size_t runs, std::size_t tasks, std::size_t runs_per_task) {
    std::size_t n = tasks;
    if (n == 0) {
        if (runs_per_task == 0)
            throw InputError("--runs-per-task 0: must be >= 1");
        n = (runs + runs_per_task - 1) / runs_per_task;
    }
    return std::clamp<std::size_t>(n, 1, std::max<std::size_t>(1, runs));
}

std::string slurm_script(const SlurmOptions& o) {
    const std::size_t n = std::max<std::size_t>(1, o.tasks);
    std::string s;
    s += "#!/bin/bash\n";
    s += fmt::format("# vibrobed {} sweep job array: submit with `sbatch {}/sweep.sbatch`;\n",
                     version, o.out_dir);
    s += "# when every task has finished, merge the run directories into the store with\n";
    s += fmt::format("#   {} sweep collect {}\n", o.executable, o.out_dir);
    s += "# (the store is SQLite: keep it on a local disk, see docs/sweeps.md).\n";
    s += "#SBATCH --job-name=vibrobed-sweep\n";
    s += fmt::format("#SBATCH --array=0-{}\n", n - 1);
    s += "#SBATCH --ntasks=1\n";
    s += fmt::format("#SBATCH --cpus-per-task={}\n", o.cpus_per_task);
    // Double quotes keep a path with spaces one argument (sbatch reads quoted values).
    s += fmt::format("#SBATCH --output=\"{}/slurm/%A_%a.out\"\n", o.out_dir);
    s += fmt::format("#SBATCH --error=\"{}/slurm/%A_%a.err\"\n", o.out_dir);
    // Preemption and the time limit: the task may be requeued (by Slurm on preemption or
    // `scontrol requeue`, by itself before the time limit); its logs are appended to.
    s += "#SBATCH --requeue\n";
    s += "#SBATCH --open-mode=append\n";
    s += "#SBATCH --signal=B:USR1@120\n";
    for (const auto& opt : o.sbatch_options) s += fmt::format("#SBATCH {}\n", opt);
    s += "set -uo pipefail\n";
    s += "# Shard i/n runs the sweep points whose index mod n == i; --no-store: only\n";
    s += "# DIR/runs/<run_id>/ is written, never the SQLite file.\n";
    s += "# A stop signal (SIGTERM on preemption or requeue; SIGUSR1 two minutes before the time\n";
    s += "# limit, from --signal) makes every run in flight save DIR/runs/<run_id>/checkpoint and\n";
    s += "# the sweep exit with 128 + the signal number; the requeued task runs this script\n";
    s += "# again, which skips the finished runs and resumes the others from their checkpoints.\n";
    s += "# Runs this build failed before (DIR/runs/<run_id>/error.json) are not rerun unless\n";
    s += "# --retry-failed is given (vibrobed sweep slurm --retry-failed writes it here).\n";
    s += fmt::format("{} sweep {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{}\" --out {} --no-store "
                     "--jobs \"${{SLURM_CPUS_PER_TASK:-{}}}\" --quiet{} &\n",
                     shell_quote(o.executable), shell_quote(o.sweep_file), n,
                     shell_quote(o.out_dir), o.cpus_per_task,
                     o.retry_failed ? " --retry-failed" : "");
    s += "pid=$!\n";
    s += "trap 'kill -USR1 \"$pid\" 2>/dev/null' USR1\n";
    s += "trap 'kill -TERM \"$pid\" 2>/dev/null' TERM\n";
    s += "# wait returns early when a trapped signal arrives: wait until the sweep has exited.\n";
    s += "status=0\n";
    s += "while true; do\n";
    s += "  wait \"$pid\"\n";
    s += "  status=$?\n";
    s += "  kill -0 \"$pid\" 2>/dev/null || break\n";
    s += "done\n";
    s += "# Stopped before the time limit (SIGUSR1): continue in a new allocation.\n";
    s += "if [ \"$status\" -eq 138 ]; then\n";
    s += "  scontrol requeue \"${SLURM_JOB_ID}\"\n";
    s += "fi\n";
    s += "exit \"$status\"\n";
    return s;
}

} // namespace vibrobed

#pragma once
// One run on LAMMPS: export the configuration's deck into a work directory, run LAMMPS
// there (serial, or `mpirun -np N` with lammps.ranks = N; scenario keys [lammps]), import
// its output. Used by `vibrobed run --engine lammps` and by sweeps (engine "lammps").
#include "vibrobed/core/cancel.hpp"
#include "vibrobed/lammps/lammps_import.hpp"

#include <string>
#include <vector>

namespace vibrobed {

/// The command line that runs the deck in its directory: [executable, -in, in.lammps, ...],
/// after `mpirun -np N` (split at spaces) when config.lammps.ranks > 1.
[[nodiscard]] std::vector<std::string> lammps_command(const LammpsOptions& options);

/// Throws InputError naming lammps.mpirun (ranks > 1) or lammps.executable when that program
/// is not an executable file, looked up on PATH as the launch does: checked before a run
/// writes anything, so that a missing LAMMPS leaves no directory behind.
void check_lammps_programs(const LammpsOptions& options);

/// Exports config into work_dir (created if needed; the files of an earlier run there are
/// replaced), runs LAMMPS and imports the result. Throws InputError for what LAMMPS cannot
/// express and for a launcher or executable that cannot be started (before anything runs,
/// naming the key), SimulationError when LAMMPS fails (with its ERROR line), and Cancelled
/// when the token is set (LAMMPS is then stopped). As root, mpirun is given Open MPI's
/// OMPI_ALLOW_RUN_AS_ROOT and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM; OMP_NUM_THREADS defaults to 1.
/// The import's wall_seconds is the whole run's.
[[nodiscard]] LammpsImport run_lammps(const RunConfig& config, const std::string& work_dir,
                                      const CancelToken* cancel = nullptr);

} // namespace vibrobed

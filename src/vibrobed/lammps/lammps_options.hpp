#pragma once
// How a LAMMPS run is launched (scenario keys [lammps]; docs/lammps.md). None of these
// changes the physics, so they are left out of the run id of sweeps.
#include <cstddef>
#include <string>

namespace vibrobed {

struct LammpsOptions {
    /// MPI ranks: 1 runs `executable` alone (serial), N > 1 runs `mpirun -np N executable`.
    std::size_t ranks = 1;
    /// The LAMMPS executable (looked up on PATH unless it contains a '/').
    std::string executable = "lmp";
    /// The MPI launcher with any options of its own, split at spaces ("mpirun", "mpiexec",
    /// "mpirun --oversubscribe"); "-np N" and the executable are appended, so it must accept
    /// -np (mpirun and mpiexec of Open MPI and MPICH do, also inside a Slurm allocation).
    std::string mpirun = "mpirun";
};

} // namespace vibrobed

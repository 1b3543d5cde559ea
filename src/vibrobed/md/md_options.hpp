#pragma once
// Options of the soft-sphere MD engine (scenario keys [md]; threads from run.threads).
#include <cstddef>

namespace vibrobed {

enum class Integrator {
    gear5,  ///< fifth-order Gear predictor-corrector (paper section II.A, Allen & Tildesley)
    verlet, ///< velocity Verlet with a predicted velocity in the dashpot, for comparison
};

struct MdOptions {
    /// Time step t_MD [s]; 0 = automatic (t_c/50, and a divisor of the sampling interval).
    double timestep = 0.0;
    Integrator integrator = Integrator::gear5;
    /// Verlet-list skin [m]; 0 = automatic (0.5 d0: no more neighbours in a dense
    /// packing than 0.1 d0, since the second shell is at sqrt(3) d0, and far fewer rebuilds
    /// in a fluidised bed).
    double skin = 0.0;
    /// Threads for the force loop, the integrator and the neighbour search (0 = every core
    /// of the machine). The results do not depend on it, bit for bit (md_engine.hpp says how).
    std::size_t threads = 1;
    /// Fewest beads per thread: a smaller bed uses fewer threads than `threads`, since the
    /// per-step synchronisation would cost more than the threads save. Changes no result.
    std::size_t min_beads_per_thread = 4096;
    /// Keep beads in cell order: at every reorder_interval-th neighbour-list build (the
    /// first included) the beads are permuted into the order of the neighbour grid's cells,
    /// so that neighbours are close in memory (0 = never). Outputs stay in input order; the
    /// trajectory changes by rounding only (the order of the force sums changes).
    std::size_t reorder_interval = 8;
    /// Beds with fewer beads are never reordered (they fit in the cache anyway).
    std::size_t reorder_min_beads = 4096;
};

} // namespace vibrobed

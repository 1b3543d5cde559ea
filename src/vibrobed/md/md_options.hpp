#pragma once
// Options of the soft-sphere MD engine (scenario keys [md]; threads from run.threads).
#include <cstddef>

namespace vibrobed {

enum class Integrator {
    gear5,  ///< fifth-order Gear predictor-corrector (paper section II.A, Allen & Tildesley)
    verlet, ///< velocity Verlet with a predicted velocity in the dashpot, for comparison
};

struct MdOptions {
    /// Time step t_MD [s]; 0 = automatic (md_automatic_timestep: t_c/50, shorter with
    /// Hertz-Mindlin friction; a divisor of the sampling interval).
    double timestep = 0.0;
    Integrator integrator = Integrator::gear5;
    /// Verlet-list skin [m]; 0 = automatic, md_automatic_skin() below.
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

/// The automatic Verlet-list skin [m] for beads of diameter d0 (the mean diameter) in `dim`
/// dimensions. 2D and 1D: 0.5 d0, which takes no more neighbours into a dense packing than
/// 0.1 d0 would (the second shell of a hexagonal layer is at sqrt(3) d0) and needs far fewer
/// rebuilds in a fluidised bed. 3D: 0.3 d0, since a close-packed crystal has its second
/// shell at sqrt(2) d0, inside 1.5 d0: 0.5 d0 would list 18 neighbours per bead for 12
/// contacts, and the longer list cost more than the rarer rebuilds saved (a fluidised
/// 200-bead box: 8.0 against 8.8 ns per particle-step; a 718-bead box of four layers: 4.5%
/// of a whole run). The skin changes no result: the pairs in contact, and the order in
/// which their forces are summed, do not depend on it.
constexpr double md_automatic_skin(int dim, double d0) { return (dim == 3 ? 0.3 : 0.5) * d0; }

} // namespace vibrobed

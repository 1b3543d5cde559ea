#pragma once
// Soft-sphere molecular dynamics of the vibrated bed (paper section II.A): contact forces and
// torques from a plug-in contact law (contact/contact_law.hpp: the paper's linear
// spring-dashpot or Hertz, frictionless or with a Coulomb tangential spring) between beads
// and with the walls and the plate (partners of infinite mass of the same law), gravity,
// Gear-5 or velocity-Verlet time stepping of positions and spins, and a Verlet neighbour
// list built from a cell list, so that the cost per step is O(N).
//
// What is fixed for a run is in MdParams; everything that evolves is in MdState, a plain
// aggregate (checkpoints, the Python binding and tests save, restore and compare it).
//
// Threads (OpenMP) share the force loop, the integrator and the neighbour search, and the
// results are the same to the bit for any number of them: every floating-point sum has an
// order fixed by the bead order alone. A bead's acceleration is gravity plus its pair
// contributions in the order of the pair list, then its wall contributions in face order;
// the contact energy is summed over fixed blocks of beads (md_energy_block), the block sums
// in block order. md_engine.cpp ("Threads") describes how the sweep keeps that order.
//
// Beads are stored in the order of the neighbour grid's cells (MdOptions::reorder_interval),
// MdState::order mapping storage to input order; snapshot(), diameters() and every other
// output are in input order.
#include "vibrobed/contact/contact_model.hpp"
#include "vibrobed/core/cancel.hpp"
#include "vibrobed/core/periodic_domain.hpp"
#include "vibrobed/md/cell_list.hpp"
#include "vibrobed/md/md_options.hpp"
#include "vibrobed/observe/engine.hpp"
#include "vibrobed/scenario/initial_state.hpp"
#include "vibrobed/scenario/scenario.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace vibrobed {

/// The automatic MD time step [s] (md.timestep = 0): t_c,min/50 (md_min_contact_time), and
/// for Hertz-Mindlin friction 50 steps of the faster tangential oscillation as well,
/// t_c,min/(50 omega_t/omega_n) (md_tangential_frequency_ratio).
/// initial_speed_bound [m/s] as for md_speed_bound (it matters only for Hertz).
[[nodiscard]] double md_automatic_timestep(const Scenario& scenario, double initial_speed_bound);

/// The MD time step [s]: options.timestep (or md_automatic_timestep when 0) reduced to the
/// nearest divisor of sample_interval [s], so samples fall exactly on steps.
/// initial_speed_bound [m/s] as for md_speed_bound (it matters only for Hertz).
double md_resolve_timestep(const Scenario& scenario, const MdOptions& options,
                           double sample_interval, double initial_speed_bound = 0.0);

/// The bound md_speed_bound needs from an initial state: max |v| + sqrt(2 g z_top) [m/s].
template <int Dim>
double initial_speed_bound(const ParticleState<Dim>& init, double gravity);

/// Wall faces of the MD engine, as bit positions in MdState::wall_contact: 2k and 2k + 1 are
/// the walls at x_k = 0 and x_k = L_k (k < Dim - 1; L_k the box's width or depth),
/// 2 (Dim - 1) the plate, 2 (Dim - 1) + 1 the lid. A cylinder's curved wall uses face 0 (it
/// has no flat side faces).
template <int Dim> inline constexpr int md_wall_faces = 2 * Dim;

/// Beads per block of the contact-energy sum (the sum is the block sums in block order; a
/// bed of at most this many beads sums in pair order, then wall order).
inline constexpr std::size_t md_energy_block = 64;

/// Everything fixed for a run. Per-bead arrays are in input order.
template <int Dim> struct MdParams {
    Scenario scenario;
    MdOptions options;
    MdContactModel contact;
    std::size_t n = 0;
    double dt = 0.0; ///< time step [s]
    std::vector<double> diameter, radius, mass, inv_mass, inertia, inv_inertia; ///< per bead
    /// Per bead: its coefficients against every wall and the plate.
    std::vector<ContactCoefficients> wall;
    PeriodicDomain<Dim> domain;
    double skin = 0.0;              ///< Verlet skin [m]
    double rebuild_threshold = 0.0; ///< skin / (2 sqrt(Dim)) [m], per coordinate
    double rot_sin = 0.0, rot_cos = 1.0; ///< sin, cos of omega dt (plate recurrence)
    /// Spins change (the law has torques); otherwise they keep their initial values.
    bool integrate_spin = false;
};

/// Everything that evolves. Beads are stored in the order `order` says (storage position k
/// holds input bead order[k]); flat arrays hold the bead at storage position k at
/// [k * Dim + c] (positions) and [k * S + c] (spins, S = spin_components<Dim>).
template <int Dim> struct MdState {
    std::uint64_t step = 0;
    /// Gear-5: r[k] = dt^k/k! d^k x/dt^k predicted for the next step (the state at time() is
    /// recovered by the inverse predictor). Verlet: r[0] = x, r[1] = v; r[2], r[3] scratch.
    std::array<std::vector<double>, 6> r;
    /// Spins. Integrated with Gear-5: w[k] = dt^(k+1)/(k+1)! d^(k+1) phi/dt^(k+1), predicted
    /// (w[0] = dt omega); with Verlet: w[0] = omega, w[1], w[2] scratch. Not integrated (no
    /// torques): w[0] = omega, constant, and w[1..4] empty.
    std::array<std::vector<double>, 5> w;
    /// Accelerations [m/s^2] and angular accelerations [1/s^2] of the last force evaluation.
    std::vector<double> acc, ang_acc;
    /// The plate's sin and cos of omega t at step plate_step (exact rotation recurrence).
    double plate_sin = 0.0, plate_cos = 1.0;
    std::uint64_t plate_step = 0;
    /// Storage position -> input index of the bead (a permutation of 0..N-1; empty = the
    /// identity). Changed only at a neighbour-list build (MdOptions::reorder_interval).
    std::vector<std::uint32_t> order;
    /// Positions at the last neighbour-list build (flat).
    std::vector<double> reference;
    /// The neighbour list, a half list in compressed rows over storage positions: bead k's
    /// partners l > k, increasing, are pair_partner[pair_start[k] .. pair_start[k + 1]) (N + 1
    /// entries), pair q's periodic image is pair_image[q] (md/cell_list.hpp: image_shifts;
    /// separation r_k - r_l + shift). Pair q is "pair q" below.
    std::vector<std::uint32_t> pair_start, pair_partner;
    std::vector<std::uint8_t> pair_image;
    /// Per pair: in contact at the last force evaluation; tangential spring [m] (friction)
    /// of bead k relative to l.
    std::vector<std::uint8_t> pair_contact;
    std::vector<Vec<Dim>> pair_spring;
    /// Per bead: bits of the faces (md_wall_faces) it touched; per bead and face the
    /// tangential spring [m] (friction).
    std::vector<std::uint8_t> wall_contact;
    std::vector<Vec<Dim>> wall_spring;
    std::uint64_t builds = 0;
    CollisionCounts collisions;
    double max_overlap = 0.0;     ///< largest penetration since the last reset [m]
    double elastic_energy = 0.0;  ///< energy in the contacts at the last evaluation [J]

    /// Every field, in order, as f(name, field): what a checkpoint saves and restores
    /// (io/checkpoint.hpp). A field added above must be added here.
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("step", s.step);
        f("r", s.r);
        f("w", s.w);
        f("acc", s.acc);
        f("ang_acc", s.ang_acc);
        f("plate_sin", s.plate_sin);
        f("plate_cos", s.plate_cos);
        f("plate_step", s.plate_step);
        f("order", s.order);
        f("reference", s.reference);
        f("pair_start", s.pair_start);
        f("pair_partner", s.pair_partner);
        f("pair_image", s.pair_image);
        f("pair_contact", s.pair_contact);
        f("pair_spring", s.pair_spring);
        f("wall_contact", s.wall_contact);
        f("wall_spring", s.wall_spring);
        f("builds", s.builds);
        f("collisions", s.collisions);
        f("max_overlap", s.max_overlap);
        f("elastic_energy", s.elastic_energy);
    }
};

template <int Dim> class MdEngine {
  public:
    static constexpr int dim = Dim;

    /// options.timestep must be > 0 (see md_resolve_timestep).
    MdEngine(const Scenario& scenario, const MdOptions& options, const ParticleState<Dim>& init);
    /// Resumes from a saved state (same scenario and options as the engine that produced it;
    /// options.threads may differ).
    MdEngine(const Scenario& scenario, const MdOptions& options, const ParticleState<Dim>& init,
             MdState<Dim> state);

    /// Steps until time() == round(t/dt) dt. Checks the cancellation token (if set) every
    /// 256 steps and throws Cancelled after a whole step.
    void advance_to(double t);
    /// One time step.
    void step();
    [[nodiscard]] double time() const { return static_cast<double>(state_.step) * params_.dt; }
    [[nodiscard]] double timestep() const { return params_.dt; }
    [[nodiscard]] std::uint64_t steps() const { return state_.step; }
    [[nodiscard]] Snapshot<Dim> snapshot() const;
    [[nodiscard]] EngineStats stats() const;
    [[nodiscard]] std::size_t size() const { return params_.n; }
    [[nodiscard]] std::uint64_t neighbour_list_builds() const { return state_.builds; }
    /// Threads the current neighbour list is split among (at most options.threads; fewer for
    /// small beds). Changes no result.
    [[nodiscard]] std::size_t threads() const { return part_.ranges; }
    /// Diameters [m] in input order (stable storage for views).
    [[nodiscard]] const std::vector<double>& diameters() const { return params_.diameter; }
    /// Restarts the record of the largest penetration (stats().max_overlap).
    void reset_peak_overlap() { state_.max_overlap = 0.0; }
    /// Watch this token in advance_to (nullptr: none).
    void set_cancel_token(const CancelToken* token) { cancel_ = token; }

    [[nodiscard]] const MdState<Dim>& state() const { return state_; }
    [[nodiscard]] const MdParams<Dim>& params() const { return params_; }

  private:
    static constexpr int S = spin_components<Dim>;
    /// What the integrator does with a bead once its acceleration is complete.
    enum class Finish { none, gear5, verlet };
    /// The state a force evaluation reads: flat positions, velocities * vscale and spins *
    /// vscale, the plate at height zp [m] moving at vp [m/s]; update: the contact histories
    /// advance by one time step.
    struct Motion {
        const double* pos;
        const double* vel;
        const double* spin;
        double vscale;
        double zp, vp;
        bool update;
    };
    /// Per-bead constants in storage order (params_ has them in input order).
    struct Beads {
        std::vector<double> diameter, radius, mass, inv_mass, inv_inertia;
        std::vector<ContactCoefficients> wall;
    };
    /// A pair's result kept for a bead whose sum waits for other threads' pairs.
    struct PairResult {
        Vec<Dim> force{};
        Spin<Dim> torque_i{}, torque_j{};
    };
    /// A deferred bead's wall forces [N] and torques [N m], per face touched in face order,
    /// kept until its pair sum is complete.
    struct WallResult {
        int count = 0;
        std::array<Vec<Dim>, md_wall_faces<Dim>> force{};
        std::array<Spin<Dim>, md_wall_faces<Dim>> torque{};
    };
    /// Where a bead's wall contributions go: added to its accelerations acc[0..Dim) and
    /// ang_acc[0..S) (nullptr without torques), or, with kept set, kept.
    struct WallSink {
        double* acc;
        double* ang_acc;
        WallResult* kept;
    };
    static constexpr std::uint32_t kNone = 0xffffffffu;
    /// How the beads are split among threads for the current neighbour list (md_engine.cpp,
    /// "Threads"): range t is [begin[t], begin[t + 1]). A bead that rows of another range
    /// touch is deferred: its sum is gathered from slots after a barrier.
    struct Partition {
        std::size_t ranges = 1;
        std::vector<std::size_t> begin;
        /// Per bead: its number among the deferred beads, or kNone.
        std::vector<std::uint32_t> deferred;
        /// Per bead: the slot of the first pair of its row when the row's results are kept
        /// (it belongs to or touches a deferred bead), or kNone.
        std::vector<std::uint32_t> row_slot;
        /// The deferred beads, range by range in bead order; range t's are
        /// deferred_beads[deferred_begin[t] .. deferred_begin[t + 1]).
        std::vector<std::size_t> deferred_begin;
        std::vector<std::uint32_t> deferred_beads;
        /// Deferred bead d's pairs (i, bead) with i < bead, in pair order: pair numbers
        /// lower_pair and slots lower_slot [lower_start[d] .. lower_start[d + 1]).
        std::vector<std::uint32_t> lower_start, lower_pair, lower_slot;
        std::size_t slots = 0;
        /// Per block of md_energy_block beads: one past the last bead its rows touch (at
        /// least the block's end, at most its range's end).
        std::vector<std::uint32_t> block_reach;
        /// Per pair of the neighbour list: its row (the bead i of pair (i, j)), so that the
        /// sweep's pair loop reads it instead of finding the row with a data-dependent branch.
        std::vector<std::uint32_t> pair_row;
        /// Per block: the beads that can touch a side wall, the cylinder wall, the lid or the
        /// plate before the list is next made (within a margin of about a skin of a face when
        /// it was made, half a skin more from the plate; make_wall_list says how much), and
        /// every deferred bead, in bead order:
        /// wall_beads[wall_start[b] .. wall_start[b + 1]). The others are not tested. Made
        /// at every neighbour-list build and whenever the plate has moved half a skin.
        std::vector<std::uint32_t> wall_start, wall_beads;
        /// The plate's height when the wall list was made [m].
        double wall_plate = 0.0;
    };
    /// What one range's sweep adds up (order-free: maxima and counts).
    struct alignas(64) RangeResult {
        double max_overlap = 0.0, max_displacement = 0.0;
        std::uint64_t new_pairs = 0, plate_hits = 0, wall_hits = 0;
    };

    template <class Law> void step_with(const Law& law);
    /// Force evaluation at m with the integrator's work F on each bead once its acceleration
    /// is complete; returns the largest |x_k - x_k,ref| over coordinates afterwards [m]
    /// (gear5, verlet).
    template <Finish F, class Law> double force_pass(const Law& law, const Motion& m);
    /// Phase 1 of range t: its pairs and walls, and the integrator's work on its beads that
    /// are not deferred.
    /// Split: the beads are split among threads (else range 0 is every bead, none deferred).
    template <Finish F, bool Split, class Law>
    void sweep_range(const Law& law, const Motion& m, std::size_t t, RangeResult& out);
    /// Phase 2 of range t: completes and finishes its deferred beads.
    template <Finish F, class Law>
    void finish_deferred(const Law& law, std::size_t t, RangeResult& out);
    /// The integrator's work on beads [b0, b1); returns their largest displacement [m].
    template <Finish F, class Law> double finish_beads(std::size_t b0, std::size_t b1);
    /// What the wall tests read, copied into locals once per sweep (so that the stores of
    /// the sweep do not make the compiler reload them for every bead): per-bead radii,
    /// inverse masses and inertias in storage order; the box.
    struct WallFrame {
        const double* radius;
        const double* inv_mass;
        const double* inv_inertia;
        /// Extents of the horizontal axes (width, depth) and the lid's height [m].
        std::array<double, (Dim > 1 ? Dim - 1 : 1)> L;
        double H;
        /// The cylinder's axis position (x = y = axis) and radius [m].
        double axis, R;
        bool walls, cylinder, plate, lid;
    };
    /// Bead k's contacts with the walls, the lid and the plate, in face order, into sink;
    /// returns the bits of the faces touched.
    template <class Law>
    [[gnu::always_inline]] inline std::uint8_t walls_of(const Law& law, const Motion& m,
                                                        const WallFrame& wf, std::size_t k,
                                                        double& elastic, double& max_overlap,
                                                        WallSink& sink);
    /// Bead k's contact with a wall face (unit normal from the wall to the bead, at the
    /// contact point: sign * e_axis for a flat face, the tangent plane's for the cylinder;
    /// the face moving with face_vz [m/s] along z): the force on the bead, its torque and
    /// the energy stored.
    template <class Law>
    ContactResult<Dim> wall_contact(const Law& law, const Motion& m, std::size_t k, int face,
                                    const Vec<Dim>& normal, double overlap, double face_vz);
    void build_neighbours();
    /// Permutes every per-bead array into cell order (MdOptions::reorder_interval) and the
    /// previous neighbour list's pairs with them (kept for the history hand-over).
    void reorder();
    /// Splits the beads among threads for the current list.
    void make_partition();
    /// The wall candidates of every block (Partition::wall_beads).
    void make_wall_list();
    /// Per-bead constants in storage order from params_ and state_.order.
    void make_beads();
    /// Plate height and velocity at step index k.
    void plate_at_step(std::uint64_t k, double& zp, double& vp);
    void check_state() const;
    /// Throws std::invalid_argument naming the first field of a restored state that does not
    /// fit this engine's N beads (array sizes, the neighbour list's rows, partners and
    /// images, the storage order), so that a damaged or foreign checkpoint is refused
    /// instead of being indexed out of bounds.
    void check_restored(const MdState<Dim>& s) const;

    MdParams<Dim> params_;
    MdState<Dim> state_;
    MdContactLaw law_;
    std::size_t threads_ = 1; ///< threads requested (options.threads resolved)
    Beads beads_;
    Partition part_;
    std::array<Vec<Dim>, image_codes<Dim>> shifts_{};
    std::vector<PairResult> slots_;
    std::vector<WallResult> deferred_walls_;
    std::vector<RangeResult> range_results_;
    std::vector<double> block_energy_;
    CellList<Dim> cells_; ///< scratch of the neighbour search
    /// Scratch: the previous list during a build.
    std::vector<std::uint32_t> old_start_, old_partner_;
    std::vector<std::uint8_t> old_contact_;
    std::vector<Vec<Dim>> old_spring_;
    const CancelToken* cancel_ = nullptr;
};

extern template class MdEngine<1>;
extern template class MdEngine<2>;
extern template class MdEngine<3>;

} // namespace vibrobed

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

/// The MD time step [s]: options.timestep (or t_c,min/50 when 0, md_min_contact_time) reduced
/// to the nearest divisor of sample_interval [s], so samples fall exactly on steps.
/// initial_speed_bound [m/s] as for md_speed_bound (it matters only for Hertz).
double md_resolve_timestep(const Scenario& scenario, const MdOptions& options,
                           double sample_interval, double initial_speed_bound = 0.0);

/// The bound md_speed_bound needs from an initial state: max |v| + sqrt(2 g z_top) [m/s].
template <int Dim>
double initial_speed_bound(const ParticleState<Dim>& init, double gravity);

/// Wall faces of the MD engine, as bit positions in MdState::wall_contact: 2k and 2k + 1 are
/// the walls at x_k = 0 and x_k = L_k (k < Dim - 1), 2 (Dim - 1) the plate, 2 (Dim - 1) + 1
/// the lid.
template <int Dim> inline constexpr int md_wall_faces = 2 * Dim;

/// Everything fixed for a run.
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

/// Everything that evolves. Flat arrays hold bead i's components at [i * Dim + c] (positions)
/// and [i * S + c] (spins, S = spin_components<Dim>).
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
    /// Positions at the last neighbour-list build (flat) and the list, sorted by (i, j).
    std::vector<double> reference;
    std::vector<NeighbourPair<Dim>> pairs;
    /// Per pair: in contact at the last force evaluation; tangential spring [m] (friction).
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
        f("reference", s.reference);
        f("pairs", s.pairs);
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
    /// Resumes from a saved state (same scenario and options as the engine that produced it).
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
    /// Diameters [m] in input order (stable storage for views).
    [[nodiscard]] const std::vector<double>& diameters() const { return params_.diameter; }
    /// Restarts the record of the largest penetration (stats().max_overlap).
    void reset_peak_overlap() { state_.max_overlap = 0.0; }
    /// Watch this token in advance_to (nullptr: none).
    void set_cancel_token(const CancelToken* token) { cancel_ = token; }

    [[nodiscard]] const MdState<Dim>& state() const { return state_; }
    [[nodiscard]] const MdParams<Dim>& params() const { return params_; }

  private:
    void step_impl();
    template <class Law> void step_with(const Law& law);
    /// Largest |x_k - x_k,ref| over coordinates since the last neighbour-list build [m].
    [[nodiscard]] double max_displacement(const double* pos) const;
    void build_neighbours();
    /// Fills acc and ang_acc for positions pos, velocities vel * vscale and spins
    /// spin * vscale (flat arrays), the plate at height zp [m] moving at vp [m/s]; update:
    /// the contact histories advance by one time step.
    template <class Law>
    void compute_forces(const Law& law, double zp, double vp, const double* pos,
                        const double* vel, const double* spin, double vscale, bool update);
    /// Adds the force and torque of bead i's contact with a wall face (inward normal
    /// sign * e_axis, the face moving with face_vz [m/s] along z) and returns its bit.
    template <class Law>
    std::uint8_t wall_contact(const Law& law, std::size_t i, int face, int axis, double sign,
                              double overlap, double face_vz, const double* vel,
                              const double* spin, double vscale, bool update, double& elastic,
                              double& max_overlap);
    /// Plate height and velocity at step index k.
    void plate_at_step(std::uint64_t k, double& zp, double& vp);
    void check_state() const;

    MdParams<Dim> params_;
    MdState<Dim> state_;
    MdContactLaw law_;
    CellList<Dim> cells_;                     ///< scratch of the neighbour search
    std::vector<Vec<Dim>> search_positions_;  ///< scratch
    const CancelToken* cancel_ = nullptr;
};

extern template class MdEngine<1>;
extern template class MdEngine<2>;
extern template class MdEngine<3>;

} // namespace vibrobed

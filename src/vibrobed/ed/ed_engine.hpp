#pragma once
// Event-driven hard-sphere dynamics of the vibrated bed (paper section II.B): Lubachevsky's
// scheme (J. Comput. Phys. 94, 255 (1991)) with gravity and the sinusoidal plate.
//
// * Every bead keeps (local time, position and velocity at that time, collision counter)
//   and is advanced only when it takes part in an event (delayed update). Free flight is
//   ballistic under gravity (ed/kinematics.hpp); spins are constant between collisions.
// * Every bead owns one entry in a tournament-tree priority queue (ed/event_queue.hpp): the
//   earlier of its next cell crossing and its best "interaction" (pair, wall, lid, plate).
//   A pair event whose partner's counter changed since the prediction is stale and makes
//   the bead predict again.
// * A cell grid (ed/cell_grid.hpp) at least one diameter wide limits pair predictions to
//   adjacent cells; a cell crossing changes no velocity, so it invalidates nobody and only
//   the newly adjacent slab of cells is examined: the cost of an event is O(1), independent
//   of N.
// * Collisions follow a CollisionRule (contact/collision_rule.hpp): smooth (the paper's),
//   rough with a constant tangential restitution, or Walton's rule with friction; the same
//   rule for pairs, walls and the moving plate (plate times from ed/plate_root.hpp). TC model
//   (Luding & McNamara 1998): a collision within t_c of either bead's previous collision is
//   elastic and smooth. Resting speed: a plate collision leaves the bead with a relative
//   speed of at least EdOptions::resting_speed, so a bead at rest on the plate hops at a
//   bounded rate instead of hanging the engine (docs/ed.md).
//
// What is fixed for a run is in EdParams; everything that evolves is in EdState, a plain
// aggregate (the queue's tree is rebuilt from the events in it).
#include "vibrobed/contact/collision_rule.hpp"
#include "vibrobed/core/cancel.hpp"
#include "vibrobed/core/periodic_domain.hpp"
#include "vibrobed/ed/cell_grid.hpp"
#include "vibrobed/ed/ed_options.hpp"
#include "vibrobed/ed/event_queue.hpp"
#include "vibrobed/observe/engine.hpp"
#include "vibrobed/scenario/initial_state.hpp"
#include "vibrobed/scenario/scenario.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace vibrobed {

/// The collision rules of a scenario for ED: bead-bead (epsilon, mu, beta0) and
/// bead-wall/plate (epsilon_w, mu_w, beta0_w): Walton's rule when mu > 0, the constant beta
/// when mu = 0 and beta0 != -1, smooth otherwise. Throws the first of
/// EdOptions::problems (e.g. mu > 0 with beta0 = -1, for which Walton's rule is smooth).
struct EdCollisionRules {
    CollisionRule pair, wall;
};
EdCollisionRules ed_collision_rules(const Scenario& scenario, const EdOptions& options);

/// One bead's hot state: 64 bytes in 2D, aligned to one cache line (a pair prediction
/// reads all of it).
template <int Dim> struct alignas(Dim == 2 ? 64 : alignof(double)) EdBead {
    Vec<Dim> pos;              ///< position at local time t [m]
    Vec<Dim> vel;              ///< velocity at local time t [m/s]
    double t = 0.0;            ///< local time [s]
    double radius = 0.0;       ///< [m]
    std::uint64_t counter = 0; ///< collisions so far (stamps)
    std::int32_t next = -1;    ///< cell list links
    std::int32_t prev = -1;
    /// The fields for checkpoints (io/checkpoint.hpp).
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("pos", s.pos);
        f("vel", s.vel);
        f("t", s.t);
        f("radius", s.radius);
        f("counter", s.counter);
        f("next", s.next);
        f("prev", s.prev);
    }
};

static_assert(sizeof(EdBead<2>) == 64, "a 2D bead is one cache line");

/// A bead's bookkeeping besides its flight: its cell, its last collision partner, the time
/// of its last collision and its mass. Every event the bead takes part in reads most of it
/// (its cell for the prediction, the rest in a collision), so it is kept in one cache line
/// rather than in six arrays.
template <int Dim> struct alignas(64) EdBeadAux {
    std::array<int, Dim> cell_coords{}; ///< coordinates of the bead's cell
    std::int32_t cell_of = -1;          ///< flat index of the bead's cell
    /// Last collision partner (-1 after a wall or plate collision) and that partner's
    /// counter just after their collision.
    std::int32_t last_partner = -1;
    std::uint64_t last_partner_stamp = 0;
    /// Time of the last collision [s] (TC model).
    double t_last = -std::numeric_limits<double>::infinity();
    double mass = 0.0; ///< [kg]
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("cell_coords", s.cell_coords);
        f("cell_of", s.cell_of);
        f("last_partner", s.last_partner);
        f("last_partner_stamp", s.last_partner_stamp);
        f("t_last", s.t_last);
        f("mass", s.mass);
    }
};
static_assert(sizeof(EdBeadAux<2>) == 64 && sizeof(EdBeadAux<3>) == 64,
              "a bead's bookkeeping is one cache line");

/// Event counters of the ED engine.
struct EdCounters {
    std::uint64_t pair = 0, wall = 0, plate = 0, cell = 0, recheck = 0, stale = 0;
    std::uint64_t tc_firings = 0, resting_bounces = 0;
    [[nodiscard]] std::uint64_t events() const { return pair + wall + plate + cell + recheck + stale; }
    /// The fields for checkpoints (io/checkpoint.hpp).
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("pair", s.pair);
        f("wall", s.wall);
        f("plate", s.plate);
        f("cell", s.cell);
        f("recheck", s.recheck);
        f("stale", s.stale);
        f("tc_firings", s.tc_firings);
        f("resting_bounces", s.resting_bounces);
    }
};

/// Everything fixed for a run.
template <int Dim> struct EdParams {
    Scenario scenario;
    EdOptions options;
    EdCollisionRules rules;
    double g = 0.0, amplitude = 0.0, omega = 0.0;
    double t_c = 0.0;       ///< TC-model time [s]
    double tc_min_dt = 0.0; ///< lower end of the TC window [s]
    double v_rest = 0.0;    ///< resting speed [m/s]
    /// Horizontal extent L_k [m] of axis k < Dim - 1 (the box's width and depth; 2R, the
    /// bounding box, for a cylinder); H [m], the lid height or vertical period.
    std::array<double, (Dim > 1 ? Dim - 1 : 1)> extent{};
    double height = 0.0;
    /// A vertical cylinder (3D): its curved wall of radius R [m] around the axis
    /// x = y = cylinder_axis [m] replaces the flat side walls.
    bool cylinder = false;
    double cylinder_radius = 0.0, cylinder_axis = 0.0;
    /// Per horizontal cell column (flat index c_x + n_x c_y): the cylinder wall can be
    /// reached from it (some point of the column is at least R - r_max from the axis).
    std::vector<std::uint8_t> wall_column;
    double period = 1.0;    ///< plate period 1/f, or 1 s for a resting plate [s]
    bool use_tc = false, has_plate = true, has_lid = false, moving_plate = false;
    bool periodic_sides = false, periodic_vertical = false;
    bool any_periodic = false; ///< some axis of the cell grid is periodic
    double max_radius = 0.0;
    double inertia_factor = 0.4; ///< q: I = q m r^2
    int plate_rows = 0;     ///< rows 0..plate_rows-1 can touch the plate
    ed::CellGrid<Dim> grid;
    PeriodicDomain<Dim> domain;
    /// Flat-index offset of each of the 3^Dim neighbour cells of an interior cell.
    std::array<std::int32_t, Dim == 1 ? 3 : Dim == 2 ? 9 : 27> neighbour_delta{};
    /// The same offsets restricted to the slab `off[axis] == dir` entered by a crossing,
    /// index 2 axis + (dir > 0), in the order of neighbour_delta.
    std::array<std::array<std::int32_t, Dim == 1 ? 1 : Dim == 2 ? 3 : 9>, 2 * Dim> slab_delta{};
    std::uint64_t reorder_interval = 0; ///< events between reorders (0 = never)
    std::vector<double> diameter;       ///< [m], input order
};

/// Everything that evolves. Per-bead arrays are in storage order (beads are re-sorted by
/// cell from time to time); original[k] is the input index of stored bead k.
template <int Dim> struct EdState {
    double time = 0.0; ///< [s]
    std::vector<EdBead<Dim>> beads;
    std::vector<Spin<Dim>> spin;       ///< angular velocities [1/s]
    std::vector<EdBeadAux<Dim>> aux;   ///< cell, last partner, TC time and mass of each bead
    std::vector<std::int32_t> head;    ///< first bead of each cell's list
    std::vector<ed::BeadEvents> events; ///< each bead's two predicted events
    std::vector<std::int32_t> original;
    std::uint64_t next_reorder = 0;    ///< event count of the next reorder (0 = never)
    CollisionCounts collisions;
    EdCounters counters;
    double max_overlap = 0.0;
    std::int32_t overflow_max = 0, overflow_now = 0;
    /// Events and time at the start of the current window of the resting-pile detector.
    std::uint64_t window_events = 0;
    double window_time = 0.0;

    /// Every field, in order, as f(name, field): what a checkpoint saves and restores
    /// (io/checkpoint.hpp). A field added above must be added here. The event queue's tree
    /// is not a field: it is a function of the events alone (ties go to the
    /// smaller index), rebuilt exactly on restore.
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("time", s.time);
        f("beads", s.beads);
        f("spin", s.spin);
        f("aux", s.aux);
        f("head", s.head);
        f("events", s.events);
        f("original", s.original);
        f("next_reorder", s.next_reorder);
        f("collisions", s.collisions);
        f("counters", s.counters);
        f("max_overlap", s.max_overlap);
        f("overflow_max", s.overflow_max);
        f("overflow_now", s.overflow_now);
        f("window_events", s.window_events);
        f("window_time", s.window_time);
    }
};

template <int Dim> class EdEngine {
  public:
    static constexpr int dim = Dim;

    /// The state init refers to time 0. Throws InputError for unusable input (sizes,
    /// overlapping beads, beads below the plate or outside the box, periodic axes narrower
    /// than three diameters, the TC model without contact.contact_time > 0, friction with a
    /// smooth tangential restitution).
    EdEngine(const Scenario& scenario, const EdOptions& options, const ParticleState<Dim>& init);
    /// Resumes from a saved state (same scenario, options and initial diameters).
    EdEngine(const Scenario& scenario, const EdOptions& options, const ParticleState<Dim>& init,
             EdState<Dim> state);

    /// Processes every event with time <= t [s], then sets time() = t exactly. Beads are
    /// not moved: snapshot() computes their state at time() by free flight from each bead's
    /// local time, so sampling never perturbs the event sequence. Throws SimulationError
    /// when the safety net EdOptions::max_events_per_bead_per_cycle trips, when the beads
    /// come to rest on each other (a static pile) or the state becomes non-finite, and
    /// Cancelled (after a whole event) when the cancellation token is set. t >= time().
    void advance_to(double t);
    /// Current time [s].
    [[nodiscard]] double time() const { return state_.time; }
    /// Positions, velocities, spins, diameters, masses at time(); plate height and velocity.
    [[nodiscard]] Snapshot<Dim> snapshot() const;
    /// Collisions, largest overlap, and the counters listed in docs/ed.md (`extra`, in a
    /// fixed order: events_pair, events_wall, events_plate, events_cell, events_recheck,
    /// events_stale, events_total, tc_model_firings, tc_model_fraction,
    /// resting_speed_bounces, grid_cells, grid_top [m], overflow_beads_max).
    [[nodiscard]] EngineStats stats() const;
    [[nodiscard]] std::size_t size() const { return state_.beads.size(); }
    /// Total events processed (stale ones included).
    [[nodiscard]] std::uint64_t events() const { return state_.counters.events(); }
    /// The resting speed in use [m/s] (EdOptions::resting_speed resolved).
    [[nodiscard]] double resting_speed() const { return params_.v_rest; }
    /// The cell grid in use.
    [[nodiscard]] const ed::CellGrid<Dim>& grid() const { return params_.grid; }
    /// Diameters [m] in input order (stable storage for views).
    [[nodiscard]] const std::vector<double>& diameters() const { return params_.diameter; }
    /// Watch this token in advance_to (nullptr: none).
    void set_cancel_token(const CancelToken* token) { cancel_ = token; }

    [[nodiscard]] const EdState<Dim>& state() const { return state_; }
    [[nodiscard]] const EdParams<Dim>& params() const { return params_; }

  private:
    using Bead = EdBead<Dim>;
    // Construction, in order.
    void set_physics(const Scenario& s, const EdOptions& o, const ParticleState<Dim>& init);
    void build_grid(const ParticleState<Dim>& init);
    void load_beads(const ParticleState<Dim>& init);
    void check_initial_state() const;
    /// Throws std::invalid_argument naming the first field of a restored state that does not
    /// fit n beads on this grid (array sizes, cell lists and links, cells, partners, events,
    /// the storage order), so that a damaged or foreign checkpoint is refused instead of
    /// being indexed out of bounds.
    void check_restored(const EdState<Dim>& s, std::size_t n) const;
    void compute_neighbour_offsets();
    void rebuild_queue();

    void advance_bead(std::int32_t i, double t);
    void predict(std::int32_t i, double t);
    /// Bead i's events predicted at t [s], not yet scheduled in the queue.
    void predict_events(std::int32_t i, double t);
    void predict_after_crossing(std::int32_t i, double t, int axis, int dir);
    [[nodiscard]] ed::Event crossing_event(std::int32_t i, double t) const;
    /// Best pair event of bead i (state ri, vi at t) with the beads of the neighbour cells
    /// whose offset along `axis` is `dir` (axis < 0: all 3^Dim cells).
    void pair_candidates(std::int32_t i, double t, const Vec<Dim>& ri, const Vec<Dim>& vi,
                         int axis, int dir, ed::Event& best) const;
    void boundary_candidates(std::int32_t i, double t, const Vec<Dim>& ri, const Vec<Dim>& vi,
                             double horizon, ed::Event& best) const;
    void schedule(std::int32_t i);
    void collide_pair(std::int32_t i, std::int32_t j, double t);
    /// Face index of the cylinder's curved wall in Wall events (the flat faces are
    /// 0 .. 2 Dim - 1, as in cross()).
    static constexpr int kCylinderFace = 2 * Dim;
    void collide_wall(std::int32_t i, int face, double t);
    /// The cylinder's curved wall (kCylinderFace): reflection with the inward normal at the
    /// contact point, then at least kCylinderMinInwardSpeed |v_h| radially inward.
    void collide_cylinder(std::int32_t i);
    /// Smallest radial speed towards the axis [relative to |v_h|] after a cylinder
    /// collision: a bead reflected at grazing incidence (or sent along the wall by a pair
    /// collision) would otherwise leave with a radial velocity lost in rounding, outward or
    /// zero, and its next wall time would be 0 again or miss the circle. 1e-6 |v_h| keeps the
    /// chord's quadratic well conditioned (positions on the wall carry a relative error of
    /// about 1e-16, i.e. sin psi of 1e-8); it changes the energy by at most 1e-12 of the
    /// bead's horizontal kinetic energy, and only at grazing incidence.
    static constexpr double kCylinderMinInwardSpeed = 1e-6;
    void collide_plate(std::int32_t i, double t);
    /// Applies rule between bead i and an infinite-mass partner moving with wall_velocity
    /// along the unit normal n (from the wall to the bead).
    bool collide_with_wall(std::int32_t i, const CollisionRule& rule, const Vec<Dim>& n,
                           const Vec<Dim>& wall_velocity, double min_separation_speed);
    void cross(std::int32_t i, int face, double t);
    void cell_insert(std::int32_t i, std::int32_t cell);
    void cell_remove(std::int32_t i);
    [[nodiscard]] bool tc_elastic(std::int32_t i, double t) const;
    /// Bead i collided less than the TC window's lower end ago (ed.tc_min_interval t_c): a
    /// jam of beads in lasting contact, not a binary collision.
    [[nodiscard]] bool tc_jam(std::int32_t i, double t) const;
    /// The rule of a collision: a constant tangential restitution is smooth in a jam.
    [[nodiscard]] static CollisionRule rule_for(const CollisionRule& rule, bool jam);
    void reorder(double t);
    /// Asks for huge pages for the large per-bead and per-cell arrays (core/huge_pages.hpp).
    void advise_huge_pages() const;
    /// Throws SimulationError when the recent event rate shows beads resting on each other.
    void check_event_rate(double t);
    /// Beads are re-sorted by cell every kReorderEventsPerBead * N events when
    /// N >= kReorderMinBeads (memory locality; see reorder()).
    static constexpr std::size_t kReorderMinBeads = 512;
    static constexpr std::uint64_t kReorderEventsPerBead = 50;
    /// Throws SimulationError if bead i's state is not finite.
    void check_finite(std::int32_t i) const;

    /// Bead i's last collision partner and its stamp (see EdState::last_partner).
    struct LastPartner {
        std::int32_t j;
        std::uint64_t stamp;
    };
    /// Scans the beads of a cell's list, starting with bead `first` (-1: empty; image shift
    /// `shift` [m]), for pair events of bead i, keeping the earliest in (best_time, best_j,
    /// best_stamp).
    template <bool Shifted>
    void scan_cell(std::int32_t i, double t, const Vec<Dim>& ri, const Vec<Dim>& vi,
                   std::int32_t first, const Vec<Dim>& shift, const LastPartner& last,
                   double& best_time, std::int32_t& best_j, std::uint64_t& best_stamp) const;

    /// From this many beads on, the event loop prefetches the records of the queue's likely
    /// next bead (EventQueue::likely_next) while it processes the current event: worth it
    /// once the beads' records leave the caches (docs/ed.md, "Eighth pass").
    static constexpr std::size_t kLookaheadMinBeads = 32768;
    /// Grids of at most this many cells keep slots_ (16 bytes per cell: 1 MiB).
    static constexpr std::size_t kMaxSlotCells = 65536;
    /// Empties every cell (state_.head and slots_).
    void clear_cells();
    /// Sets every cell's slots from its list (empty for grids above kMaxSlotCells).
    void rebuild_slots();

    EdParams<Dim> params_;
    EdState<Dim> state_;
    ed::EventQueue queue_; ///< index over state_.events (rebuilt on restore)
    /// The first beads of every cell's list (derived from state_.head and the beads' links,
    /// rebuilt on restore), for grids of at most kMaxSlotCells cells (else empty): the
    /// interior pair search reads them without walking the lists.
    std::vector<ed::CellSlots> slots_;
    const CancelToken* cancel_ = nullptr;
};

extern template class EdEngine<1>;
extern template class EdEngine<2>;
extern template class EdEngine<3>;

} // namespace vibrobed

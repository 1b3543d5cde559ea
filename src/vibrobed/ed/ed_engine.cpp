#include "vibrobed/ed/ed_engine.hpp"

#include "vibrobed/contact/contact_model.hpp"
#include "vibrobed/core/assert.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/huge_pages.hpp"
#include "vibrobed/ed/cylinder.hpp"
#include "vibrobed/ed/kinematics.hpp"
#include "vibrobed/ed/pair_batch.hpp"
#include "vibrobed/ed/plate_root.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <type_traits>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace vibrobed {

using ed::Event;
using ed::EventKind;
using ed::never;

namespace {

constexpr int pow3(int d) { return d == 0 ? 1 : 3 * pow3(d - 1); }

/// The 3^Dim cell offsets {-1, 0, 1}^Dim, first axis fastest.
template <int Dim> constexpr std::array<std::array<int, Dim>, pow3(Dim)> neighbour_offsets() {
    std::array<std::array<int, Dim>, pow3(Dim)> out{};
    for (int m = 0; m < pow3(Dim); ++m) {
        int r = m;
        for (int k = 0; k < Dim; ++k) {
            out[m][k] = r % 3 - 1;
            r /= 3;
        }
    }
    return out;
}

/// Largest number of cells the grid may have: memory stays O(N) (docs/ed.md).
std::int64_t max_cells(std::size_t n) {
    return std::max<std::int64_t>(65536, 16 * static_cast<std::int64_t>(n));
}

/// Keeps the earlier of best and a candidate event.
void offer(Event& best, double time, EventKind kind, std::int32_t i, std::int32_t j) {
    if (time < best.time) {
        best.time = time;
        best.kind = kind;
        best.i = i;
        best.j = j;
    }
}

/// Events between two checks of the cancellation token and of the event rate.
constexpr std::uint64_t kCheckEvents = 4096;
/// Resting-pile detector: over a window of at least kWindowEvents events and
/// kWindowEventsPerBead events per bead, more than kPileEventsPerBeadPerCycle events per bead
/// per plate cycle (per second without a moving plate) means beads rest on each other. A
/// fluidised bed has tens (the paper's bed: 16 per bead per cycle); a collapsing static pile
/// has ever more in ever less time.
constexpr std::uint64_t kWindowEvents = std::uint64_t{1} << 22;
constexpr std::uint64_t kWindowEventsPerBead = 200;
constexpr double kPileEventsPerBeadPerCycle = 1e4;

} // namespace

EdCollisionRules ed_collision_rules(const Scenario& s, const EdOptions& o) {
    // The options were validated (EdOptions::problems): mu > 0 comes with beta0 > -1.
    auto make = [](double eps, double mu, double beta0) {
        CollisionRule c;
        c.restitution = eps;
        c.friction = mu;
        c.tangential_restitution = beta0;
        if (mu > 0.0) c.tangential = TangentialRule::walton;
        else if (beta0 != -1.0) c.tangential = TangentialRule::constant;
        return c;
    };
    for (const auto& e : o.problems(s.contact, true)) throw e;
    return {make(s.contact.restitution, s.contact.friction, o.tangential_restitution),
            make(s.contact.wall_restitution, s.contact.wall_friction_value(),
                 o.wall_tangential_restitution_value())};
}

template <int Dim>
EdEngine<Dim>::EdEngine(const Scenario& s, const EdOptions& o, const ParticleState<Dim>& init)
    : EdEngine(s, o, init, EdState<Dim>{}) {}

template <int Dim>
EdEngine<Dim>::EdEngine(const Scenario& s, const EdOptions& o, const ParticleState<Dim>& init,
                        EdState<Dim> restored) {
    set_physics(s, o, init);
    build_grid(init);
    compute_neighbour_offsets();
    const std::size_t n = init.size();
    params_.reorder_interval = n >= kReorderMinBeads ? kReorderEventsPerBead * n : 0;
    if (!restored.beads.empty()) {
        check_restored(restored, n);
        state_ = std::move(restored);
        rebuild_slots();
        rebuild_queue();
        advise_huge_pages();
        return;
    }
    load_beads(init);
    check_initial_state();
    state_.original.resize(n);
    for (std::size_t i = 0; i < n; ++i) state_.original[i] = static_cast<std::int32_t>(i);
    reorder(0.0);
    advise_huge_pages();
}

template <int Dim> void EdEngine<Dim>::advise_huge_pages() const {
    // The arrays keep their storage from here on (a reorder permutes them in place, the
    // cells and the queue are refilled at the same size), so this is done once.
    vibrobed::advise_huge_pages(state_.beads);
    vibrobed::advise_huge_pages(state_.aux);
    vibrobed::advise_huge_pages(state_.events);
    vibrobed::advise_huge_pages(state_.head);
    vibrobed::advise_huge_pages(slots_);
    const auto [tree, bytes] = queue_.storage();
    vibrobed::advise_huge_pages(tree, bytes);
}

template <int Dim>
void EdEngine<Dim>::set_physics(const Scenario& s, const EdOptions& o,
                                const ParticleState<Dim>& init) {
    EdParams<Dim>& p = params_;
    p.scenario = s;
    p.options = o;
    const std::size_t n = init.size();
    if (n == 0) throw InputError("particles.count", "0", "the ED engine needs at least one bead");
    if (init.velocity.size() != n || init.diameter.size() != n || init.mass.size() != n)
        throw std::invalid_argument(fmt::format(
            "EdEngine: {} positions but {} velocities, {} diameters, {} masses", n,
            init.velocity.size(), init.diameter.size(), init.mass.size()));
    if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 2))
        throw InputError("particles.count", fmt::format("{}", n), "too many beads for the ED engine");
    p.rules = ed_collision_rules(s, o);
    p.t_c = s.contact.contact_time;
    if (p.t_c == 0.0 && s.contact.model == NormalLaw::hertz && s.contact.youngs_modulus) {
        // Hertz beads given by E and nu: the TC time is their contact time at the reference
        // speed (a d0-d0 collision).
        const MdContactModel m = make_md_contact_model(s);
        p.t_c = md_contact_time(m, m.reference_reduced_mass, m.reference_effective_radius,
                                s.contact.reference_speed);
    }
    p.use_tc = o.tc_model;
    if (p.use_tc && !(p.t_c > 0.0 && std::isfinite(p.t_c)))
        throw InputError("contact.contact_time", fmt::format("{}", p.t_c),
                         "ed.tc_model = true needs the TC-model time t_c > 0 [s] (or set "
                         "ed.tc_model = false)");
    p.tc_min_dt = std::min(o.tc_min_interval,
                           0.9 * std::min(s.contact.restitution, s.contact.wall_restitution)) *
                  p.t_c;
    p.g = s.gravity;
    p.has_plate = s.box.has_plate();
    p.moving_plate = p.has_plate && s.drive.moving();
    p.amplitude = p.moving_plate ? s.drive.amplitude : 0.0;
    p.omega = p.moving_plate ? s.drive.angular_frequency() : 0.0;
    p.period = p.moving_plate ? 1.0 / s.drive.frequency : 1.0;
    p.has_lid = s.box.has_lid();
    p.periodic_sides = s.box.periodic_sides() && Dim > 1;
    p.periodic_vertical = s.box.periodic_vertical();
    for (int k = 0; k < Dim - 1; ++k) p.extent[k] = s.box.extent(k);
    p.height = s.box.height;
    p.cylinder = Dim == 3 && s.box.cylinder();
    p.cylinder_radius = s.box.radius;
    p.cylinder_axis = s.box.axis();
    p.inertia_factor = s.particles.inertia_factor;
    p.diameter = init.diameter;
    for (std::size_t i = 0; i < n; ++i) p.max_radius = std::max(p.max_radius, 0.5 * init.diameter[i]);
    // Resting speed (EdOptions::resting_speed).
    const double g_ref = p.g > 0.0 ? p.g : p.amplitude * p.omega * p.omega;
    p.v_rest = o.resting_speed;
    if (p.v_rest == 0.0 && g_ref > 0.0)
        p.v_rest = std::max(0.5 * g_ref * p.t_c, 1e-5 * std::sqrt(g_ref * 2.0 * p.max_radius));
}

template <int Dim> void EdEngine<Dim>::build_grid(const ParticleState<Dim>& init) {
    EdParams<Dim>& p = params_;
    auto& grid = p.grid;
    const std::size_t n = init.size();
    // Cells at least one largest diameter (plus a relative 1e-9 so that round-off in
    // positions at cell faces can never hide a partner two cells away).
    const double a = 2.0 * p.max_radius * (1.0 + 1e-9);
    std::int64_t horizontal_cells = 1;
    for (int k = 0; k < Dim - 1; ++k) {
        const double L = p.extent[k];
        int nk = static_cast<int>(std::min(std::floor(L / a), 1e6));
        if (p.periodic_sides && nk < 3)
            throw InputError(k == 0 ? "box.width" : "box.depth", fmt::format("{}", L),
                             fmt::format("periodic sides need at least three bead diameters "
                                         "({} m) in ED",
                                         3.0 * a));
        nk = std::max(nk, 1);
        grid.count[k] = nk;
        grid.origin[k] = 0.0;
        grid.size[k] = L / nk;
        grid.periodic[k] = p.periodic_sides;
        grid.period[k] = p.periodic_sides ? L : 0.0;
        horizontal_cells *= nk;
    }
    if constexpr (Dim == 3) {
        if (p.cylinder) {
            // The grid covers the bounding box [0, 2R]^2; cells outside the circle are never
            // entered. A column can see the wall if its farthest corner from the axis is at
            // least R - r_max from it (every bead's reach R - r_i is at least that).
            const int nx = grid.count[0], ny = grid.count[1];
            p.wall_column.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0);
            const double min_reach = (p.cylinder_radius - p.max_radius) * (1.0 - 1e-9);
            for (int cy = 0; cy < ny; ++cy)
                for (int cx = 0; cx < nx; ++cx) {
                    const double fx = std::max(std::abs(cx * grid.size[0] - p.cylinder_axis),
                                               std::abs((cx + 1) * grid.size[0] - p.cylinder_axis));
                    const double fy = std::max(std::abs(cy * grid.size[1] - p.cylinder_axis),
                                               std::abs((cy + 1) * grid.size[1] - p.cylinder_axis));
                    p.wall_column[static_cast<std::size_t>(cy * nx + cx)] =
                        std::hypot(fx, fy) >= min_reach ? 1 : 0;
                }
        }
    }
    constexpr int Z = Dim - 1;
    if (p.periodic_vertical) {
        const int nz = static_cast<int>(std::min(std::floor(p.height / a), 1e6));
        if (nz < 3)
            throw InputError("box.height", fmt::format("{}", p.height),
                             fmt::format("a periodic top and bottom need a height of at least "
                                         "three bead diameters ({} m) in ED",
                                         3.0 * a));
        grid.count[Z] = nz;
        grid.origin[Z] = 0.0;
        grid.size[Z] = p.height / nz;
        grid.periodic[Z] = true;
        grid.period[Z] = p.height;
    } else if (p.has_lid) {
        const double extent = p.height + p.amplitude;
        const std::int64_t max_rows = std::max<std::int64_t>(1, max_cells(n) / horizontal_cells);
        const int nz = static_cast<int>(
            std::clamp(std::floor(extent / a), 1.0, static_cast<double>(max_rows)));
        grid.count[Z] = nz;
        grid.origin[Z] = -p.amplitude;
        grid.size[Z] = extent / nz;
    } else {
        // Open top: regular rows up to grid_height above -A0, then the overflow row.
        double v_max = 0.0, z_top = -std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < n; ++i) {
            v_max = std::max(v_max, norm(init.velocity[i]));
            z_top = std::max(z_top, init.position[i].z() + 0.5 * init.diameter[i]);
        }
        double hg = p.options.grid_height;
        if (hg == 0.0) {
            const double v_launch =
                (1.0 + p.scenario.contact.wall_restitution) * p.amplitude * p.omega + v_max;
            const double flight = p.g > 0.0 ? v_launch * v_launch / (2.0 * p.g) : 1e300;
            hg = std::max(2.0 * (z_top + p.amplitude), 8.0 * a) + flight;
        }
        const std::int64_t max_rows = std::max<std::int64_t>(2, max_cells(n) / horizontal_cells);
        // At most max_rows rows in all; if the wanted height needs more, the regular rows
        // stop lower and the overflow row takes the rest.
        const double rows_wanted = std::max(1.0, std::floor(hg / a));
        const bool capped = rows_wanted > static_cast<double>(max_rows - 1);
        const int regular = capped ? static_cast<int>(max_rows - 1) : static_cast<int>(rows_wanted);
        grid.count[Z] = regular + 1;
        grid.origin[Z] = -p.amplitude;
        grid.size[Z] = capped ? a : std::max(a, hg / regular);
        grid.overflow_top = true;
    }
    if (p.has_plate) {
        // Rows whose lower face is below A0 + r_max can hold a bead touching the plate.
        const double reach = 2.0 * p.amplitude + p.max_radius;
        p.plate_rows = static_cast<int>(
            std::min(static_cast<double>(grid.count[Z]), std::floor(reach / grid.size[Z]) + 1.0));
    }
    for (int k = 0; k < Dim; ++k) {
        p.domain.periodic[k] = grid.periodic[k];
        p.domain.period[k] = grid.period[k];
        p.any_periodic = p.any_periodic || grid.periodic[k];
    }
}

template <int Dim> void EdEngine<Dim>::compute_neighbour_offsets() {
    EdParams<Dim>& p = params_;
    constexpr auto offsets = neighbour_offsets<Dim>();
    for (std::size_t m = 0; m < offsets.size(); ++m) {
        std::int32_t d = 0;
        std::int32_t stride = 1;
        for (int k = 0; k < Dim; ++k) {
            d += offsets[m][k] * stride;
            stride *= p.grid.count[k];
        }
        p.neighbour_delta[m] = d;
    }
    for (int axis = 0; axis < Dim; ++axis)
        for (int up = 0; up < 2; ++up) {
            int q = 0;
            for (std::size_t m = 0; m < offsets.size(); ++m)
                if (offsets[m][axis] == (up ? 1 : -1))
                    p.slab_delta[2 * axis + up][q++] = p.neighbour_delta[m];
        }
}

template <int Dim> void EdEngine<Dim>::load_beads(const ParticleState<Dim>& init) {
    const EdParams<Dim>& p = params_;
    EdState<Dim>& st = state_;
    const std::size_t n = init.size();
    st.beads.resize(n);
    st.aux.assign(n, EdBeadAux<Dim>{});
    for (std::size_t i = 0; i < n; ++i) st.aux[i].mass = init.mass[i];
    st.spin.assign(n, Spin<Dim>{});
    if (init.spin.size() == n) st.spin = init.spin;
    double d_sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double d = init.diameter[i];
        if (!(d > 0.0 && std::isfinite(d)))
            throw InputError(fmt::format("bead {}: diameter = {}: must be > 0 [m]", i, d));
        if (!(st.aux[i].mass > 0.0 && std::isfinite(st.aux[i].mass)))
            throw InputError(
                fmt::format("bead {}: mass = {}: must be > 0 [kg]", i, st.aux[i].mass));
        Bead& b = st.beads[i];
        b.pos = init.position[i];
        b.vel = init.velocity[i];
        b.radius = 0.5 * d;
        b.t = 0.0;
        for (int k = 0; k < Dim; ++k)
            if (!std::isfinite(b.pos[k]) || !std::isfinite(b.vel[k]))
                throw InputError(fmt::format("bead {}: non-finite position or velocity", i));
        d_sum += d;
    }
    const double d_mean = d_sum / static_cast<double>(n);
    // Positions: wrap periodic axes, check the boundaries.
    const double tol = 1e-9 * d_mean;
    for (std::size_t i = 0; i < n; ++i) {
        Bead& b = st.beads[i];
        b.pos = p.domain.wrap(b.pos);
        if (p.cylinder) {
            double rho = 0.0;
            if constexpr (Dim == 3)
                rho = std::hypot(b.pos[0] - p.cylinder_axis, b.pos[1] - p.cylinder_axis);
            if (rho > p.cylinder_radius - b.radius + tol)
                throw InputError(fmt::format(
                    "bead {}: at {} m from the cylinder's axis, beyond the wall (radius {} m, "
                    "cylinder radius {} m)",
                    i, rho, b.radius, p.cylinder_radius));
        } else if (!p.periodic_sides) {
            for (int k = 0; k < Dim - 1; ++k)
                if (b.pos[k] < b.radius - tol || b.pos[k] > p.extent[k] - b.radius + tol)
                    throw InputError(fmt::format(
                        "bead {}: x[{}] = {} m is not between the side walls (radius {} m, "
                        "extent {} m)",
                        i, k, b.pos[k], b.radius, p.extent[k]));
        }
        if (p.has_plate && b.pos.z() - b.radius < -tol) // z0(0) = 0
            throw InputError(fmt::format("bead {}: z = {} m is below the plate (radius {} m)", i,
                                         b.pos.z(), b.radius));
        if (p.has_lid && b.pos.z() + b.radius > p.height + tol)
            throw InputError(fmt::format("bead {}: z = {} m is above the lid at {} m", i,
                                         b.pos.z(), p.height));
    }
    constexpr int Z = Dim - 1;
    clear_cells();
    for (std::size_t i = 0; i < n; ++i) {
        const auto ii = static_cast<std::int32_t>(i);
        st.aux[i].cell_coords = p.grid.coords(st.beads[i].pos);
        cell_insert(ii, p.grid.flat(st.aux[i].cell_coords));
        if (p.grid.overflow_top && st.aux[i].cell_coords[Z] == p.grid.count[Z] - 1)
            ++st.overflow_now;
    }
    st.overflow_max = st.overflow_now;
}

template <int Dim> void EdEngine<Dim>::check_initial_state() const {
    // (Runs before reorder(), so bead k is still input bead k in the messages.)
    const auto& st = state_;
    const auto& grid = params_.grid;
    for (std::size_t i = 0; i < st.beads.size(); ++i) {
        params_.domain.for_each_neighbour_cell(
            st.aux[i].cell_coords, grid.count,
            [&](const std::array<int, Dim>& nc, const Vec<Dim>& shift) {
                for (std::int32_t j = st.head[grid.flat(nc)]; j != -1; j = st.beads[j].next) {
                    if (static_cast<std::size_t>(j) <= i) continue;
                    const Vec<Dim> dr = st.beads[i].pos - (st.beads[j].pos + shift);
                    const double sigma = st.beads[i].radius + st.beads[j].radius;
                    if (norm(dr) < sigma * (1.0 - 1e-9))
                        throw InputError(fmt::format(
                            "initial state: beads {} and {} overlap (distance {} m, sum of radii "
                            "{} m)",
                            i, j, norm(dr), sigma));
                }
            });
    }
}

template <int Dim>
void EdEngine<Dim>::check_restored(const EdState<Dim>& s, std::size_t n) const {
    const auto& p = params_;
    const auto cells = static_cast<std::size_t>(p.grid.cells());
    auto fail = [](const std::string& what) { throw std::invalid_argument("ED state: " + what); };
    auto sized = [&](const auto& v, const char* field, std::size_t want) {
        if (v.size() != want)
            fail(fmt::format("{} has {} entries where {} are expected", field, v.size(), want));
    };
    sized(s.beads, "beads", n);
    sized(s.spin, "spin", n);
    sized(s.aux, "aux", n);
    sized(s.events, "events", n);
    sized(s.original, "original", n);
    sized(s.head, "head", cells);
    const auto ni = static_cast<std::int64_t>(n);
    auto bead_or_none = [&](std::int32_t k) { return k >= -1 && k < ni; };
    for (const std::int32_t h : s.head)
        if (!bead_or_none(h)) fail(fmt::format("head holds bead {} of {}", h, n));
    std::vector<char> seen(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
        const auto& b = s.beads[k];
        if (!bead_or_none(b.next) || !bead_or_none(b.prev) || !bead_or_none(s.aux[k].last_partner))
            fail(fmt::format("bead {} links to a bead out of range", k));
        bool inside = true;
        for (int c = 0; c < Dim; ++c)
            inside = inside && s.aux[k].cell_coords[c] >= 0 &&
                     s.aux[k].cell_coords[c] < p.grid.count[c];
        if (!inside || s.aux[k].cell_of != p.grid.flat(s.aux[k].cell_coords))
            fail(fmt::format("bead {} is in no cell of the grid (cell_of, cell_coords)", k));
        const std::int32_t o = s.original[k];
        if (o < 0 || o >= ni || seen[static_cast<std::size_t>(o)])
            fail("original is not a permutation of the beads");
        seen[static_cast<std::size_t>(o)] = 1;
        for (const ed::Event* e : {&s.events[k].inter, &s.events[k].cross}) {
            bool ok = e->kind <= ed::EventKind::None && bead_or_none(e->i);
            if (e->kind == ed::EventKind::Pair) ok = ok && e->j >= 0 && e->j < ni;
            if (e->kind == ed::EventKind::Wall) ok = ok && e->j >= 0 && e->j <= kCylinderFace;
            if (e->kind == ed::EventKind::Cell) ok = ok && e->j >= 0 && e->j < 2 * Dim;
            if (!ok) fail(fmt::format("bead {} has an event out of range (inter, cross)", k));
        }
    }
}

template <int Dim> void EdEngine<Dim>::rebuild_queue() {
    const std::size_t n = state_.beads.size();
    queue_.reset(n);
    for (std::size_t k = 0; k < n; ++k) schedule(static_cast<std::int32_t>(k));
}

template <int Dim> void EdEngine<Dim>::reorder(double t) {
    // Store beads in cell order so that the beads of neighbouring cells are close in
    // memory (pair predictions read them), then predict every bead afresh at t. Done at
    // fixed event counts, so the run stays deterministic and independent of sampling.
    EdState<Dim>& st = state_;
    const std::size_t n = st.beads.size();
    std::vector<std::int32_t> order(n);
    for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<std::int32_t>(k);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::int32_t a, std::int32_t b) {
                         return st.aux[a].cell_of < st.aux[b].cell_of;
                     });
    std::vector<std::int32_t> new_index(n);
    for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::int32_t>(k);
    auto permute = [&](auto& v) {
        auto old = v;
        for (std::size_t k = 0; k < n; ++k) v[k] = old[order[k]];
    };
    permute(st.beads);
    permute(st.spin);
    permute(st.aux);
    permute(st.original);
    for (auto& a : st.aux)
        if (a.last_partner >= 0) a.last_partner = new_index[a.last_partner];
    clear_cells();
    for (std::size_t k = n; k-- > 0;) {
        const auto kk = static_cast<std::int32_t>(k);
        cell_insert(kk, params_.grid.flat(st.aux[k].cell_coords));
    }
    st.events.assign(n, ed::BeadEvents{});
    queue_.reset(n);
    for (std::size_t k = 0; k < n; ++k) predict(static_cast<std::int32_t>(k), t);
    st.next_reorder = params_.reorder_interval ? events() + params_.reorder_interval : 0;
}

template <int Dim> void EdEngine<Dim>::clear_cells() {
    const auto cells = static_cast<std::size_t>(params_.grid.cells());
    state_.head.assign(cells, -1);
    rebuild_slots();
}

template <int Dim> void EdEngine<Dim>::rebuild_slots() {
    const std::size_t cells = state_.head.size();
    slots_.assign(cells <= kMaxSlotCells ? cells : 0, ed::CellSlots{});
    for (std::size_t c = 0; c < slots_.size(); ++c) {
        std::int32_t j = state_.head[c];
        for (auto& slot : slots_[c].bead) {
            slot = j;
            if (j != -1) j = state_.beads[j].next;
        }
    }
}

template <int Dim> void EdEngine<Dim>::cell_insert(std::int32_t i, std::int32_t cell) {
    EdState<Dim>& st = state_;
    Bead& b = st.beads[i];
    b.prev = -1;
    b.next = st.head[cell];
    if (b.next != -1) st.beads[b.next].prev = i;
    st.head[cell] = i;
    st.aux[i].cell_of = cell;
    if (slots_.empty()) return;
    // The new head goes first; the slots keep the list's order.
    auto& s = slots_[static_cast<std::size_t>(cell)].bead;
    for (std::size_t k = s.size() - 1; k > 0; --k) s[k] = s[k - 1];
    s[0] = i;
}

template <int Dim> void EdEngine<Dim>::cell_remove(std::int32_t i) {
    EdState<Dim>& st = state_;
    Bead& b = st.beads[i];
    const std::int32_t cell = st.aux[i].cell_of;
    const std::int32_t after = b.next;
    if (b.prev != -1) st.beads[b.prev].next = b.next;
    else st.head[cell] = b.next;
    if (b.next != -1) st.beads[b.next].prev = b.prev;
    b.next = b.prev = -1;
    if (slots_.empty()) return;
    // The slots after i move up by one; the last takes the list's next bead (no walk along
    // the list: its beads are far apart in memory in a large system).
    auto& s = slots_[static_cast<std::size_t>(cell)].bead;
    constexpr std::size_t last = ed::kCellSlots - 1;
    for (std::size_t k = 0; k <= last; ++k) {
        if (s[k] != i) continue;
        const std::int32_t tail = s[last];
        for (std::size_t m = k; m < last; ++m) s[m] = s[m + 1];
        s[last] = k == last ? after : tail >= 0 ? st.beads[tail].next : -1;
        break;
    }
}

template <int Dim> void EdEngine<Dim>::advance_bead(std::int32_t i, double t) {
    Bead& b = state_.beads[i];
    const double tau = t - b.t;
    b.pos = ed::flight_position(b.pos, b.vel, params_.g, tau);
    b.vel = ed::flight_velocity(b.vel, params_.g, tau);
    b.t = t;
}

template <int Dim> Event EdEngine<Dim>::crossing_event(std::int32_t i, double t) const {
    const auto& grid = params_.grid;
    const double g = params_.g;
    const Bead& b = state_.beads[i];
    const double tau0 = t - b.t;
    const auto& c = state_.aux[i].cell_coords;
    // The earliest exit so far, in locals (an Event updated face by face costs a fifth more).
    double best = never;
    int face = -1;
    auto consider = [&](double tk, int f) {
        if (tk < best) {
            best = tk;
            face = f;
        }
    };
#if defined(__AVX2__) && defined(__FMA__)
    if (g == 0.0) {
        // Without gravity every axis is uniform motion: the Dim exit times at once, without
        // the branches on the random signs of the velocity (the same arithmetic as
        // linear_exit_time below, bit for bit: x = fma(v, tau, x0), (level - x) / v; with
        // g = 0 the flight height z + vz tau - 0 is that expression too).
        auto lanes = [](auto f) {
            return _mm256_set_pd(0.0, Dim > 2 ? f(2) : 0.0, Dim > 1 ? f(1) : 0.0, f(0));
        };
        const __m256d v = lanes([&](int k) { return b.vel[k]; });
        const __m256d x = _mm256_fmadd_pd(v, _mm256_set1_pd(tau0),
                                          lanes([&](int k) { return b.pos[k]; }));
        const __m256d lo = lanes([&](int k) { return grid.lower_face(k, c[k]); });
        const __m256d hi = lanes([&](int k) { return grid.upper_face(k, c[k]); });
        const __m256d zero = _mm256_setzero_pd();
        const __m256d inf = _mm256_set1_pd(ed::never);
        const __m256d up = _mm256_cmp_pd(v, zero, _CMP_GT_OQ);
        const __m256d down = _mm256_cmp_pd(v, zero, _CMP_LT_OQ);
        const __m256d tm = _mm256_div_pd(_mm256_sub_pd(_mm256_blendv_pd(lo, hi, up), x), v);
        const __m256d ahead = _mm256_blendv_pd(_mm256_cmp_pd(lo, x, _CMP_LT_OQ),
                                               _mm256_cmp_pd(hi, x, _CMP_GT_OQ), up);
        __m256d r = _mm256_blendv_pd(inf, _mm256_blendv_pd(zero, tm, ahead),
                                     _mm256_or_pd(up, down));
        r = _mm256_blendv_pd(r, inf,
                             _mm256_castsi256_pd(
                                 _mm256_set_epi64x(-1, Dim > 2 ? 0 : -1, Dim > 1 ? 0 : -1, 0)));
        // The earliest axis, ties to the first (as the strict comparisons below).
        const __m256d sw = _mm256_min_pd(r, _mm256_permute_pd(r, 0b0101));
        const __m256d mn = _mm256_min_pd(sw, _mm256_permute2f128_pd(sw, sw, 0x01));
        const double m = _mm256_cvtsd_f64(mn);
        Event e;
        if (m < never) {
            const int k = __builtin_ctz(
                static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(r, mn, _CMP_EQ_OQ))));
            e.time = t + m;
            e.kind = EventKind::Cell;
            e.i = i;
            e.j = 2 * k + (b.vel[k] > 0.0 ? 1 : 0);
        }
        return e;
    }
#endif
    for (int k = 0; k < Dim - 1; ++k) {
        const double x = b.pos[k] + b.vel[k] * tau0;
        const double v = b.vel[k];
        consider(ed::linear_exit_time(x, v, grid.lower_face(k, c[k]), grid.upper_face(k, c[k])),
                 2 * k + (v > 0.0 ? 1 : 0));
    }
    constexpr int Z = Dim - 1;
    const double z = ed::flight_height(b.pos.z(), b.vel.z(), g, tau0);
    const double vz = ed::flight_vertical_velocity(b.vel.z(), g, tau0);
    const double hi = grid.upper_face(Z, c[Z]);
    const double lo = grid.lower_face(Z, c[Z]);
    if (g == 0.0) {
        // Without gravity the vertical motion is uniform: linear_exit_time gives the same
        // times to the bit as rise_time and fall_time with g = 0 (sqrt(vz^2) = |vz|
        // exactly), without their square roots.
        consider(ed::linear_exit_time(z, vz, lo, hi), 2 * Z + (vz > 0.0 ? 1 : 0));
    } else {
        if (hi != never) consider(ed::rise_time(z, vz, g, hi), 2 * Z + 1);
        if (lo != -never) consider(ed::fall_time(z, vz, g, lo), 2 * Z);
    }
    Event e;
    if (face >= 0) {
        e.time = t + best;
        e.kind = EventKind::Cell;
        e.i = i;
        e.j = face;
    }
    return e;
}

template <int Dim>
template <bool Shifted>
[[gnu::always_inline]] inline void
EdEngine<Dim>::scan_cell(std::int32_t i, double t, const Vec<Dim>& ri, const Vec<Dim>& vi,
                         std::int32_t first, const Vec<Dim>& shift, const LastPartner& last,
                         double& best_time, std::int32_t& best_j,
                         std::uint64_t& best_stamp) const {
    const Bead* const bead = state_.beads.data();
    const double r_i = bead[i].radius;
    const std::int32_t last_j = last.j;
    const std::uint64_t last_stamp = last.stamp;
    const double g = params_.g;
    const bool periodic = params_.any_periodic;
    for (std::int32_t j = first; j != -1;) {
        const Bead& bj = bead[j];
        // Skip j if it is i's last collision partner and neither has changed course
        // since: their relative motion is uniform and they separate, so they cannot
        // meet again (rounding could otherwise report a spurious contact "now"). Across a
        // periodic axis they can, through another image: there the partner is skipped only
        // where it still touches (the image of the collision), below.
        const bool last_partner = j == last_j && bj.counter == last_stamp;
        if (j != i && (!last_partner || periodic)) {
            const double tau = t - bj.t;
            Vec<Dim> dr;
            Vec<Dim> dv;
            // Without a shift the "+ shift" is left out; adding +0.0 changes at most the
            // sign of a zero, which no pair time depends on.
            for (int k = 0; k < Dim - 1; ++k) {
                if constexpr (Shifted) dr[k] = ri[k] - (bj.pos[k] + bj.vel[k] * tau + shift[k]);
                else dr[k] = ri[k] - (bj.pos[k] + bj.vel[k] * tau);
                dv[k] = vi[k] - bj.vel[k];
            }
            if constexpr (Shifted)
                dr.z() = ri.z() -
                         (ed::flight_height(bj.pos.z(), bj.vel.z(), g, tau) + shift[Dim - 1]);
            else dr.z() = ri.z() - ed::flight_height(bj.pos.z(), bj.vel.z(), g, tau);
            dv.z() = vi.z() - ed::flight_vertical_velocity(bj.vel.z(), g, tau);
            const double sigma = r_i + bj.radius;
            const double tp = last_partner && norm2(dr) <= sigma * sigma * (1.0 + 1e-6)
                                  ? ed::never
                                  : ed::pair_collision_time_within(dr, dv, sigma, best_time - t);
            if (t + tp < best_time) {
                best_time = t + tp;
                best_j = j;
                best_stamp = bj.counter;
            }
        }
        j = bj.next;
    }
}

template <int Dim>
void EdEngine<Dim>::pair_candidates(std::int32_t i, double t, const Vec<Dim>& ri,
                                    const Vec<Dim>& vi, int axis, int dir, Event& best) const {
    const auto& p = params_;
    const auto& c = state_.aux[i].cell_coords;
    // The best candidate is kept in locals and written once at the end.
    double best_time = best.time;
    std::int32_t best_j = -1;
    std::uint64_t best_stamp = 0;
    // Interior cells (no neighbour across a grid edge) take the fast path: the neighbours
    // are flat + a precomputed offset list, with no image shift.
    bool interior = true;
    for (int k = 0; k < Dim; ++k) interior = interior && c[k] > 0 && c[k] < p.grid.count[k] - 1;
    const std::int32_t flat_i = state_.aux[i].cell_of;
    constexpr Vec<Dim> no_shift{};
    const LastPartner last{state_.aux[i].last_partner, state_.aux[i].last_partner_stamp};
    if (interior) {
        // Candidates in scan order: cells as in the offset list, each cell's beads in
        // list order, as in scan_cell. A grid of at most kMaxSlotCells cells has its
        // cells' first beads in slots_ (ed::CellSlots): they are taken without a branch on
        // how many a cell holds, and a cell with more beads than slots (rare: a crowded
        // cell, an open bed's overflow row) adds the rest of its list. A larger grid walks
        // the lists: its slots would not stay in the cache, and their extra memory traffic
        // costs more than the branches save (docs/ed.md, "Seventh pass").
        const ed::CellSlots* const slots = slots_.empty() ? nullptr : slots_.data();
        const std::int32_t* const head = state_.head.data();
        const Bead* const bead = state_.beads.data();
        auto scan_all = [&](const auto& deltas) {
            // i's last partner, unchanged since their collision, is left out (or, across a
            // periodic axis, given the touching test: the batch's flagged bead).
            const bool last_unchanged = last.j >= 0 && bead[last.j].counter == last.stamp;
            const bool periodic = p.any_periodic;
            const std::int32_t skip = last_unchanged && !periodic ? last.j : i;
            const std::int32_t flagged = last_unchanged && periodic ? last.j : -1;
            ed::PairBatch<Dim, Bead> batch(bead, t, ri, vi, bead[i].radius, p.g, best_time,
                                           flagged);
            if (slots) {
                for (const std::int32_t delta : deltas) {
                    const ed::CellSlots& cell = slots[flat_i + delta];
                    batch.add_cell(cell, i, skip);
                    const std::int32_t tail = cell.bead[ed::kCellSlots - 1];
                    if (tail >= 0) [[unlikely]] {
                        for (std::int32_t j = bead[tail].next; j != -1; j = bead[j].next)
                            if (j != i && j != skip) batch.add(j);
                    }
                }
            } else {
                // The first bead of every neighbour cell is looked up and its cache line
                // requested before any is read, so the memory latencies of the cells
                // overlap instead of adding up. (An empty cell prefetches bead 0: harmless,
                // and cheaper than a branch on the random emptiness of the cells.)
                std::array<std::int32_t, std::tuple_size_v<std::decay_t<decltype(deltas)>>> first;
                for (std::size_t m = 0; m < first.size(); ++m) {
                    first[m] = head[flat_i + deltas[m]];
                    __builtin_prefetch(bead + std::max(first[m], std::int32_t{0}));
                }
                for (const std::int32_t f : first)
                    for (std::int32_t j = f; j != -1; j = bead[j].next)
                        if (j != i && j != skip) batch.add(j);
            }
            batch.finish();
            if (batch.best_j() >= 0) {
                best_time = batch.best_time();
                best_j = batch.best_j();
                best_stamp = bead[best_j].counter;
            }
        };
        if (axis < 0) scan_all(p.neighbour_delta);
        else scan_all(p.slab_delta[2 * axis + (dir > 0 ? 1 : 0)]);
    } else if (!p.any_periodic) {
        // Edge cell of a grid without periodic axes (a bed): the neighbours are the 3^Dim
        // cells clipped to the grid, in the order of the general path below (first axis
        // fastest), and none needs an image shift.
        constexpr auto offsets = neighbour_offsets<Dim>();
        for (std::size_t m = 0; m < offsets.size(); ++m) {
            bool inside = axis < 0 || offsets[m][static_cast<std::size_t>(axis)] == dir;
            for (int k = 0; k < Dim; ++k) {
                const int x = c[k] + offsets[m][k];
                inside = inside && x >= 0 && x < p.grid.count[k];
            }
            if (!inside) continue;
            scan_cell<false>(i, t, ri, vi, state_.head[flat_i + p.neighbour_delta[m]], no_shift,
                             last, best_time, best_j, best_stamp);
        }
    } else {
        p.domain.for_each_neighbour_cell(
            c, p.grid.count,
            [&](const std::array<int, Dim>& nc, const Vec<Dim>& shift) {
                scan_cell<true>(i, t, ri, vi, state_.head[p.grid.flat(nc)], shift, last,
                                best_time, best_j, best_stamp);
            },
            axis, dir);
    }
    if (best_j >= 0) {
        best.time = best_time;
        best.kind = EventKind::Pair;
        best.i = i;
        best.j = best_j;
        best.stamp_j = best_stamp;
    }
}

template <int Dim>
[[gnu::always_inline]] inline void EdEngine<Dim>::boundary_candidates(std::int32_t i, double t, const Vec<Dim>& ri,
                                        const Vec<Dim>& vi, double horizon, Event& best) const {
    const auto& p = params_;
    const Bead& b = state_.beads[i];
    const auto& c = state_.aux[i].cell_coords;
    constexpr int Z = Dim - 1;
    if constexpr (Dim == 3) {
        if (p.cylinder) {
            if (p.wall_column[static_cast<std::size_t>(c[0] + p.grid.count[0] * c[1])]) {
                const double tw = ed::cylinder_wall_time(ri, vi, p.cylinder_axis,
                                                         p.cylinder_radius - b.radius);
                offer(best, t + tw, EventKind::Wall, i, kCylinderFace);
            }
        }
    }
    if (!p.periodic_sides && !p.cylinder) {
        for (int k = 0; k < Dim - 1; ++k) {
            const bool low = c[k] == 0;
            const bool high = c[k] == p.grid.count[k] - 1;
            if (!low && !high) continue;
            const double lo = low ? b.radius : -never;
            const double hi = high ? p.extent[k] - b.radius : never;
            const double tw = ed::linear_exit_time(ri[k], vi[k], lo, hi);
            offer(best, t + tw, EventKind::Wall, i, 2 * k + (vi[k] > 0.0 ? 1 : 0));
        }
    }
    if (p.has_lid && c[Z] == p.grid.count[Z] - 1)
        offer(best, t + ed::rise_time(ri.z(), vi.z(), p.g, p.height - b.radius), EventKind::Wall,
              i, 2 * Z + 1);
    if (p.has_plate && c[Z] < p.plate_rows) {
        const ed::PlateGap gap{b.pos.z(), b.vel.z(), b.t, b.radius, p.g, p.amplitude, p.omega};
        const double h = std::min(best.time, horizon);
        if (p.moving_plate) {
            // The search horizon is capped at one period; beyond it a Recheck event makes
            // the bead search again (a bead low in the bottom rows with nothing else to do).
            const double cap = t + p.period;
            const double tp = ed::plate_contact_time(gap, t, std::min(h, cap));
            if (tp != never) {
                if (tp < best.time || best.kind == EventKind::None) {
                    best.time = tp;
                    best.kind = EventKind::Plate;
                    best.i = i;
                    best.j = -1;
                }
            } else if (h > cap) {
                best.time = cap;
                best.kind = EventKind::Recheck;
                best.i = i;
                best.j = -1;
            }
        } else {
            offer(best, ed::plate_contact_time(gap, t, never), EventKind::Plate, i, -1);
        }
    }
}

template <int Dim> void EdEngine<Dim>::schedule(std::int32_t i) {
    queue_.update(static_cast<std::size_t>(i),
                  std::min(state_.events[i].inter.time, state_.events[i].cross.time));
}

template <int Dim> void EdEngine<Dim>::predict(std::int32_t i, double t) {
    predict_events(i, t);
    schedule(i);
}

template <int Dim> void EdEngine<Dim>::predict_events(std::int32_t i, double t) {
    const Bead& b = state_.beads[i];
    const double tau = t - b.t;
    const Vec<Dim> ri = ed::flight_position(b.pos, b.vel, params_.g, tau);
    const Vec<Dim> vi = ed::flight_velocity(b.vel, params_.g, tau);
    state_.events[i].cross = crossing_event(i, t);
    Event best;
    pair_candidates(i, t, ri, vi, -1, 0, best);
    boundary_candidates(i, t, ri, vi, state_.events[i].cross.time, best);
    state_.events[i].inter = best;
}

template <int Dim>
void EdEngine<Dim>::predict_after_crossing(std::int32_t i, double t, int axis, int dir) {
    // The course is unchanged, so the best interaction predicted before stays valid (or is
    // caught as stale later); only beads in the newly adjacent slab of cells are new.
    const Bead& b = state_.beads[i];
    const double tau = t - b.t;
    const Vec<Dim> ri = ed::flight_position(b.pos, b.vel, params_.g, tau);
    const Vec<Dim> vi = ed::flight_velocity(b.vel, params_.g, tau);
    state_.events[i].cross = crossing_event(i, t);
    Event best = state_.events[i].inter;
    if (best.kind == EventKind::Recheck) best = Event{};
    pair_candidates(i, t, ri, vi, axis, dir, best);
    boundary_candidates(i, t, ri, vi, state_.events[i].cross.time, best);
    state_.events[i].inter = best;
    schedule(i);
}

template <int Dim> bool EdEngine<Dim>::tc_elastic(std::int32_t i, double t) const {
    const double dt = t - state_.aux[i].t_last;
    return params_.use_tc && dt < params_.t_c && dt >= params_.tc_min_dt;
}

template <int Dim> bool EdEngine<Dim>::tc_jam(std::int32_t i, double t) const {
    return params_.use_tc && t - state_.aux[i].t_last < params_.tc_min_dt;
}

template <int Dim>
CollisionRule EdEngine<Dim>::rule_for(const CollisionRule& rule, bool jam) {
    // A constant beta has no Coulomb limit: in a jam (collisions closer than the TC window,
    // where the beads are in lasting contact) its tangential impulse stays finite as the
    // normal one goes to zero, and a bead between a wall and a neighbour then turns spin
    // into normal motion without end (an inelastic collapse the TC window never sees). Such
    // collisions are smooth; Walton's rule limits itself (|J_t| <= mu J_n) (docs/physics.md,
    // "The TC model").
    CollisionRule r = rule;
    if (jam && r.tangential == TangentialRule::constant) r.tangential = TangentialRule::smooth;
    return r;
}

template <int Dim> void EdEngine<Dim>::collide_pair(std::int32_t i, std::int32_t j, double t) {
    advance_bead(i, t);
    advance_bead(j, t);
    EdState<Dim>& st = state_;
    Bead& bi = st.beads[i];
    Bead& bj = st.beads[j];
    // Minimum image (both beads lie in the primary cell).
    const Vec<Dim> dr = params_.domain.minimum_image_near(bi.pos - bj.pos);
    const double dist = norm(dr);
    const double sigma = bi.radius + bj.radius;
    st.max_overlap = std::max(st.max_overlap, sigma - dist);
    const bool elastic = tc_elastic(i, t) || tc_elastic(j, t);
    if (elastic) ++st.counters.tc_firings;
    if (dist > 0.0) {
        const Vec<Dim> nrm = dr * (1.0 / dist);
        const double q = params_.inertia_factor;
        const double mi = st.aux[i].mass, mj = st.aux[j].mass;
        collide(rule_for(params_.rules.pair, tc_jam(i, t) || tc_jam(j, t)), elastic, nrm,
                CollisionBody<Dim>{&bi.vel, &st.spin[i], mi, 1.0 / mi,
                                   1.0 / (q * mi * bi.radius * bi.radius), bi.radius},
                CollisionBody<Dim>{&bj.vel, &st.spin[j], mj, 1.0 / mj,
                                   1.0 / (q * mj * bj.radius * bj.radius), bj.radius});
    }
    ++bi.counter;
    ++bj.counter;
    st.aux[i].t_last = t;
    st.aux[j].t_last = t;
    st.aux[i].last_partner = j;
    st.aux[j].last_partner = i;
    st.aux[i].last_partner_stamp = bj.counter;
    st.aux[j].last_partner_stamp = bi.counter;
    ++st.collisions.pair;
    check_finite(i);
    check_finite(j);
}

template <int Dim>
bool EdEngine<Dim>::collide_with_wall(std::int32_t i, const CollisionRule& rule,
                                      const Vec<Dim>& n, const Vec<Dim>& wall_velocity,
                                      double min_separation_speed) {
    EdState<Dim>& st = state_;
    Bead& b = st.beads[i];
    const double t = b.t;
    // A landing that the resting-speed rule decides (it would leave with less than
    // min_separation_speed) is not made elastic by the TC model: the rule already keeps the
    // bead from collapsing onto the plate, and an elastic (smooth) landing would drop its
    // friction. A bead resting or sliding on the plate hops about t_c, at the TC window's
    // edge, so which landings the TC model took depended on rounding.
    const double approach = -dot(b.vel - wall_velocity, n);
    const bool resting = min_separation_speed > 0.0 && rule.restitution * approach < min_separation_speed;
    const bool elastic = !resting && tc_elastic(i, t);
    if (elastic) ++st.counters.tc_firings;
    const double m = st.aux[i].mass;
    Vec<Dim> vw = wall_velocity;
    return collide(rule_for(rule, tc_jam(i, t)), elastic, n,
                   CollisionBody<Dim>{&b.vel, &st.spin[i], m, 1.0 / m,
                                      1.0 / (params_.inertia_factor * m * b.radius * b.radius),
                                      b.radius},
                   CollisionBody<Dim>{&vw, nullptr, 0.0, 0.0, 0.0, 0.0}, min_separation_speed);
}

template <int Dim> void EdEngine<Dim>::collide_cylinder(std::int32_t i) {
    EdState<Dim>& st = state_;
    const auto& p = params_;
    Bead& b = st.beads[i];
    if constexpr (Dim == 3) {
        const double x = b.pos[0] - p.cylinder_axis, y = b.pos[1] - p.cylinder_axis;
        const double rho = std::hypot(x, y);
        st.max_overlap = std::max(st.max_overlap, rho - (p.cylinder_radius - b.radius));
        if (!(rho > 0.0)) return;
        // The inward normal at the contact point (from the wall to the bead); the wall is a
        // partner of infinite mass at rest (contact/collision_rule.hpp).
        const Vec<3> n{{-x / rho, -y / rho, 0.0}};
        collide_with_wall(i, p.rules.wall, n, Vec<Dim>{}, 0.0);
        // At least kCylinderMinInwardSpeed |v_h| towards the axis (see the declaration).
        const double vh = std::hypot(b.vel[0], b.vel[1]);
        const double inward = b.vel[0] * n[0] + b.vel[1] * n[1];
        const double u_min = kCylinderMinInwardSpeed * vh;
        if (inward < u_min) {
            b.vel[0] += (u_min - inward) * n[0];
            b.vel[1] += (u_min - inward) * n[1];
        }
    } else {
        (void)i;
    }
}

template <int Dim> void EdEngine<Dim>::collide_wall(std::int32_t i, int face, double t) {
    advance_bead(i, t);
    EdState<Dim>& st = state_;
    const auto& p = params_;
    Bead& b = st.beads[i];
    if (face == kCylinderFace) {
        collide_cylinder(i);
    } else {
        const int k = face / 2;
        const bool upper = face % 2 == 1;
        double overlap = 0.0;
        if (k == Dim - 1) overlap = b.pos.z() + b.radius - p.height;
        else overlap = upper ? b.pos[k] + b.radius - p.extent[k] : b.radius - b.pos[k];
        st.max_overlap = std::max(st.max_overlap, overlap);
        Vec<Dim> n{};
        n[k] = upper ? -1.0 : 1.0;
        collide_with_wall(i, p.rules.wall, n, Vec<Dim>{}, 0.0);
    }
    ++b.counter;
    st.aux[i].t_last = t;
    st.aux[i].last_partner = -1;
    ++st.collisions.wall;
    check_finite(i);
}

template <int Dim> void EdEngine<Dim>::collide_plate(std::int32_t i, double t) {
    advance_bead(i, t);
    EdState<Dim>& st = state_;
    const auto& p = params_;
    Bead& b = st.beads[i];
    const double zp = p.moving_plate ? p.amplitude * std::sin(p.omega * t) : 0.0;
    const double vp = p.moving_plate ? p.amplitude * p.omega * std::cos(p.omega * t) : 0.0;
    st.max_overlap = std::max(st.max_overlap, zp + b.radius - b.pos.z());
    Vec<Dim> vw{};
    vw.z() = vp;
    if (collide_with_wall(i, p.rules.wall, unit_z<Dim>(), vw, p.v_rest))
        ++st.counters.resting_bounces;
    ++b.counter;
    st.aux[i].t_last = t;
    st.aux[i].last_partner = -1;
    ++st.collisions.plate;
    check_finite(i);
}

template <int Dim> void EdEngine<Dim>::cross(std::int32_t i, int face, double t) {
    EdState<Dim>& st = state_;
    const auto& grid = params_.grid;
    const int k = face / 2;
    const int dir = face % 2 == 1 ? 1 : -1;
    constexpr int Z = Dim - 1;
    auto& c = st.aux[i].cell_coords;
    const bool was_overflow = grid.overflow_top && c[Z] == grid.count[Z] - 1;
    cell_remove(i);
    c[k] += dir;
    if (c[k] < 0 || c[k] >= grid.count[k]) {
        VIBROBED_ASSERT(grid.periodic[k], "cell crossing through a non-periodic face");
        c[k] = c[k] < 0 ? c[k] + grid.count[k] : c[k] - grid.count[k];
        st.beads[i].pos[k] -= dir * grid.period[k];
    }
    cell_insert(i, grid.flat(c));
    if (grid.overflow_top) {
        const bool is_overflow = c[Z] == grid.count[Z] - 1;
        if (is_overflow && !was_overflow) st.overflow_max = std::max(st.overflow_max, ++st.overflow_now);
        if (!is_overflow && was_overflow) --st.overflow_now;
    }
    predict_after_crossing(i, t, k, dir);
}

template <int Dim> void EdEngine<Dim>::check_event_rate(double t) {
    EdState<Dim>& st = state_;
    const auto& p = params_;
    const std::uint64_t done = events();
    const std::uint64_t n = st.beads.size();
    const std::uint64_t window = std::max(kWindowEvents, kWindowEventsPerBead * n);
    if (done - st.window_events < window) return;
    const double per_bead = static_cast<double>(done - st.window_events) / static_cast<double>(n);
    const double cycles = (t - st.window_time) / p.period;
    const double rate = cycles > 0.0 ? per_bead / cycles : std::numeric_limits<double>::infinity();
    if (rate > kPileEventsPerBeadPerCycle)
        throw SimulationError(fmt::format(
            "ED: {:.3g} events per bead per {} between t = {:.6g} s and {:.6g} s: the beads are "
            "resting on each other (a static pile or a dense cluster: a bed near or below the "
            "onset of fluidisation, or one that a very violent drive presses into a layer on "
            "the plate; alpha = {:.3g}), which hard spheres with instantaneous "
            "collisions cannot represent; use the MD engine (engine = \"md\") for resting or "
            "dense beds",
            rate, p.moving_plate ? "plate cycle" : "second", st.window_time, t,
            p.scenario.drive.dimensionless_accel(p.scenario.gravity)));
    st.window_events = done;
    st.window_time = t;
}

template <int Dim> void EdEngine<Dim>::advance_to(double t) {
    EdState<Dim>& st = state_;
    const auto& p = params_;
    if (!(t >= st.time))
        throw std::invalid_argument(
            fmt::format("EdEngine::advance_to({}): time must not decrease (now {})", t, st.time));
    const double n = static_cast<double>(st.beads.size());
    const double limit_d = p.options.max_events_per_bead_per_cycle > 0.0
                               ? p.options.max_events_per_bead_per_cycle * n *
                                     (t / p.period + 1.0)
                               : std::numeric_limits<double>::infinity();
    const std::uint64_t limit = limit_d < 1.8e19 ? static_cast<std::uint64_t>(limit_d)
                                                 : std::numeric_limits<std::uint64_t>::max();
    std::uint64_t done = events();
    const std::size_t none = queue_.size();
    const bool lookahead = none >= kLookaheadMinBeads;
    while (true) {
        if (none == 0) break;
        const std::size_t top = queue_.top();
        const double te = queue_.top_time(); // = queue_.time(top), from the root's copy
        if (!(te <= t)) break;
        if (++done > limit)
            throw SimulationError(fmt::format(
                "ED: more than {} events per bead per {} at t = {} s ({} events for {} beads): "
                "the event rate ran away ({}); raise ed.max_events_per_bead_per_cycle only if "
                "the bed is fluidised",
                p.options.max_events_per_bead_per_cycle,
                p.moving_plate ? "plate cycle" : "second", te, done, st.beads.size(),
                p.use_tc ? "beads resting on each other or a dense cluster; use the MD engine"
                         : "inelastic collapse: enable ed.tc_model with contact.contact_time > 0"));
        if (done == st.next_reorder) {
            // Re-sort and re-predict at te; then take the (possibly new) earliest event.
            reorder(te);
            --done;
            continue;
        }
        if (done % kCheckEvents == 0) {
            if (p.options.max_events_per_bead_per_cycle > 0.0) check_event_rate(te);
            if (cancel_ && cancel_->requested()) {
                --done;
                throw Cancelled(cancel_->reason());
            }
        }
        if (lookahead) {
            // The next event's bead is most likely the queue's runner-up: its records are
            // requested now and arrive while this event is processed (prefetches only).
            const std::size_t r = queue_.likely_next();
            if (r < none) {
                __builtin_prefetch(&st.events[r]);
                __builtin_prefetch(&st.beads[r]);
                __builtin_prefetch(&st.aux[r]);
                __builtin_prefetch(queue_.leaf_address(r));
            }
        }
        const auto i = static_cast<std::int32_t>(top);
        if (st.events[i].cross.time <= st.events[i].inter.time) {
            ++st.counters.cell;
            cross(i, st.events[i].cross.j, te);
            continue;
        }
        const Event ev = st.events[i].inter;
        switch (ev.kind) {
        case EventKind::Pair:
            if (st.beads[ev.j].counter != ev.stamp_j) {
                ++st.counters.stale;
                predict(i, te);
            } else {
                ++st.counters.pair;
                collide_pair(i, ev.j, te);
                // Both beads' predictions first, then their queue entries in the same order:
                // the same as predicting and scheduling one after the other (a prediction
                // does not read the queue), but the two searches can overlap.
                predict_events(i, te);
                predict_events(ev.j, te);
                schedule(i);
                schedule(ev.j);
            }
            break;
        case EventKind::Wall:
            ++st.counters.wall;
            collide_wall(i, ev.j, te);
            predict(i, te);
            break;
        case EventKind::Plate:
            ++st.counters.plate;
            collide_plate(i, te);
            predict(i, te);
            break;
        default:
            ++st.counters.recheck;
            predict(i, te);
            break;
        }
    }
    st.time = t;
}

template <int Dim> void EdEngine<Dim>::check_finite(std::int32_t i) const {
    const Bead& b = state_.beads[i];
    for (int k = 0; k < Dim; ++k)
        if (!std::isfinite(b.pos[k]) || !std::isfinite(b.vel[k]))
            throw SimulationError(
                fmt::format("ED: bead {} has a non-finite state at t = {} s", i, b.t));
}

template <int Dim> Snapshot<Dim> EdEngine<Dim>::snapshot() const {
    const auto& st = state_;
    const auto& p = params_;
    Snapshot<Dim> s;
    const std::size_t n = st.beads.size();
    s.time = st.time;
    s.position.resize(n);
    s.velocity.resize(n);
    s.spin.resize(n);
    s.diameter.resize(n);
    s.mass.resize(n);
    s.inertia.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Bead& b = st.beads[i];
        const double tau = st.time - b.t;
        Vec<Dim> r = ed::flight_position(b.pos, b.vel, p.g, tau);
        for (int k = 0; k < Dim; ++k) {
            if (!p.grid.periodic[k]) continue;
            const double per = p.grid.period[k];
            if (r[k] >= per) r[k] -= per;
            else if (r[k] < 0.0) r[k] += per;
        }
        const auto o = static_cast<std::size_t>(st.original[i]);
        s.position[o] = r;
        s.velocity[o] = ed::flight_velocity(b.vel, p.g, tau);
        s.spin[o] = st.spin[i];
        s.diameter[o] = 2.0 * b.radius;
        s.mass[o] = st.aux[i].mass;
        s.inertia[o] = p.inertia_factor * st.aux[i].mass * b.radius * b.radius;
    }
    if (p.moving_plate) {
        s.plate_position = p.scenario.drive.position(st.time);
        s.plate_velocity = p.scenario.drive.velocity(st.time);
    }
    return s;
}

template <int Dim> EngineStats EdEngine<Dim>::stats() const {
    const auto& st = state_;
    const auto& p = params_;
    const auto& c = st.counters;
    EngineStats out;
    out.collisions = st.collisions;
    out.max_overlap = std::max(0.0, st.max_overlap);
    const auto total = static_cast<double>(st.collisions.total());
    const double tc_fraction = total > 0.0 ? static_cast<double>(c.tc_firings) / total : 0.0;
    const auto d = [](std::uint64_t x) { return static_cast<double>(x); };
    const auto& grid = p.grid;
    const double grid_top =
        grid.overflow_top ? grid.origin[Dim - 1] + (grid.count[Dim - 1] - 1) * grid.size[Dim - 1]
                          : grid.origin[Dim - 1] + grid.count[Dim - 1] * grid.size[Dim - 1];
    out.extra = {
        {"events_pair", d(c.pair)},
        {"events_wall", d(c.wall)},
        {"events_plate", d(c.plate)},
        {"events_cell", d(c.cell)},
        {"events_recheck", d(c.recheck)},
        {"events_stale", d(c.stale)},
        {"events_total", d(c.events())},
        {"tc_model_firings", d(c.tc_firings)},
        {"tc_model_fraction", tc_fraction},
        {"resting_speed_bounces", d(c.resting_bounces)},
        {"grid_cells", static_cast<double>(grid.cells())},
        {"grid_top", grid_top},
        {"overflow_beads_max", static_cast<double>(st.overflow_max)},
    };
    if (p.use_tc && total >= 100.0 && tc_fraction > p.options.tc_warning_fraction)
        out.warnings.push_back(fmt::format(
            "ED: the TC model made {:.3g}% of the collisions elastic (more than {:.3g}%): "
            "collisions are not well separated (t_ev/t_c small, dense or resting beads), "
            "outside the regime where event-driven results are trustworthy",
            100.0 * tc_fraction, 100.0 * p.options.tc_warning_fraction));
    if (grid.overflow_top &&
        st.overflow_max > std::max<std::int32_t>(16, static_cast<std::int32_t>(size() / 10)))
        out.warnings.push_back(fmt::format(
            "ED: up to {} beads were above the cell grid (top {:.3g} m) at once; raise "
            "ed.grid_height for speed",
            st.overflow_max, grid_top));
    return out;
}

template class EdEngine<1>;
template class EdEngine<2>;
template class EdEngine<3>;

} // namespace vibrobed

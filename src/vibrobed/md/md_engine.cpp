#include "vibrobed/md/md_engine.hpp"

#include "vibrobed/core/assert.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/fp_env.hpp"
#include "vibrobed/md/cylinder_wall.hpp"
#include "vibrobed/md/gear5.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

namespace vibrobed {

double md_resolve_timestep(const Scenario& s, const MdOptions& o, double sample_interval,
                           double initial_speed_bound) {
    const double requested =
        o.timestep > 0.0 ? o.timestep : md_min_contact_time(s, initial_speed_bound) / 50.0;
    if (!(sample_interval > 0.0)) return requested;
    const double steps = std::ceil(sample_interval / requested * (1.0 - 1e-12));
    return sample_interval / std::max(1.0, steps);
}

template <int Dim> double initial_speed_bound(const ParticleState<Dim>& init, double g) {
    double v = 0.0, z = 0.0;
    for (std::size_t i = 0; i < init.size(); ++i) {
        v = std::max(v, norm(init.velocity[i]));
        z = std::max(z, init.position[i].z());
    }
    return v + std::sqrt(2.0 * g * std::max(z, 0.0));
}

namespace {

constexpr std::uint64_t kCancelCheckSteps = 256;

/// The unit vector sign * e_axis: the inward normal of a flat wall or the plate.
template <int Dim> constexpr Vec<Dim> axis_normal(int axis, double sign) {
    Vec<Dim> n{};
    n[static_cast<std::size_t>(axis)] = sign;
    return n;
}

template <int Dim> constexpr int S = spin_components<Dim>;

/// Positions farther than this from the origin [m] mean a bead has left any physical
/// container; they are refused before they reach the neighbour search.
constexpr double kPositionLimit = 1e12;

} // namespace

template <int Dim>
MdEngine<Dim>::MdEngine(const Scenario& scenario, const MdOptions& options,
                        const ParticleState<Dim>& init)
    : MdEngine(scenario, options, init, MdState<Dim>{}) {}

template <int Dim>
MdEngine<Dim>::MdEngine(const Scenario& scenario, const MdOptions& options,
                        const ParticleState<Dim>& init, MdState<Dim> restored) {
    MdParams<Dim>& p = params_;
    p.scenario = scenario;
    p.options = options;
    p.contact = make_md_contact_model(scenario);
    law_ = p.contact.law();
    p.n = init.size();
    p.dt = options.timestep;
    if (!(p.dt > 0.0)) throw std::invalid_argument("MdEngine: options.timestep must be > 0");
    const std::size_t n = p.n;
    p.diameter = init.diameter;
    p.mass = init.mass;
    p.radius.resize(n);
    p.inv_mass.resize(n);
    p.inertia.resize(n);
    p.inv_inertia.resize(n);
    p.wall.resize(n);
    const double q = scenario.particles.inertia_factor;
    for (std::size_t i = 0; i < n; ++i) {
        p.radius[i] = 0.5 * p.diameter[i];
        p.inv_mass[i] = 1.0 / p.mass[i];
        p.inertia[i] = q * p.mass[i] * p.radius[i] * p.radius[i];
        p.inv_inertia[i] = 1.0 / p.inertia[i];
        p.wall[i] = p.contact.wall(p.mass[i], p.radius[i]);
    }
    for (int k = 0; k < Dim; ++k) {
        const bool vertical = (k == Dim - 1);
        p.domain.periodic[k] = vertical ? scenario.box.periodic_vertical()
                                        : scenario.box.periodic_sides();
        p.domain.period[k] = vertical ? scenario.box.height : scenario.box.extent(k);
    }
    p.skin = options.skin > 0.0 ? options.skin : 0.5 * scenario.particles.diameter;
    p.rebuild_threshold = 0.5 * p.skin / std::sqrt(static_cast<double>(Dim));
    const double w = scenario.drive.angular_frequency();
    p.rot_sin = std::sin(w * p.dt);
    p.rot_cos = std::cos(w * p.dt);
    p.integrate_spin = p.contact.frictional && Dim > 1;

    if (restored.r[0].size() == n * Dim) {
        state_ = std::move(restored);
        return;
    }
    // A fresh state from the initial positions, velocities and spins.
    MdState<Dim>& st = state_;
    const std::size_t nd = n * Dim;
    const bool gear = options.integrator == Integrator::gear5;
    for (auto& a : st.r) a.assign(nd, 0.0);
    st.acc.assign(nd, 0.0);
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < Dim; ++k) {
            st.r[0][i * Dim + k] = init.position[i][k];
            st.r[1][i * Dim + k] = init.velocity[i][k] * (gear ? p.dt : 1.0);
        }
    const std::size_t ns = n * S<Dim>;
    const bool spins_given = init.spin.size() == n;
    if (p.integrate_spin) {
        for (auto& a : st.w) a.assign(ns, 0.0);
        st.ang_acc.assign(ns, 0.0);
    } else {
        st.w[0].assign(ns, 0.0);
    }
    if (spins_given)
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < S<Dim>; ++c)
                st.w[0][i * S<Dim> + c] =
                    init.spin[i][c] * (p.integrate_spin && gear ? p.dt : 1.0);
    st.wall_contact.assign(n, 0);
    if (p.contact.frictional) st.wall_spring.assign(n * md_wall_faces<Dim>, Vec<Dim>{});
    build_neighbours();
    // Initial accelerations; contacts present at t = 0 are not counted as collisions and do
    // not advance the tangential springs.
    double zp = 0.0, vp = 0.0;
    plate_at_step(0, zp, vp);
    std::visit(
        [&](const auto& law) {
            compute_forces(law, zp, vp, st.r[0].data(), st.r[1].data(), st.w[0].data(),
                           gear ? 1.0 / p.dt : 1.0, false);
        },
        law_);
    st.collisions = {};
    if (gear) {
        for (std::size_t m = 0; m < nd; ++m) st.r[2][m] = 0.5 * p.dt * p.dt * st.acc[m];
        gear5_predict_all(st.r[0].data(), st.r[1].data(), st.r[2].data(), st.r[3].data(),
                          st.r[4].data(), st.r[5].data(), nd);
        if (p.integrate_spin) {
            for (std::size_t m = 0; m < ns; ++m) st.w[1][m] = 0.5 * p.dt * p.dt * st.ang_acc[m];
            // Predict the rates (the angle is not kept): the same Taylor shift as for r1..r5.
            for (std::size_t m = 0; m < ns; ++m) {
                const double a1 = st.w[0][m], a2 = st.w[1][m], a3 = st.w[2][m],
                             a4 = st.w[3][m], a5 = st.w[4][m];
                st.w[0][m] = a1 + 2.0 * a2 + 3.0 * a3 + 4.0 * a4 + 5.0 * a5;
                st.w[1][m] = a2 + 3.0 * a3 + 6.0 * a4 + 10.0 * a5;
                st.w[2][m] = a3 + 4.0 * a4 + 10.0 * a5;
                st.w[3][m] = a4 + 5.0 * a5;
            }
        }
    }
}

template <int Dim> void MdEngine<Dim>::plate_at_step(std::uint64_t k, double& zp, double& vp) {
    const auto& s = params_.scenario;
    if (!s.box.has_plate()) {
        zp = vp = 0.0;
        return;
    }
    MdState<Dim>& st = state_;
    const double w = s.drive.angular_frequency();
    // sin/cos by an exact rotation, resynchronised with std::sin/std::cos every 1024 steps
    // (and whenever steps are not taken in order).
    if (k % 1024 == 0 || k != st.plate_step + 1) {
        const double phase = w * (static_cast<double>(k) * params_.dt);
        st.plate_sin = std::sin(phase);
        st.plate_cos = std::cos(phase);
    } else {
        const double sn = st.plate_sin * params_.rot_cos + st.plate_cos * params_.rot_sin;
        const double cs = st.plate_cos * params_.rot_cos - st.plate_sin * params_.rot_sin;
        st.plate_sin = sn;
        st.plate_cos = cs;
    }
    st.plate_step = k;
    zp = s.drive.amplitude * st.plate_sin;
    vp = s.drive.amplitude * w * st.plate_cos;
}

template <int Dim> void MdEngine<Dim>::build_neighbours() {
    MdState<Dim>& st = state_;
    const auto& p = params_;
    const std::size_t n = p.n;
    // A non-finite or absurdly distant bead never reaches the cell search.
    for (std::size_t m = 0; m < n * Dim; ++m)
        if (!(std::abs(st.r[0][m]) < kPositionLimit))
            throw SimulationError(fmt::format(
                "MD: bead {} has coordinate {} = {} m (non-finite or beyond {:g} m) at t = {} s: "
                "the state ran away (a time step too long for the speeds, or an unphysical "
                "initial speed)",
                m / Dim, m % Dim, st.r[0][m], kPositionLimit, time()));
    // Wrap periodic coordinates into [0, period).
    for (int k = 0; k < Dim; ++k) {
        if (!p.domain.periodic[k]) continue;
        for (std::size_t i = 0; i < n; ++i) {
            double& x = st.r[0][i * Dim + k];
            x = p.domain.wrap(k, x);
        }
    }
    st.reference = st.r[0];
    search_positions_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < Dim; ++k) search_positions_[i][k] = st.r[0][i * Dim + k];
    // Keep the contact flags and springs of pairs that stay in the list (both lists sorted
    // by (i, j)): history survives rebuilds.
    std::vector<NeighbourPair<Dim>> old_pairs;
    old_pairs.swap(st.pairs);
    std::vector<std::uint8_t> old_flags;
    old_flags.swap(st.pair_contact);
    std::vector<Vec<Dim>> old_springs;
    old_springs.swap(st.pair_spring);
    cells_.find_pairs(search_positions_, p.diameter, p.skin, p.domain, st.pairs);
    st.pair_contact.assign(st.pairs.size(), 0);
    const bool springs = p.contact.frictional;
    if (springs) st.pair_spring.assign(st.pairs.size(), Vec<Dim>{});
    std::size_t o = 0;
    const auto key = [](const NeighbourPair<Dim>& q) {
        return (static_cast<std::uint64_t>(q.i) << 32) | q.j;
    };
    for (std::size_t q = 0; q < st.pairs.size() && o < old_pairs.size(); ++q) {
        while (o < old_pairs.size() && key(old_pairs[o]) < key(st.pairs[q])) ++o;
        if (o < old_pairs.size() && key(old_pairs[o]) == key(st.pairs[q])) {
            st.pair_contact[q] = old_flags[o];
            if (springs) st.pair_spring[q] = old_springs[o];
        }
    }
    ++st.builds;
    check_state();
}

template <int Dim>
template <class Law>
void MdEngine<Dim>::compute_forces(const Law& law, double zp, double vp, const double* pos,
                                   const double* vel, const double* spin, double vscale,
                                   bool update) {
    (void)law;
    MdState<Dim>& st = state_;
    const auto& p = params_;
    const std::size_t n = p.n;
    constexpr bool torque = Law::has_torque;
    constexpr bool history = Law::has_history;
    double* a = st.acc.data();
    double* alpha = torque ? st.ang_acc.data() : nullptr;
    // Start from gravity: 0 horizontally, -g vertically.
    for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < Dim - 1; ++k) a[i * Dim + k] = 0.0;
        a[i * Dim + Dim - 1] = -p.scenario.gravity;
    }
    if constexpr (torque) std::fill(st.ang_acc.begin(), st.ang_acc.end(), 0.0);
    const double dt = p.dt;
    auto spin_of = [&](std::size_t i) {
        Spin<Dim> w{};
        if constexpr (torque)
            for (int c = 0; c < S<Dim>; ++c) w[c] = spin[i * S<Dim> + c] * vscale;
        return w;
    };
    typename Law::template History<Dim> no_history{};
    double elastic = 0.0;
    double max_ov = st.max_overlap;
    std::uint64_t new_pair = 0;
    // Raw pointers in locals: the uint8_t stores of the contact flags may alias anything, and
    // would otherwise make the compiler reload every vector's data pointer after each one.
    const std::size_t np = st.pairs.size();
    const NeighbourPair<Dim>* const pairs = st.pairs.data();
    std::uint8_t* const in_contact = st.pair_contact.data();
    const double* const radius = p.radius.data();
    const double* const inv_mass = p.inv_mass.data();
    const double* const inv_inertia = p.inv_inertia.data();
    const ContactCoefficients pair_coefficients = p.contact.pair;
    for (std::size_t q = 0; q < np; ++q) {
        const auto& pr = pairs[q];
        const std::size_t i = pr.i, j = pr.j;
        Vec<Dim> dr;
        for (int k = 0; k < Dim; ++k) dr[k] = pos[i * Dim + k] - pos[j * Dim + k] + pr.shift[k];
        const double d2 = norm2(dr);
        const double sum = radius[i] + radius[j];
        if (d2 >= sum * sum) {
            in_contact[q] = 0;
            if constexpr (history) st.pair_spring[q] = Vec<Dim>{};
            continue;
        }
        const double r = std::sqrt(d2);
        ContactPoint<Dim> cp;
        cp.normal = dr * (1.0 / r);
        cp.overlap = sum - r;
        cp.lever_i = radius[i];
        cp.lever_j = radius[j];
        cp.reduced_mass = 1.0 / (inv_mass[i] + inv_mass[j]);
        if constexpr (std::is_same_v<typename Law::normal_model, HertzTsuji>)
            cp.effective_radius = radius[i] * radius[j] / sum;
        ContactMotion<Dim> cm;
        for (int k = 0; k < Dim; ++k) cm.dv[k] = (vel[i * Dim + k] - vel[j * Dim + k]) * vscale;
        if constexpr (torque) {
            cm.w_i = spin_of(i);
            cm.w_j = spin_of(j);
        }
        ContactResult<Dim> res;
        if constexpr (history) {
            TangentialSpring<Dim> h{st.pair_spring[q]};
            res = Law::evaluate(cp, cm, pair_coefficients, h, dt, update);
            st.pair_spring[q] = h.xi;
        } else {
            res = Law::evaluate(cp, cm, pair_coefficients, no_history, dt, update);
        }
        for (int k = 0; k < Dim; ++k) {
            a[i * Dim + k] += res.force[k] * inv_mass[i];
            a[j * Dim + k] -= res.force[k] * inv_mass[j];
        }
        if constexpr (torque)
            for (int c = 0; c < S<Dim>; ++c) {
                alpha[i * S<Dim> + c] += res.torque_i[c] * inv_inertia[i];
                alpha[j * S<Dim> + c] += res.torque_j[c] * inv_inertia[j];
            }
        elastic += res.energy;
        max_ov = std::max(max_ov, cp.overlap);
        new_pair += (in_contact[q] == 0);
        in_contact[q] = 1;
    }
    st.collisions.pair += new_pair;

    // Walls, lid and plate: partners of infinite mass, the same law with the bead's own wall
    // coefficients (wall_contact below). The tests here are the whole cost for beads that
    // touch nothing. Side walls: at x_k = 0 and x_k = L_k along every horizontal axis (the
    // box's width and depth), or, for a cylinder, the curved wall as the plane tangent at
    // the contact point (md/cylinder_wall.hpp) on face 0's bit (a cylinder has no flat side
    // faces).
    const auto& box = p.scenario.box;
    const bool plate = box.has_plate();
    const bool lid = box.has_lid();
    const bool cylinder = Dim == 3 && box.cylinder();
    const bool walls = !box.periodic_sides() && !cylinder;
    std::array<double, (Dim > 1 ? Dim - 1 : 1)> L{};
    for (int k = 0; k < Dim - 1; ++k) L[k] = box.extent(k);
    const double H = box.height;
    const double axis = box.axis(), R = box.radius;
    const auto plate_bit = static_cast<std::uint8_t>(1u << (2 * (Dim - 1)));
    std::uint8_t* const touching = st.wall_contact.data();
    std::uint64_t plate_hits = 0, wall_hits = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double ri = radius[i];
        std::uint8_t flags = 0;
        if (walls) {
            for (int k = 0; k < Dim - 1; ++k) {
                const double x = pos[i * Dim + k];
                if (x < ri)
                    flags |= wall_contact(law, i, 2 * k, axis_normal<Dim>(k, 1.0), ri - x, 0.0,
                                          vel, spin, vscale, update, elastic, max_ov);
                else if (x > L[k] - ri)
                    flags |= wall_contact(law, i, 2 * k + 1, axis_normal<Dim>(k, -1.0),
                                          x - (L[k] - ri), 0.0, vel, spin, vscale, update,
                                          elastic, max_ov);
            }
        }
        if constexpr (Dim == 3) {
            // A bead with rho^2 clearly below (R - r)^2 cannot touch the curved wall: the
            // square root (a fifth of a cylinder bed's step when taken for every bead) is
            // left to the beads near it, where cylinder_wall_contact decides exactly (the
            // margin 1e-12 keeps the decision, and so the results, those of the full test).
            const double dx = pos[i * 3] - axis, dy = pos[i * 3 + 1] - axis;
            const double inner = R - ri;
            if (cylinder && (inner <= 0.0 || dx * dx + dy * dy >= inner * inner * (1.0 - 1e-12))) {
                const Vec<3> r{{pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]}};
                const CylinderWallContact cw = cylinder_wall_contact(r, ri, axis, R);
                if (cw.overlap > 0.0)
                    flags |= wall_contact(law, i, 0, cw.normal, cw.overlap, 0.0, vel, spin,
                                          vscale, update, elastic, max_ov);
            }
        }
        const double z = pos[i * Dim + Dim - 1];
        if (plate && z - zp < ri)
            flags |= wall_contact(law, i, 2 * (Dim - 1), axis_normal<Dim>(Dim - 1, 1.0),
                                  ri - (z - zp), vp, vel, spin, vscale, update, elastic, max_ov);
        if (lid && z > H - ri)
            flags |= wall_contact(law, i, 2 * (Dim - 1) + 1, axis_normal<Dim>(Dim - 1, -1.0),
                                  z - (H - ri), 0.0, vel, spin, vscale, update, elastic, max_ov);
        const auto started = static_cast<std::uint8_t>(flags & ~touching[i]);
        if (started) {
            plate_hits += (started & plate_bit) ? 1 : 0;
            wall_hits += static_cast<std::uint64_t>(
                std::popcount(static_cast<unsigned>(started & ~plate_bit)));
        }
        touching[i] = flags;
    }
    st.collisions.plate += plate_hits;
    st.collisions.wall += wall_hits;
    st.elastic_energy = elastic;
    st.max_overlap = max_ov;
}

template <int Dim>
template <class Law>
std::uint8_t MdEngine<Dim>::wall_contact(const Law&, std::size_t i, int face,
                                         const Vec<Dim>& normal, double overlap, double face_vz,
                                         const double* vel, const double* spin, double vscale,
                                         bool update, double& elastic, double& max_overlap) {
    MdState<Dim>& st = state_;
    const auto& p = params_;
    constexpr bool torque = Law::has_torque;
    ContactPoint<Dim> cp;
    cp.normal = normal;
    cp.overlap = overlap;
    cp.lever_i = p.radius[i];
    cp.lever_j = 0.0;
    cp.reduced_mass = p.mass[i];
    cp.effective_radius = p.radius[i];
    ContactMotion<Dim> cm;
    for (int c = 0; c < Dim; ++c) cm.dv[c] = vel[i * Dim + c] * vscale;
    cm.dv[Dim - 1] -= face_vz;
    if constexpr (torque)
        for (int c = 0; c < S<Dim>; ++c) cm.w_i[c] = spin[i * S<Dim> + c] * vscale;
    ContactResult<Dim> res;
    if constexpr (Law::has_history) {
        Vec<Dim>& xi = st.wall_spring[i * md_wall_faces<Dim> + face];
        if (!(st.wall_contact[i] & (1u << face))) xi = Vec<Dim>{}; // a new contact
        TangentialSpring<Dim> h{xi};
        res = Law::evaluate(cp, cm, p.wall[i], h, p.dt, update);
        xi = h.xi;
    } else {
        NoHistory h;
        res = Law::evaluate(cp, cm, p.wall[i], h, p.dt, update);
    }
    double* a = st.acc.data();
    for (int c = 0; c < Dim; ++c) a[i * Dim + c] += res.force[c] * p.inv_mass[i];
    if constexpr (torque)
        for (int c = 0; c < S<Dim>; ++c)
            st.ang_acc[i * S<Dim> + c] += res.torque_i[c] * p.inv_inertia[i];
    elastic += res.energy;
    max_overlap = std::max(max_overlap, overlap);
    return static_cast<std::uint8_t>(1u << face);
}

template <int Dim> void MdEngine<Dim>::step() {
    const FlushDenormals ftz;
    step_impl();
}

template <int Dim> void MdEngine<Dim>::step_impl() {
    std::visit([&](const auto& law) { step_with(law); }, law_);
}

template <int Dim>
template <class Law>
void MdEngine<Dim>::step_with(const Law& law) {
    MdState<Dim>& st = state_;
    const auto& p = params_;
    const std::size_t nd = p.n * Dim;
    const std::size_t ns = p.n * S<Dim>;
    const double dt = p.dt;
    double zp = 0.0, vp = 0.0;
    plate_at_step(st.step + 1, zp, vp);
    double max_disp = 0.0;
    if (p.options.integrator == Integrator::gear5) {
        // st.r holds the prediction for this step: forces there, then correct and predict.
        compute_forces(law, zp, vp, st.r[0].data(), st.r[1].data(), st.w[0].data(), 1.0 / dt,
                       true);
        max_disp = gear5_correct_predict_all(st.r[0].data(), st.r[1].data(), st.r[2].data(),
                                             st.r[3].data(), st.r[4].data(), st.r[5].data(),
                                             st.acc.data(), dt, st.reference.data(), nd);
        if constexpr (Law::has_torque)
            gear5_correct_predict_rates(st.w[0].data(), st.w[1].data(), st.w[2].data(),
                                        st.w[3].data(), st.w[4].data(), st.ang_acc.data(), dt,
                                        ns);
    } else {
        double *x = st.r[0].data(), *v = st.r[1].data(), *vpred = st.r[2].data(),
               *aold = st.r[3].data();
        for (std::size_t m = 0; m < nd; ++m) {
            x[m] += v[m] * dt + 0.5 * st.acc[m] * dt * dt;
            vpred[m] = v[m] + st.acc[m] * dt;
            aold[m] = st.acc[m];
        }
        double* w = st.w[0].data();
        double* wpred = Law::has_torque ? st.w[1].data() : w;
        if constexpr (Law::has_torque) {
            double* alpha_old = st.w[2].data();
            for (std::size_t m = 0; m < ns; ++m) {
                wpred[m] = w[m] + st.ang_acc[m] * dt;
                alpha_old[m] = st.ang_acc[m];
            }
        }
        compute_forces(law, zp, vp, x, vpred, wpred, 1.0, true);
        for (std::size_t m = 0; m < nd; ++m) v[m] += 0.5 * (aold[m] + st.acc[m]) * dt;
        if constexpr (Law::has_torque) {
            const double* alpha_old = st.w[2].data();
            for (std::size_t m = 0; m < ns; ++m) w[m] += 0.5 * (alpha_old[m] + st.ang_acc[m]) * dt;
        }
        max_disp = max_displacement(x);
    }
    ++st.step;
    if (max_disp > p.rebuild_threshold) build_neighbours();
}

template <int Dim> double MdEngine<Dim>::max_displacement(const double* pos) const {
    double max_d = 0.0;
    for (std::size_t m = 0; m < params_.n * Dim; ++m)
        max_d = std::max(max_d, std::abs(pos[m] - state_.reference[m]));
    return max_d;
}

template <int Dim> void MdEngine<Dim>::advance_to(double t) {
    const double dt = params_.dt;
    const auto target = static_cast<std::uint64_t>(std::llround(t / dt));
    VIBROBED_ASSERT(std::abs(static_cast<double>(target) * dt - t) <= 1e-6 * dt + 1e-12 * std::abs(t),
                    "MD sample time is not a multiple of the time step");
    const FlushDenormals ftz;
    std::visit(
        [&](const auto& law) {
            while (state_.step < target) {
                step_with(law);
                if (cancel_ && state_.step % kCancelCheckSteps == 0 && cancel_->requested())
                    throw Cancelled(cancel_->reason());
            }
        },
        law_);
    check_state();
}

template <int Dim> void MdEngine<Dim>::check_state() const {
    for (double x : state_.r[0])
        if (!std::isfinite(x))
            throw SimulationError(fmt::format("MD state became non-finite at t = {} s", time()));
    const double dmin = *std::min_element(params_.diameter.begin(), params_.diameter.end());
    if (state_.max_overlap > 0.5 * dmin)
        throw SimulationError(fmt::format(
            "penetration {:.3g} m exceeds half a bead diameter at t = {} s: beads pass "
            "through each other; use a shorter contact.contact_time",
            state_.max_overlap, time()));
}

template <int Dim> Snapshot<Dim> MdEngine<Dim>::snapshot() const {
    const auto& p = params_;
    const auto& st = state_;
    Snapshot<Dim> s;
    s.time = time();
    const std::size_t n = p.n;
    s.position.resize(n);
    s.velocity.resize(n);
    s.spin.resize(n);
    const bool gear = p.options.integrator == Integrator::gear5;
    for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < Dim; ++k) {
            const std::size_t m = i * Dim + k;
            double x = st.r[0][m], v = st.r[1][m];
            if (gear) {
                // st.r holds the prediction for the next step; undo it for the state now.
                gear5_unpredict(st.r[0][m], st.r[1][m], st.r[2][m], st.r[3][m], st.r[4][m],
                                st.r[5][m], x, v);
                v /= p.dt;
            }
            s.position[i][k] = p.domain.wrap(k, x);
            s.velocity[i][k] = v;
        }
        for (int c = 0; c < S<Dim>; ++c) {
            const std::size_t m = i * S<Dim> + c;
            double w = st.w[0][m];
            if (p.integrate_spin && gear)
                w = gear5_unpredict_rate(st.w[0][m], st.w[1][m], st.w[2][m], st.w[3][m],
                                         st.w[4][m]) /
                    p.dt;
            s.spin[i][c] = w;
        }
    }
    s.diameter = p.diameter;
    s.mass = p.mass;
    s.inertia = p.inertia;
    if (p.scenario.box.has_plate()) {
        s.plate_position = p.scenario.drive.position(s.time);
        s.plate_velocity = p.scenario.drive.velocity(s.time);
    }
    s.elastic_energy = st.elastic_energy;
    return s;
}

template <int Dim> EngineStats MdEngine<Dim>::stats() const {
    EngineStats out;
    out.collisions = state_.collisions;
    out.max_overlap = state_.max_overlap;
    out.extra = {{"steps", static_cast<double>(state_.step)},
                 {"neighbour_list_builds", static_cast<double>(state_.builds)},
                 {"neighbour_pairs", static_cast<double>(state_.pairs.size())}};
    return out;
}

template double initial_speed_bound<1>(const ParticleState<1>&, double);
template double initial_speed_bound<2>(const ParticleState<2>&, double);
template double initial_speed_bound<3>(const ParticleState<3>&, double);
template class MdEngine<1>;
template class MdEngine<2>;
template class MdEngine<3>;

} // namespace vibrobed

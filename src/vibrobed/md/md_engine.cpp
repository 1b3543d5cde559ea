#include "vibrobed/md/md_engine.hpp"

#include "vibrobed/core/assert.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/fp_env.hpp"
#include "vibrobed/md/gear5.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

namespace vibrobed {

MdContactParameters md_contact_parameters(const Scenario& s) {
    MdContactParameters p;
    const double m0 = s.mass_of(s.particles.diameter);
    p.reference_reduced_mass = 0.5 * m0;
    p.pair = SpringDashpot::from_restitution_and_contact_time(
        s.contact.restitution, s.contact.contact_time, p.reference_reduced_mass);
    const double omega = std::numbers::pi / s.contact.contact_time;
    p.wall_damping_rate = -std::log(s.contact.wall_restitution) / s.contact.contact_time;
    p.wall_stiffness_per_mass = omega * omega + p.wall_damping_rate * p.wall_damping_rate;
    return p;
}

double md_min_contact_time(const Scenario& s) {
    const auto p = md_contact_parameters(s);
    const double m_min = s.mass_of(s.min_diameter());
    return std::min(p.pair.contact_time(0.5 * m_min), s.contact.contact_time);
}

double md_resolve_timestep(const Scenario& s, const MdOptions& o, double sample_interval) {
    const double requested = o.timestep > 0.0 ? o.timestep : md_min_contact_time(s) / 50.0;
    if (!(sample_interval > 0.0)) return requested;
    const double steps = std::ceil(sample_interval / requested * (1.0 - 1e-12));
    return sample_interval / std::max(1.0, steps);
}

template <int Dim>
MdEngine<Dim>::MdEngine(const Scenario& scenario, const MdOptions& options,
                        const ParticleState<Dim>& init)
    : scenario_(scenario), options_(options), contact_(md_contact_parameters(scenario)),
      n_(init.size()), dt_(options.timestep) {
    if (!(dt_ > 0.0)) throw std::invalid_argument("MdEngine: options.timestep must be > 0");
    const std::size_t nd = n_ * Dim;
    for (auto& a : r_) a.assign(nd, 0.0);
    acc_.assign(nd, 0.0);
    diameter_ = init.diameter;
    mass_ = init.mass;
    radius_.resize(n_);
    inv_mass_.resize(n_);
    wall_stiffness_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
        radius_[i] = 0.5 * diameter_[i];
        inv_mass_[i] = 1.0 / mass_[i];
        wall_stiffness_[i] = mass_[i] * contact_.wall_stiffness_per_mass;
    }
    const bool gear = options_.integrator == Integrator::gear5;
    for (std::size_t i = 0; i < n_; ++i)
        for (int k = 0; k < Dim; ++k) {
            r_[0][i * Dim + k] = init.position[i][k];
            r_[1][i * Dim + k] = init.velocity[i][k] * (gear ? dt_ : 1.0);
        }
    for (int k = 0; k < Dim; ++k) {
        const bool vertical = (k == Dim - 1);
        domain_.periodic[k] = vertical ? scenario_.box.periodic_vertical()
                                       : scenario_.box.periodic_sides();
        domain_.period[k] = vertical ? scenario_.box.height : scenario_.box.width;
    }
    skin_ = options_.skin > 0.0 ? options_.skin : 0.5 * scenario_.particles.diameter;
    rebuild_threshold_ = 0.5 * skin_ / std::sqrt(static_cast<double>(Dim));
    wall_contact_.assign(n_, 0);
    const double w = scenario_.drive.angular_frequency();
    rot_sin_ = std::sin(w * dt_);
    rot_cos_ = std::cos(w * dt_);
    build_neighbours();
    // Initial accelerations; contacts present at t = 0 are not counted as collisions.
    double zp = 0.0, vp = 0.0;
    plate_at_step(0, zp, vp);
    compute_accelerations(zp, vp, r_[0].data(), r_[1].data(), gear ? 1.0 / dt_ : 1.0);
    collisions_ = {};
    if (gear) {
        for (std::size_t m = 0; m < nd; ++m) r_[2][m] = 0.5 * dt_ * dt_ * acc_[m];
        gear5_predict_all(r_[0].data(), r_[1].data(), r_[2].data(), r_[3].data(), r_[4].data(),
                          r_[5].data(), nd);
    }
}

template <int Dim> void MdEngine<Dim>::plate_at_step(std::uint64_t k, double& zp, double& vp) {
    if (!scenario_.box.has_plate()) {
        zp = vp = 0.0;
        return;
    }
    const double w = scenario_.drive.angular_frequency();
    if (k % 1024 == 0 || k != plate_step_ + 1) {
        const double phase = w * (static_cast<double>(k) * dt_);
        plate_sin_ = std::sin(phase);
        plate_cos_ = std::cos(phase);
    } else {
        const double s = plate_sin_ * rot_cos_ + plate_cos_ * rot_sin_;
        const double c = plate_cos_ * rot_cos_ - plate_sin_ * rot_sin_;
        plate_sin_ = s;
        plate_cos_ = c;
    }
    plate_step_ = k;
    zp = scenario_.drive.amplitude * plate_sin_;
    vp = scenario_.drive.amplitude * w * plate_cos_;
}

template <int Dim> void MdEngine<Dim>::build_neighbours() {
    // A diverging state stops here, before its positions reach the cell list.
    check_state();
    // Wrap periodic coordinates into [0, period).
    for (int k = 0; k < Dim; ++k) {
        if (!domain_.periodic[k]) continue;
        const double P = domain_.period[k];
        for (std::size_t i = 0; i < n_; ++i) {
            double& x = r_[0][i * Dim + k];
            x -= P * std::floor(x / P);
            if (x >= P) x -= P;
        }
    }
    reference_ = r_[0];
    search_positions_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i)
        for (int k = 0; k < Dim; ++k) search_positions_[i][k] = r_[0][i * Dim + k];
    // Keep the contact flags of pairs that stay in the list (both lists sorted by (i, j)).
    std::vector<NeighbourPair<Dim>> old_pairs;
    old_pairs.swap(pairs_);
    std::vector<std::uint8_t> old_flags;
    old_flags.swap(pair_contact_);
    cells_.find_pairs(search_positions_, diameter_, skin_, domain_, pairs_);
    pair_contact_.assign(pairs_.size(), 0);
    std::size_t o = 0;
    for (std::size_t p = 0; p < pairs_.size() && o < old_pairs.size(); ++p) {
        const auto key = [](const NeighbourPair<Dim>& q) {
            return (static_cast<std::uint64_t>(q.i) << 32) | q.j;
        };
        while (o < old_pairs.size() && key(old_pairs[o]) < key(pairs_[p])) ++o;
        if (o < old_pairs.size() && key(old_pairs[o]) == key(pairs_[p]))
            pair_contact_[p] = old_flags[o];
    }
    ++builds_;
    check_state();
}

template <int Dim>
void MdEngine<Dim>::compute_accelerations(double zp, double vp, const double* pos,
                                          const double* vel, double vscale) {
    double* a = acc_.data();
    // Start from gravity: 0 horizontally, -g vertically.
    for (std::size_t i = 0; i < n_; ++i) {
        for (int k = 0; k < Dim - 1; ++k) a[i * Dim + k] = 0.0;
        a[i * Dim + Dim - 1] = -scenario_.gravity;
    }
    const double K = contact_.pair.stiffness;
    const double gam = contact_.pair.damping_rate;
    double elastic = 0.0;
    double max_ov = max_overlap_;
    std::uint64_t new_pair = 0;
    const std::size_t np = pairs_.size();
    for (std::size_t p = 0; p < np; ++p) {
        const auto& pr = pairs_[p];
        const std::size_t i = pr.i, j = pr.j;
        Vec<Dim> dr;
        for (int k = 0; k < Dim; ++k) dr[k] = pos[i * Dim + k] - pos[j * Dim + k] + pr.shift[k];
        const double d2 = norm2(dr);
        const double s = radius_[i] + radius_[j];
        if (d2 >= s * s) {
            pair_contact_[p] = 0;
            continue;
        }
        const double r = std::sqrt(d2);
        const double overlap = s - r;
        const double inv_r = 1.0 / r;
        double vn = 0.0;
        for (int k = 0; k < Dim; ++k) vn += (vel[i * Dim + k] - vel[j * Dim + k]) * dr[k];
        vn *= vscale * inv_r;
        const double mij = 2.0 / (inv_mass_[i] + inv_mass_[j]);
        const double f = spring_dashpot_force(K, gam, mij, overlap, vn) * inv_r;
        const double fi = f * inv_mass_[i], fj = f * inv_mass_[j];
        for (int k = 0; k < Dim; ++k) {
            a[i * Dim + k] += fi * dr[k];
            a[j * Dim + k] -= fj * dr[k];
        }
        elastic += spring_energy(K, overlap);
        max_ov = std::max(max_ov, overlap);
        new_pair += (pair_contact_[p] == 0);
        pair_contact_[p] = 1;
    }
    collisions_.pair += new_pair;

    // Walls, lid and plate: infinite mass, acceleration omega_w^2 delta - 2 gamma_w v_n.
    const double w2 = contact_.wall_stiffness_per_mass;
    const double gw2 = 2.0 * contact_.wall_damping_rate;
    const auto& box = scenario_.box;
    const bool plate = box.has_plate();
    const bool lid = box.has_lid();
    const bool walls = !box.periodic_sides();
    const double L = box.width, H = box.height;
    double wall_elastic = 0.0;
    for (std::size_t i = 0; i < n_; ++i) {
        const double ri = radius_[i];
        std::uint8_t flags = 0;
        auto touch = [&](int bit, double overlap, double vn, int k, double sign) {
            // vn: velocity along the wall's inward normal (sign * axis k).
            a[i * Dim + k] += sign * (w2 * overlap - gw2 * vn);
            wall_elastic += mass_[i] * w2 * overlap * overlap;
            max_ov = std::max(max_ov, overlap);
            flags |= static_cast<std::uint8_t>(1u << bit);
        };
        if (walls) {
            for (int k = 0; k < Dim - 1; ++k) {
                const double x = pos[i * Dim + k];
                const double v = vel[i * Dim + k] * vscale;
                if (x < ri) touch(2 * k, ri - x, v, k, 1.0);
                else if (x > L - ri) touch(2 * k + 1, x - (L - ri), -v, k, -1.0);
            }
        }
        const double z = pos[i * Dim + Dim - 1];
        const double vz = vel[i * Dim + Dim - 1] * vscale;
        if (plate && z - zp < ri) touch(2 * (Dim - 1), ri - (z - zp), vz - vp, Dim - 1, 1.0);
        if (lid && z > H - ri) touch(2 * (Dim - 1) + 1, z - (H - ri), -vz, Dim - 1, -1.0);
        const std::uint8_t started = flags & static_cast<std::uint8_t>(~wall_contact_[i]);
        if (started) {
            const std::uint8_t plate_bit = static_cast<std::uint8_t>(1u << (2 * (Dim - 1)));
            collisions_.plate += (started & plate_bit) ? 1 : 0;
            collisions_.wall +=
                static_cast<std::uint64_t>(std::popcount(static_cast<unsigned>(started & ~plate_bit)));
        }
        wall_contact_[i] = flags;
    }
    elastic_energy_ = elastic + 0.5 * wall_elastic;
    max_overlap_ = max_ov;
}

template <int Dim> void MdEngine<Dim>::step() {
    const FlushDenormals ftz;
    step_impl();
}

template <int Dim> void MdEngine<Dim>::step_impl() {
    const std::size_t nd = n_ * Dim;
    double zp = 0.0, vp = 0.0;
    plate_at_step(steps_ + 1, zp, vp);
    double max_disp = 0.0;
    if (options_.integrator == Integrator::gear5) {
        // r_ holds the prediction for this step: forces there, then correct and predict.
        compute_accelerations(zp, vp, r_[0].data(), r_[1].data(), 1.0 / dt_);
        max_disp = gear5_correct_predict_all(r_[0].data(), r_[1].data(), r_[2].data(),
                                             r_[3].data(), r_[4].data(), r_[5].data(),
                                             acc_.data(), dt_, reference_.data(), nd);
    } else {
        double *x = r_[0].data(), *v = r_[1].data(), *vpred = r_[2].data(), *aold = r_[3].data();
        for (std::size_t m = 0; m < nd; ++m) {
            x[m] += v[m] * dt_ + 0.5 * acc_[m] * dt_ * dt_;
            vpred[m] = v[m] + acc_[m] * dt_;
            aold[m] = acc_[m];
        }
        compute_accelerations(zp, vp, x, vpred, 1.0);
        for (std::size_t m = 0; m < nd; ++m) v[m] += 0.5 * (aold[m] + acc_[m]) * dt_;
        max_disp = max_displacement(x);
    }
    ++steps_;
    if (max_disp > rebuild_threshold_) build_neighbours();
}

template <int Dim> double MdEngine<Dim>::max_displacement(const double* pos) const {
    double max_d = 0.0;
    for (std::size_t m = 0; m < n_ * Dim; ++m) max_d = std::max(max_d, std::abs(pos[m] - reference_[m]));
    return max_d;
}

template <int Dim> void MdEngine<Dim>::advance_to(double t) {
    const auto target = static_cast<std::uint64_t>(std::llround(t / dt_));
    VIBROBED_ASSERT(std::abs(static_cast<double>(target) * dt_ - t) <= 1e-6 * dt_ + 1e-12 * std::abs(t),
                    "MD sample time is not a multiple of the time step");
    const FlushDenormals ftz;
    while (steps_ < target) step_impl();
    check_state();
}

template <int Dim> void MdEngine<Dim>::check_state() const {
    for (double x : r_[0])
        if (!std::isfinite(x))
            throw SimulationError(fmt::format("MD state became non-finite at t = {} s", time()));
    const double dmin = *std::min_element(diameter_.begin(), diameter_.end());
    if (max_overlap_ > 0.5 * dmin)
        throw SimulationError(fmt::format(
            "penetration {:.3g} m exceeds half a bead diameter at t = {} s: beads pass "
            "through each other; use a shorter contact.contact_time",
            max_overlap_, time()));
}

template <int Dim> Snapshot<Dim> MdEngine<Dim>::snapshot() const {
    Snapshot<Dim> s;
    s.time = time();
    s.position.resize(n_);
    s.velocity.resize(n_);
    const bool gear = options_.integrator == Integrator::gear5;
    for (std::size_t i = 0; i < n_; ++i)
        for (int k = 0; k < Dim; ++k) {
            const std::size_t m = i * Dim + k;
            double x = r_[0][m], v = r_[1][m];
            if (gear) {
                // r_ holds the prediction for the next step; undo it for the state now.
                gear5_unpredict(r_[0][m], r_[1][m], r_[2][m], r_[3][m], r_[4][m], r_[5][m], x, v);
                v /= dt_;
            }
            if (domain_.periodic[k]) {
                const double P = domain_.period[k];
                x -= P * std::floor(x / P);
            }
            s.position[i][k] = x;
            s.velocity[i][k] = v;
        }
    s.diameter = diameter_;
    s.mass = mass_;
    if (scenario_.box.has_plate()) {
        s.plate_position = scenario_.drive.position(s.time);
        s.plate_velocity = scenario_.drive.velocity(s.time);
    }
    s.elastic_energy = elastic_energy_;
    return s;
}

template <int Dim> EngineStats MdEngine<Dim>::stats() const {
    EngineStats st;
    st.collisions = collisions_;
    st.max_overlap = max_overlap_;
    st.extra = {{"steps", static_cast<double>(steps_)},
                {"neighbour_list_builds", static_cast<double>(builds_)},
                {"neighbour_pairs", static_cast<double>(pairs_.size())}};
    return st;
}

template class MdEngine<2>;
template class MdEngine<3>;

} // namespace vibrobed

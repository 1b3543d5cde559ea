#pragma once
// Shared set-up of the contact-law tests: a single bead against the plate, or two beads, in a
// gravity-free box, run with MdEngine step by step while the contact is recorded.
#include "vibrobed/md/md_engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace vibrobed::test {

/// A scenario of n beads of diameter d [m] and density rho [kg/m^3] with the Hertz law of
/// (E [Pa], nu), rigid walls and plate, friction mu, restitution eps (eps_w = eps), no
/// gravity, a resting plate and a box of side `side` [m] with an open top.
inline Scenario hertz_scenario(std::size_t n, double d, double rho, double E, double nu,
                               double mu, double eps, double side) {
    Scenario s;
    s.particles.count = n;
    s.particles.diameter = d;
    s.particles.density = rho;
    s.box.width = side;
    s.box.depth = side;
    s.gravity = 0.0;
    s.contact.model = NormalLaw::hertz;
    s.contact.restitution = eps;
    s.contact.wall_restitution = eps;
    s.contact.youngs_modulus = E;
    s.contact.poisson_ratio = nu;
    s.contact.friction = mu;
    return s;
}

/// What one collision did: the largest overlap [m] and force [N] (on bead 0), its duration
/// [s], and the final velocities and spins of bead 0 (and 1 if present).
template <int Dim> struct ContactRecord {
    double max_overlap = 0.0;
    double max_force = 0.0;
    double duration = 0.0;
    Snapshot<Dim> after;
};

/// Steps the engine until bead 0 has touched something and separated again (plus a few
/// steps), recording the contact. in_contact(e) tells whether the contact is open.
template <int Dim, class InContact>
ContactRecord<Dim> record_collision(MdEngine<Dim>& e, InContact&& in_contact,
                                    std::size_t max_steps = 50'000'000) {
    ContactRecord<Dim> rec;
    bool started = false;
    std::size_t steps_in_contact = 0;
    const double m0 = e.params().mass[0];
    for (std::size_t k = 0; k < max_steps; ++k) {
        e.step();
        const bool c = in_contact(e);
        if (c) {
            started = true;
            ++steps_in_contact;
            // The force on bead 0 at this step: m (a - g), the plate and walls included.
            const auto& a = e.state().acc;
            double a2 = 0.0;
            for (int k2 = 0; k2 < Dim; ++k2) a2 += a[k2] * a[k2];
            rec.max_force = std::max(rec.max_force, m0 * std::sqrt(a2));
        } else if (started) {
            break;
        }
    }
    rec.max_overlap = e.state().max_overlap;
    rec.duration = static_cast<double>(steps_in_contact) * e.timestep();
    for (int k = 0; k < 4; ++k) e.step();
    rec.after = e.snapshot();
    return rec;
}

} // namespace vibrobed::test

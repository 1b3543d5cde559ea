#include "vibrobed/contact/contact_model.hpp"

#include "vibrobed/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>

namespace vibrobed {

MdContactLaw MdContactModel::law() const {
    if (normal == NormalLaw::linear)
        return frictional ? MdContactLaw{LinearFrictional{}} : MdContactLaw{LinearFrictionless{}};
    return frictional ? MdContactLaw{HertzFrictional{}} : MdContactLaw{HertzFrictionless{}};
}

ContactCoefficients MdContactModel::wall(double mass, double radius) const {
    ContactCoefficients c;
    c.damping = wall_damping;
    c.friction = wall_friction;
    c.tangential_damping = tangential_damping;
    if (normal == NormalLaw::linear) {
        c.stiffness = mass * wall_stiffness_per_mass;
        c.tangential_stiffness = tangential_ratio * c.stiffness;
    } else if (wall_stiffness > 0.0) {
        c.stiffness = wall_stiffness;
        c.tangential_stiffness = wall_tangential;
    } else {
        // k_w,i = m_i * wall_stiffness_per_mass; the law multiplies by sqrt(R*) = sqrt(r_i).
        c.stiffness = mass * wall_stiffness_per_mass / std::sqrt(radius);
        c.tangential_stiffness = wall_tangential * c.stiffness;
    }
    return c;
}

MdContactModel make_md_contact_model(const Scenario& s) {
    const ContactSpec& cs = s.contact;
    MdContactModel m;
    m.normal = cs.model;
    m.frictional = cs.frictional();
    const double d0 = s.particles.diameter;
    const double m0 = s.mass_of(d0);
    m.reference_reduced_mass = 0.5 * m0;
    m.reference_effective_radius = 0.25 * d0;
    m.pair.friction = cs.friction;
    m.wall_friction = cs.wall_friction_value();
    m.tangential_damping = m.frictional ? cs.tangential_damping_value() : 0.0;
    m.pair.tangential_damping = m.tangential_damping;
    const double tc = cs.contact_time;
    if (cs.model == NormalLaw::linear) {
        if (!(tc > 0.0))
            throw InputError::missing("contact.contact_time",
                                      "required by the MD engine (t_c [s], or give "
                                      "stiffness_per_mass and damping)");
        const auto sd = SpringDashpot::from_restitution_and_contact_time(cs.restitution, tc,
                                                                         m.reference_reduced_mass);
        m.pair.stiffness = sd.stiffness;
        m.pair.damping = sd.damping_rate;
        const double omega = std::numbers::pi / tc;
        m.wall_damping = -std::log(cs.wall_restitution) / tc;
        m.wall_stiffness_per_mass = omega * omega + m.wall_damping * m.wall_damping;
        if (m.frictional) {
            m.tangential_ratio = cs.tangential_stiffness_ratio_value();
            m.pair.tangential_stiffness = m.tangential_ratio * m.pair.stiffness;
        }
        return m;
    }
    // Hertz.
    m.hertz_pair = hertz_collision_for_restitution(cs.restitution);
    m.hertz_wall = hertz_collision_for_restitution(cs.wall_restitution);
    m.pair.damping = m.hertz_pair.damping;
    m.wall_damping = m.hertz_wall.damping;
    if (cs.youngs_modulus) {
        const double e = *cs.youngs_modulus, nu = *cs.poisson_ratio;
        const double inf = std::numeric_limits<double>::infinity();
        const double ew = cs.wall_youngs_modulus.value_or(inf);
        const double nuw = cs.wall_poisson_ratio.value_or(0.0);
        m.pair.stiffness = 4.0 / 3.0 * effective_youngs_modulus(e, nu, e, nu);
        m.wall_stiffness = 4.0 / 3.0 * effective_youngs_modulus(e, nu, ew, nuw);
        if (m.frictional) {
            m.pair.tangential_stiffness = 8.0 * effective_shear_modulus(e, nu, e, nu);
            m.wall_tangential = 8.0 * effective_shear_modulus(e, nu, ew, nuw);
        }
        return m;
    }
    if (!(tc > 0.0))
        throw InputError::missing("contact.contact_time",
                                  "required by the MD engine with model = \"hertz\" unless "
                                  "youngs_modulus and poisson_ratio are given");
    const double v = cs.reference_speed;
    const double k0 = hertz_stiffness_for_contact_time(m.reference_reduced_mass, tc, v,
                                                       m.hertz_pair.contact_time);
    m.pair.stiffness = k0 / std::sqrt(m.reference_effective_radius);
    // A wall contact of bead i lasts t_c at the reference speed too: k_w,i proportional to m_i.
    m.wall_stiffness_per_mass = hertz_stiffness_for_contact_time(1.0, tc, v,
                                                                 m.hertz_wall.contact_time);
    if (m.frictional) {
        // 8 G* = 4 (1 - nu)/(2 - nu) E* = 3 (1 - nu)/(2 - nu) (4/3) E*, the same ratio for two
        // beads of one material and for a bead on a rigid wall.
        const double nu = *cs.poisson_ratio;
        m.wall_tangential = 3.0 * (1.0 - nu) / (2.0 - nu);
        m.pair.tangential_stiffness = m.wall_tangential * m.pair.stiffness;
    }
    return m;
}

double md_contact_time(const MdContactModel& m, double reduced_mass, double effective_radius,
                       double speed) {
    if (m.normal == NormalLaw::linear)
        return SpringDashpot{m.pair.stiffness, m.pair.damping}.contact_time(reduced_mass);
    const double k = m.pair.stiffness * std::sqrt(effective_radius);
    return m.hertz_pair.contact_time * hertz_time_scale(reduced_mass, k, speed);
}

double md_max_overlap(const MdContactModel& m, double reduced_mass, double effective_radius,
                      double speed) {
    if (m.normal == NormalLaw::linear)
        return SpringDashpot{m.pair.stiffness, m.pair.damping}.max_overlap(speed, reduced_mass);
    const double k = m.pair.stiffness * std::sqrt(effective_radius);
    return m.hertz_pair.max_overlap * hertz_length_scale(reduced_mass, k, speed);
}

double md_speed_bound(const Scenario& s, double initial_max_speed) {
    const double plate = (1.0 + s.contact.wall_restitution) * s.drive.max_speed();
    return std::max(s.contact.reference_speed, 2.0 * (plate + initial_max_speed));
}

double md_min_contact_time(const Scenario& s, double initial_max_speed) {
    const MdContactModel m = make_md_contact_model(s);
    const double m_min = s.mass_of(s.min_diameter());
    const double r_min = 0.5 * s.min_diameter();
    if (m.normal == NormalLaw::linear)
        return std::min(md_contact_time(m, 0.5 * m_min, 0.5 * r_min, 1.0), s.contact.contact_time);
    const double v = md_speed_bound(s, initial_max_speed);
    const double pair = md_contact_time(m, 0.5 * m_min, 0.5 * r_min, v);
    // The lightest bead on a wall: its own coefficients, m_red = m, R* = r.
    const ContactCoefficients w = m.wall(m_min, r_min);
    const double kw = w.stiffness * std::sqrt(r_min);
    const double wall = m.hertz_wall.contact_time * hertz_time_scale(m_min, kw, v);
    return std::min(pair, wall);
}

double md_tangential_frequency_ratio(const Scenario& s) {
    const MdContactModel m = make_md_contact_model(s);
    if (m.normal != NormalLaw::hertz || !m.frictional || s.dim == 1) return 1.0;
    const double q = s.particles.inertia_factor;
    const double r_min = 0.5 * s.min_diameter();
    const ContactCoefficients w = m.wall(s.mass_of(s.min_diameter()), r_min);
    double stiffness_ratio = 0.0; // k_t / (dF/d delta)
    if (m.pair.friction > 0.0)
        stiffness_ratio = m.pair.tangential_stiffness / (1.5 * m.pair.stiffness);
    if (m.wall_friction > 0.0)
        stiffness_ratio = std::max(stiffness_ratio, w.tangential_stiffness / (1.5 * w.stiffness));
    return std::max(1.0, std::sqrt(stiffness_ratio * (1.0 + q) / q));
}

} // namespace vibrobed

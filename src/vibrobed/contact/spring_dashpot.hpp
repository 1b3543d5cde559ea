#pragma once
// Linear spring-dashpot normal contact (paper Eqs. 1, 2, 5-11).
//
// For a pair with reduced mass m_red the penetration x obeys (Eq. 5)
//     x'' + 2 gamma x' + omega0^2 x = 0,   omega0^2 = K / m_red,
// which follows from Eq. 1 (spring K) and Eq. 2 (dashpot gamma m_ij with m_ij = 2 m_red).
// Hence the contact lasts t_c = pi / omega (Eq. 8) with omega = sqrt(omega0^2 - gamma^2), the
// restitution is epsilon = exp(-pi gamma / omega) (Eq. 9), and the largest penetration at
// impact speed v0 is x_max = (v0/omega0) exp[-(gamma/omega) arcsin(omega/omega0)] (Eq. 10).
//
// A wall or the plate has infinite mass, so for a bead of mass m its contact has
// m_red = m and m_ij = 2 m; the same formulae apply with the wall's own K_w and gamma_w.
// The force itself is evaluated by LinearSpringDashpot (contact/contact_law.hpp).
#include <cmath>
#include <numbers>

namespace vibrobed {

struct SpringDashpot {
    /// Spring constant K [N/m] (Eq. 1).
    double stiffness = 0.0;
    /// Damping rate gamma [1/s] (Eq. 2; the dashpot force is -gamma m_ij v_n).
    double damping_rate = 0.0;

    /// The contact with restitution epsilon (0,1] and duration t_c [s] for reduced mass
    /// m_red [kg] (inverse of Eqs. 8, 9): gamma = -ln(eps)/t_c, omega = pi/t_c,
    /// K = m_red (omega^2 + gamma^2).
    [[nodiscard]] static SpringDashpot from_restitution_and_contact_time(double restitution,
                                                                         double contact_time,
                                                                         double reduced_mass);
    /// The contact with K/m_red = stiffness_per_mass [1/s^2] and gamma [1/s].
    [[nodiscard]] static SpringDashpot from_stiffness_per_mass(double stiffness_per_mass,
                                                               double damping_rate,
                                                               double reduced_mass);

    /// Undamped frequency omega0 = sqrt(K/m_red) [1/s].
    [[nodiscard]] double natural_frequency(double reduced_mass) const {
        return std::sqrt(stiffness / reduced_mass);
    }
    /// Damped frequency omega = sqrt(omega0^2 - gamma^2) [1/s].
    [[nodiscard]] double damped_frequency(double reduced_mass) const;
    /// Contact duration t_c = pi/omega [s] (Eq. 8).
    [[nodiscard]] double contact_time(double reduced_mass) const {
        return std::numbers::pi / damped_frequency(reduced_mass);
    }
    /// Restitution epsilon = exp(-pi gamma/omega) (dimensionless, Eq. 9).
    [[nodiscard]] double restitution(double reduced_mass) const {
        return std::exp(-std::numbers::pi * damping_rate / damped_frequency(reduced_mass));
    }
    /// Largest penetration x_max [m] at normal impact speed v0 [m/s] (Eq. 10).
    [[nodiscard]] double max_overlap(double impact_speed, double reduced_mass) const;
};

} // namespace vibrobed

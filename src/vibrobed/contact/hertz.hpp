#pragma once
// The Hertz contact with Tsuji's damping (contact/contact_law.hpp, HertzTsuji), in
// dimensionless form, and its calibration.
//
// For F_n = k delta^(3/2) - alpha sqrt(m k) delta^(1/4) v_n (m the reduced mass) and an
// impact at normal speed v0, the scales
//     x0 = (m v0^2 / k)^(2/5),   t0 = x0 / v0 = (m^2 / (k^2 v0))^(1/5)
// turn the equation of motion of the overlap into
//     xi'' = -xi^(3/2) - alpha xi^(1/4) xi',   xi(0) = 0, xi'(0) = 1,
// which has no parameter but alpha: the restitution eps = -xi'(tau_c) at the end of the
// contact (xi back to 0) does not depend on the impact speed (Tsuji, Tanaka & Ishida,
// Powder Technol. 71, 239 (1992)). The contact lasts t_c = tau_c(alpha) t0 and the overlap
// peaks at x_max = xi_max(alpha) x0. Elastic limit (alpha = 0): xi_max = (5/4)^(2/5) =
// 1.0934 and tau_c = 3.2181, i.e. t_c = 2.9432 x_max / v0 (Hertz theory's classical form).
#include <cmath>

namespace vibrobed {

/// The dimensionless Hertz-Tsuji collision for one alpha.
struct HertzCollision {
    double damping = 0.0;      ///< alpha (dimensionless)
    double restitution = 1.0;  ///< eps = -xi'(tau_c) (dimensionless)
    double contact_time = 0.0; ///< tau_c = t_c / t0 (dimensionless)
    double max_overlap = 0.0;  ///< xi_max = x_max / x0 (dimensionless)
};

/// Integrates the dimensionless equation (classical Runge-Kutta, step 1e-4, the end of the
/// contact located by cubic Hermite interpolation): eps, tau_c and xi_max to about 1e-7 (the
/// delta^(1/4) of the damping is not smooth at delta = 0, which limits the order).
/// alpha >= 0.
[[nodiscard]] HertzCollision hertz_collision(double alpha);

/// The alpha whose restitution is eps, eps in (0, 1] (Illinois root finding on
/// hertz_collision to |eps(alpha) - eps| < 1e-13; eps = 1 gives alpha = 0), with its tau_c
/// and xi_max. Results are cached per eps (thread-safe).
[[nodiscard]] HertzCollision hertz_collision_for_restitution(double restitution);

/// Time scale t0 = (m^2 / (k^2 v0))^(1/5) [s] for reduced mass m [kg], k = (4/3) E* sqrt(R*)
/// [N/m^1.5] and impact speed v0 [m/s].
[[nodiscard]] inline double hertz_time_scale(double reduced_mass, double k, double speed) {
    return std::pow(reduced_mass * reduced_mass / (k * k * speed), 0.2);
}
/// Length scale x0 = (m v0^2 / k)^(2/5) [m].
[[nodiscard]] inline double hertz_length_scale(double reduced_mass, double k, double speed) {
    return std::pow(reduced_mass * speed * speed / k, 0.4);
}
/// The k [N/m^1.5] for which a contact of reduced mass m [kg] at impact speed v0 [m/s] lasts
/// t_c [s]: t_c = tau_c t0 gives k = tau_c^(5/2) m / (t_c^(5/2) v0^(1/2)).
[[nodiscard]] inline double hertz_stiffness_for_contact_time(double reduced_mass,
                                                            double contact_time, double speed,
                                                            double tau_c) {
    return std::pow(tau_c / contact_time, 2.5) * reduced_mass / std::sqrt(speed);
}

/// Effective modulus E* [Pa] of two bodies: 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2; a rigid
/// body has E = +infinity.
[[nodiscard]] inline double effective_youngs_modulus(double e1, double nu1, double e2, double nu2) {
    const double s = (1.0 - nu1 * nu1) / e1 + (std::isinf(e2) ? 0.0 : (1.0 - nu2 * nu2) / e2);
    return 1.0 / s;
}
/// Effective shear modulus G* [Pa] (Mindlin): 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2 with
/// G = E / (2 (1 + nu)); a rigid body has E = +infinity.
[[nodiscard]] inline double effective_shear_modulus(double e1, double nu1, double e2, double nu2) {
    const double g1 = e1 / (2.0 * (1.0 + nu1));
    const double s = (2.0 - nu1) / g1 +
                     (std::isinf(e2) ? 0.0 : (2.0 - nu2) / (e2 / (2.0 * (1.0 + nu2))));
    return 1.0 / s;
}

} // namespace vibrobed

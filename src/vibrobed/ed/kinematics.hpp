#pragma once
// Free flight under gravity and the analytic event times of the event-driven engine
// (paper section II.B: "all events which consist in collisions between two particles occur
// at times which can be calculated analytically. The same holds true for collisions of the
// particles with the lateral walls"). Pure functions: they never move particles.
//
// Conventions: gravity g >= 0 [m/s^2] acts along -z (the last component); tau is a time
// interval [s] measured from the instant the given state refers to. Every "time" returned
// is an interval tau >= 0, or +infinity when the event never happens.
#include "vibrobed/core/vec.hpp"

#include <cmath>
#include <limits>

namespace vibrobed::ed {

/// +infinity, the "no event" time [s].
inline constexpr double never = std::numeric_limits<double>::infinity();

/// Height z(tau) = z + v_z tau - g tau^2 / 2 [m] after free flight of tau [s] from height
/// z [m] with vertical velocity vz [m/s]. Every height the engine uses (snapshots, plate
/// gaps, collisions) is evaluated by exactly this expression, so all agree to the bit.
[[nodiscard]] constexpr double flight_height(double z, double vz, double g, double tau) {
    return z + vz * tau - 0.5 * g * tau * tau;
}

/// Vertical velocity v_z(tau) = v_z - g tau [m/s] after free flight of tau [s].
[[nodiscard]] constexpr double flight_vertical_velocity(double vz, double g, double tau) {
    return vz - g * tau;
}

/// Position r(tau) = r + v tau - (g tau^2 / 2) e_z [m] after free flight of tau [s].
template <int Dim>
[[nodiscard]] constexpr Vec<Dim> flight_position(const Vec<Dim>& r, const Vec<Dim>& v, double g,
                                                 double tau) {
    Vec<Dim> out;
    for (int k = 0; k < Dim - 1; ++k) out[k] = r[k] + v[k] * tau;
    out.z() = flight_height(r.z(), v.z(), g, tau);
    return out;
}

/// Velocity v(tau) = v - g tau e_z [m/s] after free flight of tau [s].
template <int Dim>
[[nodiscard]] constexpr Vec<Dim> flight_velocity(const Vec<Dim>& v, double g, double tau) {
    Vec<Dim> out = v;
    out.z() = flight_vertical_velocity(v.z(), g, tau);
    return out;
}

/// |a x b|^2 = |a|^2 |b|^2 - (a.b)^2, computed from the components [units of a^2 b^2].
[[nodiscard]] constexpr double cross_norm2(const Vec<1>&, const Vec<1>&) { return 0.0; }
[[nodiscard]] constexpr double cross_norm2(const Vec<2>& a, const Vec<2>& b) {
    const double c = a[0] * b[1] - a[1] * b[0];
    return c * c;
}
[[nodiscard]] constexpr double cross_norm2(const Vec<3>& a, const Vec<3>& b) {
    const double x = a[1] * b[2] - a[2] * b[1];
    const double y = a[2] * b[0] - a[0] * b[2];
    const double z = a[0] * b[1] - a[1] * b[0];
    return x * x + y * y + z * z;
}

/// Time [s] until two beads with relative position dr = r_i - r_j [m] and relative velocity
/// dv = v_i - v_j [m/s] (both at the same instant) first touch, |dr + dv tau| = sigma
/// [m] (sigma = sum of the radii). Gravity acts on both beads alike, so the relative motion
/// is uniform and the time is the smaller root of the quadratic
///     a tau^2 + 2 b tau + c = 0,  a = |dv|^2, b = dr.dv, c = |dr|^2 - sigma^2.
/// Numerically stable form tau = c / (-b + sqrt(b^2 - a c)) (no cancellation since b < 0),
/// with b^2 - a c = a sigma^2 - |dr x dv|^2.
/// Beads that are not approaching (b >= 0) never collide; approaching beads that already
/// touch or overlap by round-off (c <= 0) collide now (tau = 0).
///
/// pair_collision_time_within(dr, dv, sigma, h) gives the same time where it may be shorter
/// than h [s] (> 0, or +infinity) and +infinity otherwise: a candidate that cannot beat
/// the best event so far is rejected before the square root and the division. tau < h
/// holds exactly when c < h (-b + sqrt(disc)), i.e. when q = c + h b < h sqrt(disc); the
/// candidate is rejected only if q, lowered by a margin of 1e-12 (c - h b) that covers every
/// rounding of this test and of the time itself, still satisfies q > 0 and q^2 > h^2 disc.
/// A rejected time would then have come out above h (by about 1e-12 h at least), so
/// t + tau < t + h could not have held, and the best event found is the same, bit for bit.
/// With h = +infinity q is -infinity and nothing is rejected (no NaN arises).
template <int Dim>
[[nodiscard]] inline double pair_collision_time_within(const Vec<Dim>& dr, const Vec<Dim>& dv,
                                                       double sigma, double horizon) {
    const double b = dot(dr, dv);
    if (b >= 0.0) return never;
    const double c = norm2(dr) - sigma * sigma;
    if (c <= 0.0) return 0.0;
    const double a = norm2(dv);
    const double disc = a * sigma * sigma - cross_norm2(dr, dv);
    if (disc <= 0.0) return never;
    const double hb = horizon * b;
    const double q = (c + hb) - 1e-12 * (c - hb);
    if (q > 0.0 && q * q > horizon * horizon * disc) return never;
    return c / (-b + std::sqrt(disc));
}

/// The pair time without a horizon (described above).
template <int Dim>
[[nodiscard]] inline double pair_collision_time(const Vec<Dim>& dr, const Vec<Dim>& dv,
                                                double sigma) {
    return pair_collision_time_within(dr, dv, sigma, never);
}

/// Time [s] for uniform motion x(tau) = x + v tau [m] to reach the level `lo` (if v < 0) or
/// `hi` (if v > 0), lo <= x <= hi; used for side walls (levels r and L - r) and horizontal
/// cell faces. A position already past the level by round-off gives 0.
/// Written as selects, the division done for either sign, so that the compiler may avoid
/// branches on the sign of v (random in a gas); the same value bit for bit as
///     v > 0: hi > x ? (hi - x) / v : 0;   v < 0: lo < x ? (lo - x) / v : 0;   else never.
/// (GCC still branches in part here; without gravity EdEngine::crossing_event computes
/// the exits of all axes at once in one vector.)
[[nodiscard]] inline double linear_exit_time(double x, double v, double lo, double hi) {
    const bool up = v > 0.0;
    const double tm = ((up ? hi : lo) - x) / v;
    const double r = (up ? hi > x : lo < x) ? tm : 0.0;
    return (up || v < 0.0) ? r : never;
}

/// Time [s] for the ballistic height z(tau) = z + vz tau - g tau^2/2 to rise to the level
/// `hi` >= z [m]: the smaller positive root of g tau^2/2 - vz tau + h = 0, h = hi - z,
/// written tau = 2h / (vz + sqrt(vz^2 - 2 g h)) (stable). Never if the apex
/// z + vz^2/(2g) stays below hi or vz <= 0. A height already above hi gives 0 when rising.
[[nodiscard]] inline double rise_time(double z, double vz, double g, double hi) {
    if (vz <= 0.0) return never;
    const double h = hi - z;
    if (h <= 0.0) return 0.0;
    const double disc = vz * vz - 2.0 * g * h;
    if (disc < 0.0) return never;
    return 2.0 * h / (vz + std::sqrt(disc));
}

/// Time [s] for the ballistic height z(tau) to fall to the level `lo` <= z [m]: the positive
/// root of g tau^2/2 - vz tau - h = 0, h = z - lo >= 0, i.e. tau = (vz + sqrt(vz^2 + 2gh))/g
/// for vz >= 0 and tau = 2h / (sqrt(vz^2 + 2gh) - vz) for vz < 0 (both stable). A height
/// already below lo by round-off is treated as h = 0. Never if g = 0 and vz >= 0.
[[nodiscard]] inline double fall_time(double z, double vz, double g, double lo) {
    const double h = z > lo ? z - lo : 0.0;
    const double s = std::sqrt(vz * vz + 2.0 * g * h);
    if (vz < 0.0) return 2.0 * h / (s - vz);
    if (g <= 0.0) return never;
    return (vz + s) / g;
}

} // namespace vibrobed::ed

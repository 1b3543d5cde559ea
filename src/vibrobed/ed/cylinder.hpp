#pragma once
// The curved wall of a vertical cylinder in the event-driven engine: the exact time at which a
// bead reaches it and the collision rule. Gravity acts along the axis (z), so between events
// the horizontal motion is uniform and the wall time is a root of a quadratic, as for a pair
// (ed/kinematics.hpp). Pure functions of the state; they never move particles.
//
// Frame: the cylinder of radius R has its axis on the vertical line x = y = axis (scenario
// Box: axis = R); a bead of radius r stays inside while the horizontal distance of its centre
// from the axis, |rho|, is at most reach = R - r.
//
// Grazing and inelastic collapse at the wall: a bead moving along a chord meets the wall at
// the angle psi to the tangent at which it left it, and a collision with normal restitution
// e < 1 turns tan psi into e tan psi, so the chords (duration 2 reach sin psi / |v_h|)
// shorten geometrically: without other events the bead would make infinitely many
// collisions in a finite time while its motion approaches sliding along the wall. The engine
// must treat this like the inelastic collapse of pairs (the TC model makes collisions
// closer than t_c elastic, which keeps psi fixed).
#include "vibrobed/core/vec.hpp"
#include "vibrobed/ed/kinematics.hpp"

#include <cmath>

namespace vibrobed::ed {

/// Time [s] until a bead whose centre is at horizontal offset (x, y) [m] from the axis,
/// moving with horizontal velocity (vx, vy) [m/s], next reaches the circle |rho| = reach [m]
/// from inside:  a tau^2 + 2 b tau + c = 0,  a = |v_h|^2, b = rho.v_h, c = |rho|^2 - reach^2.
/// Moving outward (b > 0): the positive root -c / (b + sqrt(b^2 - a c)), or 0 if the bead is
/// already at or beyond the wall (c >= 0: touching, or outside by round-off). Moving inward
/// or tangentially (b <= 0): the far end of the chord, (-b + sqrt(b^2 - a c)) / a, which
/// for a bead on the wall (c = 0, just reflected) is the chord duration -2b/a. Both forms
/// add terms of one sign (no cancellation). Never when v_h = 0, and never when b <= 0 and
/// the line misses the circle's interior (b^2 - a c <= 0) from on or inside the wall (a
/// bead exactly tangent at it); 0 when it does so from outside (c > 0: a bead beyond the
/// wall by round-off, moving along it, is at the wall now; the engine then gives it an
/// inward radial velocity).
[[nodiscard]] inline double cylinder_wall_time(double x, double y, double vx, double vy,
                                               double reach) {
    const double a = vx * vx + vy * vy;
    if (a == 0.0) return never;
    const double b = x * vx + y * vy;
    const double c = x * x + y * y - reach * reach;
    const double disc = b * b - a * c;
    if (b > 0.0) {
        if (c >= 0.0) return 0.0;
        return -c / (b + std::sqrt(disc));
    }
    if (disc <= 0.0) return c > 0.0 ? 0.0 : never;
    return (-b + std::sqrt(disc)) / a;
}

/// cylinder_wall_time for a bead at r [m] with velocity v [m/s] (3D, lab frame) in a
/// cylinder with its axis at x = y = axis [m], for reach = R - r_bead [m]. The vertical
/// components do not enter.
[[nodiscard]] inline double cylinder_wall_time(const Vec<3>& r, const Vec<3>& v, double axis,
                                               double reach) {
    return cylinder_wall_time(r[0] - axis, r[1] - axis, v[0], v[1], reach);
}

/// Collision of a bead with the infinitely heavy curved wall (paper II.B for walls): at the
/// contact point, centre at horizontal offset rho from the axis, the outward normal is
/// n = rho/|rho|; the normal velocity v_n = v.n, if positive (moving into the wall), becomes
/// -e v_n; the tangential and vertical components are unchanged:  v -= (1 + e) v_n n.
/// A bead moving inward (v_n <= 0) or on the axis is left unchanged. e: normal restitution
/// epsilon_w (dimensionless).
inline void cylinder_wall_collision(Vec<3>& v, const Vec<3>& r, double axis, double e) {
    const double x = r[0] - axis, y = r[1] - axis;
    const double rho = std::hypot(x, y);
    if (!(rho > 0.0)) return;
    const double nx = x / rho, ny = y / rho;
    const double vn = v[0] * nx + v[1] * ny;
    if (!(vn > 0.0)) return;
    const double s = (1.0 + e) * vn;
    v[0] -= s * nx;
    v[1] -= s * ny;
}

} // namespace vibrobed::ed

#pragma once
// Collision rules of the event-driven engine: the instantaneous change of velocities and spins
// when two surfaces touch, for bead-bead, bead-wall and bead-plate collisions alike (a wall
// or the plate is a partner of infinite mass with its own velocity and no spin).
//
// With n the unit normal from the partner j to bead i, lever arms a_i, a_j (the radii; 0 for
// a wall) and g = v_i - v_j + n x (a_i w_i + a_j w_j) the relative velocity of the surfaces at
// the contact point, g_n = g.n < 0 (approaching) and g_t = g - g_n n:
//   * normal: g_n' = -eps g_n (the paper, II.B);
//   * smooth (the paper's beads): g_t unchanged, spins unchanged;
//   * rough, constant tangential restitution beta in [-1, 1]: g_t' = -beta g_t;
//   * Walton's rule (mu, beta0): sticking, g_t' = -beta0 g_t, unless that needs a tangential
//     impulse larger than mu times the normal one; then the collision slides with
//     |J_t| = mu |J_n| (Coulomb), i.e. beta = -1 + mu (1 + eps)(1 + 1/q)/psi with
//     psi = |g_t|/|g_n| for equal beads of inertia factor q; it slides when
//     psi > psi0 = mu (1 + eps)(1 + 1/q)/(1 + beta0) (grazing impacts).
// The impulse J_t (perpendicular to n) changes g_t by J_t K_t with
// K_t = 1/m_i + 1/m_j + a_i^2/I_i + a_j^2/I_j (= (1 + 1/q)/m_red for equal q); J_n changes g_n
// by J_n K_n, K_n = 1/m_i + 1/m_j. Momentum is conserved, and angular momentum about the
// contact point; energy is lost by (1 - eps^2) in the normal and (1 - beta^2) in the
// tangential motion (sticking).
//
// The TC model (Luding & McNamara 1998) makes a collision elastic and smooth: eps = 1 and
// no tangential impulse, so that a rapid sequence of collisions that ED cannot resolve
// neither dissipates nor spins the beads up. (Both beta = +1 and beta = -1 conserve energy;
// the smooth choice adds no torque the multi-contact could not have transmitted.)
#include "vibrobed/core/vec.hpp"

#include <algorithm>
#include <cmath>

namespace vibrobed {

enum class TangentialRule {
    smooth,   ///< no tangential impulse (the paper's ED)
    constant, ///< constant tangential restitution beta
    walton,   ///< Walton's three-parameter rule (eps, mu, beta0)
};

/// Coefficients of one kind of collision (bead-bead, or bead-wall/plate).
struct CollisionRule {
    double restitution = 1.0; ///< eps (dimensionless, (0, 1])
    TangentialRule tangential = TangentialRule::smooth;
    double friction = 0.0;                 ///< mu (Walton), dimensionless
    double tangential_restitution = -1.0;  ///< beta (constant) or beta0 (Walton), in [-1, 1]
};

/// One side of a collision. A wall or the plate has inv_mass = inv_inertia = 0, lever = 0
/// and its own velocity (which the collision does not change).
template <int Dim> struct CollisionBody {
    Vec<Dim>* velocity;     ///< [m/s], updated
    Spin<Dim>* spin;        ///< [1/s], updated; may be null if inv_inertia = 0
    double mass = 0.0;      ///< [kg] (unused when inv_mass = 0)
    double inv_mass = 0.0;  ///< 1/m [1/kg]
    double inv_inertia = 0.0; ///< 1/I [1/(kg m^2)]
    double lever = 0.0;     ///< distance from the centre to the contact point [m]
};

namespace detail {

/// The normal part of a collision with restitution e, given dv = v_i - v_j and v_n = dv.n
/// before it: velocities updated, |J_n| [kg m/s] returned, raised set when the separation
/// speed had to be raised to min_separation_speed. Written so that a smooth collision gives
/// exactly the bits of the textbook formulas: for two beads v_i -= (1 + eps) m_j/(m_i + m_j)
/// v_n n (and symmetric), for an infinite partner v_i = v_j + (dv - v_n n) + u_n n
/// (axis-aligned walls: v_k -> -eps v_k exactly).
template <int Dim>
[[gnu::always_inline]] inline double normal_impulse(double e, const Vec<Dim>& n,
                                                    const Vec<Dim>& dv, double vn,
                                                    const CollisionBody<Dim>& i,
                                                    const CollisionBody<Dim>& j,
                                                    double min_separation_speed, bool& raised) {
    Vec<Dim>& vi = *i.velocity;
    Vec<Dim>& vj = *j.velocity;
    if (j.inv_mass > 0.0) {
        const double s = (1.0 + e) * vn / (i.mass + j.mass);
        for (int k = 0; k < Dim; ++k) {
            vi[k] -= s * j.mass * n[k];
            vj[k] += s * i.mass * n[k];
        }
        return -s * i.mass * j.mass;
    }
    double u = e * std::max(-vn, 0.0);
    if (u < min_separation_speed) {
        u = min_separation_speed;
        raised = true;
    }
    for (int k = 0; k < Dim; ++k) vi[k] = vj[k] + (dv[k] - vn * n[k]) + u * n[k];
    return (u - vn) * i.mass;
}

/// A rough collision (rule.tangential != smooth, not made elastic by the TC model) whose
/// surfaces approach (or min_separation_speed > 0): the tangential relative velocity at the
/// contact point before it, the normal part, then the tangential impulse
/// J_t = -(1 + beta) g_t / K_t with Walton's Coulomb limit. Returns whether the separation
/// speed was raised. (It computes dv and v_n itself, as collide() did before the smooth
/// path was split off: the same expressions in the same function keep the compiler's
/// contractions, and so the bits of rough runs, what they were.)
template <int Dim>
[[gnu::noinline]] bool collide_rough(const CollisionRule& rule, const Vec<Dim>& n,
                                     CollisionBody<Dim> i, CollisionBody<Dim> j,
                                     double min_separation_speed) {
    const Vec<Dim> dv = *i.velocity - *j.velocity;
    const double vn = dot(dv, n);
    Spin<Dim> lever_spin{};
    for (std::size_t k = 0; k < lever_spin.size(); ++k)
        lever_spin[k] = i.lever * (*i.spin)[k] + (j.spin ? j.lever * (*j.spin)[k] : 0.0);
    Vec<Dim> gt = dv - spin_cross(lever_spin, n);
    gt -= n * dot(gt, n);
    bool raised = false;
    const double jn =
        normal_impulse(rule.restitution, n, dv, vn, i, j, min_separation_speed, raised);
    const double gt_norm = norm(gt);
    if (!(gt_norm > 0.0)) return raised;
    const double kt = i.inv_mass + j.inv_mass + i.lever * i.lever * i.inv_inertia +
                      j.lever * j.lever * j.inv_inertia;
    double jt = (1.0 + rule.tangential_restitution) * gt_norm / kt; // |J_t|
    if (rule.tangential == TangentialRule::walton) jt = std::min(jt, rule.friction * jn);
    const Vec<Dim> Jt = gt * (-jt / gt_norm);
    // J_t acts on i at -a_i n, -J_t on j at +a_j n: both torques are -a (n x J_t).
    const Spin<Dim> nxj = lever_torque(n, Jt);
    Vec<Dim>& vi = *i.velocity;
    for (int k = 0; k < Dim; ++k) vi[k] += Jt[k] * i.inv_mass;
    for (std::size_t k = 0; k < nxj.size(); ++k) (*i.spin)[k] -= i.lever * i.inv_inertia * nxj[k];
    if (j.inv_mass > 0.0) {
        Vec<Dim>& vj = *j.velocity;
        for (int k = 0; k < Dim; ++k) vj[k] -= Jt[k] * j.inv_mass;
        for (std::size_t k = 0; k < nxj.size(); ++k)
            (*j.spin)[k] -= j.lever * j.inv_inertia * nxj[k];
    }
    return raised;
}

} // namespace detail

/// Applies a collision along the unit normal n (from j to i) if the surfaces approach
/// (g_n < 0). elastic: the TC model fired (eps = 1, smooth). min_separation_speed [m/s]: the
/// normal relative speed after the collision is at least this (the ED resting-speed rule for
/// the plate; 0 otherwise); returns true if it had to be raised. A smooth collision is the
/// normal part alone (detail::normal_impulse), inlined into the engine; a rough one is
/// detail::collide_rough.
template <int Dim>
[[gnu::always_inline]] inline bool collide(const CollisionRule& rule, bool elastic,
                                           const Vec<Dim>& n, CollisionBody<Dim> i,
                                           CollisionBody<Dim> j,
                                           double min_separation_speed = 0.0) {
    const Vec<Dim> dv = *i.velocity - *j.velocity;
    const double vn = dot(dv, n);
    if (!(vn < 0.0) && min_separation_speed == 0.0) return false;
    if (!elastic && rule.tangential != TangentialRule::smooth && Dim > 1)
        return detail::collide_rough(rule, n, i, j, min_separation_speed);
    bool raised = false;
    (void)detail::normal_impulse(elastic ? 1.0 : rule.restitution, n, dv, vn, i, j,
                                 min_separation_speed, raised);
    return raised;
}

} // namespace vibrobed

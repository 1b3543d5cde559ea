#pragma once
// Soft-sphere contact laws of the MD engine as small evaluators plugged into one loop.
//
// A law is ContactLaw<Normal, Tangential>: a normal sub-model (the paper's linear
// spring-dashpot, Eqs. 1-2, or Hertz with Tsuji's damping) and a tangential sub-model (none,
// or the Cundall-Strack spring with a Coulomb limit, the same as LAMMPS gran/hooke/history).
// Its one pure function evaluate() takes the contact geometry, the relative motion of the
// two surfaces (spin included), the per-contact history (the tangential spring; empty for a
// frictionless law), the coefficients of this kind of contact and the time step, and returns
// the force on bead i, the torques on both beads and the energy stored in the contact.
//
// The same evaluate() serves bead-bead contacts and contacts with the side walls, the lid,
// the cylinder wall and the plate: a wall is a partner of infinite mass (reduced mass m_i,
// effective radius r_i, no lever arm, its own velocity: zero, or the plate's), with its
// own coefficients. Static flags (has_history, has_torque) let the loop skip what a law
// does not need, so the frictionless paper law costs what it did before it was a plug-in.
//
// Conventions: n is the unit normal pointing from the partner j to bead i; overlap delta > 0
// [m]; dv = v_i - v_j [m/s]; spins w [1/s] (core/vec.hpp: Spin<Dim>); the force returned is
// the force on bead i [N] (bead j gets its negative).
#include "vibrobed/core/vec.hpp"

#include <cmath>

namespace vibrobed {

/// The numbers one kind of contact (bead-bead, or bead-wall for one bead) needs. Their
/// meaning depends on the normal sub-model, as listed; unused fields are 0.
struct ContactCoefficients {
    /// Linear: spring constant K [N/m] (Eq. 1). Hertz: k_h = (4/3) E* [Pa]; the force is
    /// k_h sqrt(R*) delta^(3/2).
    double stiffness = 0.0;
    /// Linear: damping rate gamma [1/s] (Eq. 2: dashpot -gamma m_ij v_n, m_ij = 2 m_red).
    /// Hertz: Tsuji's dimensionless alpha (dashpot -alpha sqrt(m_red k_h sqrt(R*))
    /// delta^(1/4) v_n), fixed by the restitution.
    double damping = 0.0;
    /// Linear: tangential spring k_t [N/m]. Hertz (Mindlin's no-slip stiffness): 8 G* [Pa];
    /// k_t = 8 G* sqrt(R* delta).
    double tangential_stiffness = 0.0;
    /// Coulomb friction coefficient mu (dimensionless): |F_t| <= mu |F_n|.
    double friction = 0.0;
    /// Tangential damping rate gamma_t [1/s] (force -gamma_t m_ij g_t, the paper's convention
    /// for the normal dashpot; LAMMPS's gamma_t is 2 gamma_t).
    double tangential_damping = 0.0;
};

/// Geometry of one contact.
template <int Dim> struct ContactPoint {
    Vec<Dim> normal{};            ///< unit normal n from the partner to bead i
    double overlap = 0.0;         ///< penetration delta > 0 [m]
    double lever_i = 0.0;         ///< distance from bead i's centre to the contact point [m]
    double lever_j = 0.0;         ///< the same for the partner (0 for a wall) [m]
    double reduced_mass = 0.0;    ///< m_red = m_i m_j / (m_i + m_j) [kg] (m_i for a wall)
    double effective_radius = 0.0;///< R* = r_i r_j / (r_i + r_j) [m] (r_i for a wall)
};

/// Relative motion of the two surfaces.
template <int Dim> struct ContactMotion {
    Vec<Dim> dv{};    ///< v_i - v_j [m/s] (j: the wall's or plate's velocity for a wall)
    Spin<Dim> w_i{};  ///< spin of bead i [1/s]
    Spin<Dim> w_j{};  ///< spin of the partner [1/s] (0 for a wall)
};

/// What a contact does to its beads.
template <int Dim> struct ContactResult {
    Vec<Dim> force{};   ///< force on bead i [N]; the partner gets -force
    Spin<Dim> torque_i{};///< torque on bead i [N m]
    Spin<Dim> torque_j{};///< torque on the partner [N m]
    double energy = 0.0;///< elastic energy stored in the contact [J]
};

/// Per-contact memory of the tangential sub-model: the tangential spring xi [m].
template <int Dim> struct TangentialSpring {
    Vec<Dim> xi{};
};
/// No memory (frictionless laws).
struct NoHistory {};

/// Normal force magnitude F_n [N] (positive = repulsive), the stored energy [J] and the
/// tangential stiffness k_t [N/m] at this overlap.
struct NormalResult {
    double force = 0.0;
    double energy = 0.0;
    double tangential_stiffness = 0.0;
};

/// The paper's linear spring-dashpot (Eqs. 1, 2): F_n = K delta - gamma m_ij v_n with
/// m_ij = 2 m_red. Energy K delta^2 / 2. Tangential stiffness constant.
struct LinearSpringDashpot {
    static constexpr const char* name = "linear";
    [[nodiscard]] static constexpr NormalResult evaluate(const ContactCoefficients& c,
                                                         double overlap, double vn,
                                                         double reduced_mass, double) {
        return {c.stiffness * overlap - c.damping * (2.0 * reduced_mass) * vn,
                0.5 * c.stiffness * overlap * overlap, c.tangential_stiffness};
    }
};

/// Hertz with Tsuji's damping: F_n = k delta^(3/2) - alpha sqrt(m_red k) delta^(1/4) v_n with
/// k = (4/3) E* sqrt(R*) (Tsuji, Tanaka & Ishida, Powder Technol. 71, 239 (1992)); by
/// similarity the restitution depends on alpha alone, not on the impact speed
/// (contact/hertz.hpp calibrates alpha). Energy (2/5) k delta^(5/2). Mindlin's no-slip
/// tangential stiffness k_t = 8 G* sqrt(R* delta).
struct HertzTsuji {
    static constexpr const char* name = "hertz";
    [[nodiscard]] static NormalResult evaluate(const ContactCoefficients& c, double overlap,
                                               double vn, double reduced_mass,
                                               double effective_radius) {
        const double sr = std::sqrt(effective_radius);
        const double sd = std::sqrt(overlap);
        const double k = c.stiffness * sr;
        const double eta = c.damping * std::sqrt(reduced_mass * k * sd);
        return {k * overlap * sd - eta * vn, 0.4 * k * overlap * overlap * sd,
                c.tangential_stiffness * sr * sd};
    }
};

/// No tangential force.
struct Frictionless {
    static constexpr bool has_history = false;
    static constexpr bool has_torque = false;
    using History = NoHistory;
};

/// The Cundall-Strack tangential spring with a Coulomb limit, as LAMMPS gran/hooke/history
/// (the version in Debian 12) but second order in the time step (the spring that acts is
/// taken half a step back, see evaluate()): the spring xi grows by g_t dt, is projected
/// onto the current tangent plane (xi -= (xi.n) n, without restoring its length), the force is
/// F_t = -(k_t xi + gamma_t m_ij g_t); if |F_t| > mu |F_n| (F_n the whole normal force,
/// damping included) the force is scaled to mu |F_n| and the spring is set consistently,
/// xi = (mu |F_n| / |F_t|)(xi + gamma_t m_ij g_t / k_t) - gamma_t m_ij g_t / k_t.
/// g_t is the tangential relative velocity of the surfaces at the contact point,
/// g = v_i - v_j + n x (a_i w_i + a_j w_j) (a: lever arms), g_t = g - (g.n) n.
struct CoulombSpring {
    static constexpr bool has_history = true;
    static constexpr bool has_torque = true;
    template <int Dim> using History = TangentialSpring<Dim>;
};

template <class Normal, class Tangential> struct ContactLaw {
    using normal_model = Normal;
    using tangential_model = Tangential;
    static constexpr bool has_history = Tangential::has_history;
    static constexpr bool has_torque = Tangential::has_torque;
    template <int Dim>
    using History = std::conditional_t<Tangential::has_history, TangentialSpring<Dim>, NoHistory>;

    /// Force, torques and stored energy of one contact. history is updated (the spring
    /// grows) only when update is true: the engine passes false for force evaluations that
    /// are not a time step (the initial accelerations).
    template <int Dim, class H>
    [[nodiscard]] static ContactResult<Dim> evaluate(const ContactPoint<Dim>& p,
                                                     const ContactMotion<Dim>& m,
                                                     const ContactCoefficients& c, H& history,
                                                     double dt, bool update) {
        ContactResult<Dim> out;
        const double vn = dot(m.dv, p.normal);
        const NormalResult nr =
            Normal::evaluate(c, p.overlap, vn, p.reduced_mass, p.effective_radius);
        out.force = p.normal * nr.force;
        out.energy = nr.energy;
        if constexpr (Tangential::has_history) {
            // Tangential relative velocity of the surfaces at the contact point.
            Spin<Dim> lever_spin{};
            for (std::size_t k = 0; k < lever_spin.size(); ++k)
                lever_spin[k] = p.lever_i * m.w_i[k] + p.lever_j * m.w_j[k];
            Vec<Dim> g = m.dv - spin_cross(lever_spin, p.normal); // n x W = -(W x n)
            g -= p.normal * dot(g, p.normal);
            Vec<Dim>& xi = history.xi;
            if (update) xi += g * dt;
            if (update) xi -= p.normal * dot(xi, p.normal);
            // The spring that acts is xi - g dt/2 (physics.md, "Time step of the tangential
            // spring"): the integrators give the velocities at the step's end, so xi, grown
            // by g dt, runs ahead of the integral of g by g dt/2, which would act as a
            // numerical tangential damping k_t dt/2 (a sticking restitution of 0.95 instead
            // of 1 at t_c/50). Taking the spring half a step back makes its growth the
            // trapezoidal rule, second order as LAMMPS's (whose velocities are at the
            // half step). Evaluations that are no time step (update false) take xi as it is.
            const Vec<Dim> half = update ? g * (0.5 * dt) : Vec<Dim>{};
            Vec<Dim> spring = xi - half;
            const double kt = nr.tangential_stiffness;
            const double damp = c.tangential_damping * 2.0 * p.reduced_mass;
            Vec<Dim> ft = -(spring * kt + g * damp);
            const double fs = norm(ft);
            const double fn = c.friction * std::abs(nr.force);
            if (fs > fn) {
                const double s = fn / fs;
                if (update) {
                    if (kt > 0.0) {
                        const Vec<Dim> d = g * (damp / kt);
                        spring = (spring + d) * s - d;
                        xi = spring + half;
                    } else {
                        spring = Vec<Dim>{};
                        xi = Vec<Dim>{};
                    }
                }
                ft *= s;
            }
            out.force += ft;
            out.energy += 0.5 * kt * norm2(spring);
            // Torques of F_t acting at -a_i n on i and (its negative) at +a_j n on j.
            const Spin<Dim> t = lever_torque(p.normal, ft);
            for (std::size_t k = 0; k < t.size(); ++k) {
                out.torque_i[k] = -p.lever_i * t[k];
                out.torque_j[k] = -p.lever_j * t[k];
            }
        }
        return out;
    }
};

using LinearFrictionless = ContactLaw<LinearSpringDashpot, Frictionless>;
using LinearFrictional = ContactLaw<LinearSpringDashpot, CoulombSpring>;
using HertzFrictionless = ContactLaw<HertzTsuji, Frictionless>;
using HertzFrictional = ContactLaw<HertzTsuji, CoulombSpring>;

} // namespace vibrobed

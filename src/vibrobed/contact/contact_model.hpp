#pragma once
// The MD contact model derived from a scenario: which law (contact/contact_law.hpp), the
// coefficients of bead-bead contacts, and those of each bead's contacts with the walls and
// the plate (docs/physics.md gives the reasoning for every choice).
//
// Linear law (the paper's): one spring K and damping rate gamma for all bead pairs, fixed by
// (epsilon, t_c) at the reduced mass of two beads of diameter d0; for the walls and the
// plate, per bead i of mass m_i, K_w,i = m_i (omega^2 + gamma_w^2) with omega = pi/t_c and
// gamma_w = -ln(epsilon_w)/t_c, so that every bead-wall contact lasts t_c and has
// restitution epsilon_w. Tangential spring k_t = ratio K (walls: ratio K_w,i).
//
// Hertz law: from (E, nu) the effective moduli E* = E / (2 (1 - nu^2)) and Mindlin's
// G* = E / (4 (1 + nu)(2 - nu)) of two beads, and for a bead on a wall
// 1/E* = (1 - nu^2)/E + (1 - nu_w^2)/E_w (rigid: E_w = infinity), likewise G*; or, from
// contact_time, the k = (4/3) E* sqrt(R*) for which a d0-d0 contact at reference_speed lasts
// t_c (and per bead the wall k for which its wall contact lasts t_c at that speed). Tsuji's
// alpha from epsilon (and epsilon_w), contact/hertz.hpp.
#include "vibrobed/contact/contact_law.hpp"
#include "vibrobed/contact/hertz.hpp"
#include "vibrobed/contact/spring_dashpot.hpp"
#include "vibrobed/scenario/scenario.hpp"

#include <variant>

namespace vibrobed {

/// The four MD laws; the engine visits this once per step and runs one loop per law.
using MdContactLaw = std::variant<LinearFrictionless, LinearFrictional, HertzFrictionless,
                                  HertzFrictional>;

struct MdContactModel {
    NormalLaw normal = NormalLaw::linear;
    bool frictional = false;
    /// Bead-bead coefficients (Hertz: per unit sqrt(R*); see ContactCoefficients).
    ContactCoefficients pair;
    /// The law to run.
    [[nodiscard]] MdContactLaw law() const;

    /// Coefficients of a bead of mass m [kg] and radius r [m] against a wall or the plate.
    [[nodiscard]] ContactCoefficients wall(double mass, double radius) const;

    // What wall() is made of (fixed for the run).
    double wall_damping = 0.0;            ///< linear: gamma_w [1/s]; Hertz: alpha_w
    double wall_stiffness_per_mass = 0.0; ///< linear: K_w,i / m_i [1/s^2]; Hertz (t_c form): k_w,i / m_i [N/(m^1.5 kg)]
    double wall_stiffness = 0.0;          ///< Hertz (E form): (4/3) E*_w [Pa]
    double wall_tangential = 0.0;         ///< Hertz (E form): 8 G*_w [Pa]; Hertz (t_c form): 8 G*/((4/3) E*) [1]
    double tangential_ratio = 0.0;        ///< linear: k_t / K [1]
    double wall_friction = 0.0;           ///< mu_w [1]
    double tangential_damping = 0.0;      ///< gamma_t [1/s]

    /// Reduced mass of two beads of diameter d0 [kg], and their R* = d0/4 [m].
    double reference_reduced_mass = 0.0;
    double reference_effective_radius = 0.0;
    /// Hertz: the dimensionless collisions behind alpha and alpha_w.
    HertzCollision hertz_pair{}, hertz_wall{};
};

/// Builds the model of a validated scenario. Throws InputError when the scenario gives
/// neither a contact time nor a modulus (the MD engine needs one).
[[nodiscard]] MdContactModel make_md_contact_model(const Scenario& scenario);

/// Duration [s] of a head-on bead-bead contact of reduced mass m [kg] and R* [m] at normal
/// impact speed v [m/s] (linear: independent of v and R*).
[[nodiscard]] double md_contact_time(const MdContactModel& model, double reduced_mass,
                                     double effective_radius, double speed);
/// Largest overlap [m] of that contact.
[[nodiscard]] double md_max_overlap(const MdContactModel& model, double reduced_mass,
                                    double effective_radius, double speed);

/// The largest impact speed [m/s] the scenario is expected to reach, for the Hertz time step:
/// max(reference_speed, 2 ((1 + eps_w) A0 omega + v_init)), where v_init [m/s] bounds the
/// speeds of the initial state (the runner passes max |v| + sqrt(2 g z_top) of the beads it
/// built): a bead leaves the plate with at most (1 + eps_w) A0 omega relative to the lab, a
/// bead released at rest cannot fall faster than from its height, and two beads approach
/// with at most twice the speed of one.
[[nodiscard]] double md_speed_bound(const Scenario& scenario, double initial_speed_bound);

/// Shortest contact time [s] over the diameter range (the time-step limit): linear, the
/// pair contact time at the smallest reduced mass (independent of the speed); Hertz, the
/// shorter of the bead-bead and bead-wall contacts of the smallest beads at md_speed_bound.
[[nodiscard]] double md_min_contact_time(const Scenario& scenario, double initial_speed_bound);

/// How much faster than the normal motion a sticking Hertz-Mindlin contact oscillates
/// tangentially, omega_t/omega_n >= 1 (1 when no Hertz contact has friction, and in 1D).
/// At one overlap delta the tangential stiffness is k_t = 8 G* sqrt(R* delta), the normal
/// one dF/d delta = (3/2) k_h sqrt(R* delta), and the tangential effective mass is
/// m_red q/(1 + q) (q the inertia factor), so omega_t/omega_n = sqrt(k_t/(dF/d delta)
/// (1 + q)/q) whatever the overlap: about 1.7 for spheres of nu = 0.3, 1.6 for disks. The
/// larger of the pairs' and the walls' (those with mu > 0). The linear law's tangential
/// spring is the user's k_t = kappa K (2/7 K oscillates at the normal frequency), checked
/// by the pre-flight instead.
[[nodiscard]] double md_tangential_frequency_ratio(const Scenario& scenario);

} // namespace vibrobed

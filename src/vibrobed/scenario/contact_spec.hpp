#pragma once
// ContactSpec: what the user says about collisions (scenario table [contact]); the contact
// module derives every engine's coefficients from it (contact/contact_model.hpp).
#include "vibrobed/core/error.hpp"

#include <optional>
#include <string>
#include <vector>

namespace vibrobed {

/// Normal contact law of the MD engine.
enum class NormalLaw {
    linear, ///< the paper's spring-dashpot (Eqs. 1, 2)
    hertz,  ///< Hertz, F = (4/3) E* sqrt(R*) delta^(3/2), with Tsuji's damping
};

struct ContactSpec {
    /// Normal restitution coefficient epsilon of bead-bead collisions (dimensionless, (0,1]).
    double restitution = 0.0;
    /// Normal restitution coefficient epsilon_w of bead-wall and bead-plate collisions
    /// (dimensionless, (0,1]).
    double wall_restitution = 0.0;
    /// Contact duration t_c [s] of a bead-bead collision (Eq. 8; Hertz: at the impact speed
    /// reference_speed); in ED the TC-model time. 0 means "not given" (then, for Hertz, the
    /// contact time follows from youngs_modulus; ED without the TC model needs none).
    double contact_time = 0.0;

    NormalLaw model = NormalLaw::linear;
    /// Hertz: Young's modulus E [Pa] and Poisson ratio nu (dimensionless, in (-1, 0.5)) of
    /// the beads, given together (instead of contact_time).
    std::optional<double> youngs_modulus;
    std::optional<double> poisson_ratio;
    /// Hertz: E [Pa] and nu of the walls and the plate, given together; not given = rigid.
    std::optional<double> wall_youngs_modulus;
    std::optional<double> wall_poisson_ratio;
    /// Hertz: the impact speed [m/s] at which contact_time holds and at which `check` reports
    /// the contact time and the largest overlap (default 1 m/s).
    double reference_speed = 1.0;

    /// Coulomb friction coefficient mu of bead-bead contacts (dimensionless, >= 0; 0 =
    /// frictionless, the paper's model).
    double friction = 0.0;
    /// mu_w of bead-wall and bead-plate contacts; not given = friction.
    std::optional<double> wall_friction;
    /// Linear law: tangential spring k_t / K (dimensionless, > 0; default 2/7, for which the
    /// tangential and normal oscillations of a sphere with I = 2/5 m r^2 have equal
    /// periods). Given only with friction.
    std::optional<double> tangential_stiffness_ratio;
    /// Tangential damping rate gamma_t [1/s]: force -gamma_t m_ij g_t (default 0). Given only
    /// with friction.
    std::optional<double> tangential_damping;

    /// The paper's frictionless linear contact: restitution epsilon, wall restitution
    /// epsilon_w and contact time t_c [s] (0: none, for ED without the TC model).
    [[nodiscard]] static ContactSpec linear(double restitution, double wall_restitution,
                                            double contact_time) {
        ContactSpec c;
        c.restitution = restitution;
        c.wall_restitution = wall_restitution;
        c.contact_time = contact_time;
        return c;
    }

    /// mu_w in use [1].
    [[nodiscard]] double wall_friction_value() const { return wall_friction.value_or(friction); }
    /// Whether any contact has friction (then beads exchange torques).
    [[nodiscard]] bool frictional() const { return friction > 0.0 || wall_friction_value() > 0.0; }
    /// k_t / K in use [1].
    [[nodiscard]] double tangential_stiffness_ratio_value() const {
        return tangential_stiffness_ratio.value_or(2.0 / 7.0);
    }
    /// gamma_t in use [1/s].
    [[nodiscard]] double tangential_damping_value() const { return tangential_damping.value_or(0.0); }
};

/// Range and consistency rules of the [contact] keys (Scenario::problems adds them); empty
/// when valid. Engine-specific requirements (MD needs a contact time or a modulus) are
/// checked by the caller that knows the engine.
std::vector<InputError> contact_problems(const ContactSpec& contact);

} // namespace vibrobed

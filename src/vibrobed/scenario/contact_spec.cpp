#include "vibrobed/scenario/contact_spec.hpp"

#include <cmath>
#include <fmt/format.h>

namespace vibrobed {

std::vector<InputError> contact_problems(const ContactSpec& c) {
    std::vector<InputError> out;
    auto bad = [&](const char* key, double v, std::string rule) {
        out.emplace_back(std::string("contact.") + key, number_text(v), std::move(rule));
    };
    if (!(c.restitution > 0.0 && c.restitution <= 1.0))
        bad("restitution", c.restitution, "must be in (0, 1]");
    if (!(c.wall_restitution > 0.0 && c.wall_restitution <= 1.0))
        bad("wall_restitution", c.wall_restitution, "must be in (0, 1]");
    if (!(c.contact_time >= 0.0 && std::isfinite(c.contact_time)))
        bad("contact_time", c.contact_time, "must be > 0 [s]");
    if (!(c.friction >= 0.0 && std::isfinite(c.friction)))
        bad("friction", c.friction, "must be >= 0 (Coulomb coefficient mu; 0 = frictionless)");
    if (c.wall_friction && !(*c.wall_friction >= 0.0 && std::isfinite(*c.wall_friction)))
        bad("wall_friction", *c.wall_friction, "must be >= 0 (Coulomb coefficient of walls and plate)");
    if (!c.frictional()) {
        if (c.tangential_stiffness_ratio)
            bad("tangential_stiffness_ratio", *c.tangential_stiffness_ratio,
                "only with contact.friction > 0 or contact.wall_friction > 0 (no contact would "
                "use it)");
        if (c.tangential_damping)
            bad("tangential_damping", *c.tangential_damping,
                "only with contact.friction > 0 or contact.wall_friction > 0 (no contact would "
                "use it)");
    }
    if (c.tangential_stiffness_ratio &&
        !(*c.tangential_stiffness_ratio > 0.0 && std::isfinite(*c.tangential_stiffness_ratio)))
        bad("tangential_stiffness_ratio", *c.tangential_stiffness_ratio, "must be > 0 (k_t / K)");
    if (c.tangential_stiffness_ratio && c.model == NormalLaw::hertz)
        bad("tangential_stiffness_ratio", *c.tangential_stiffness_ratio,
            "not with model = \"hertz\" (its tangential spring is Mindlin's, from E and nu)");
    if (c.tangential_damping &&
        !(*c.tangential_damping >= 0.0 && std::isfinite(*c.tangential_damping)))
        bad("tangential_damping", *c.tangential_damping, "must be >= 0 [1/s]");

    const bool hertz = c.model == NormalLaw::hertz;
    auto modulus = [&](const char* key, const std::optional<double>& e) {
        if (!e) return;
        if (!hertz) bad(key, *e, "only with contact.model = \"hertz\"");
        else if (!(*e > 0.0 && std::isfinite(*e))) bad(key, *e, "must be > 0 [Pa]");
    };
    auto poisson = [&](const char* key, const std::optional<double>& nu) {
        if (!nu) return;
        if (!hertz) bad(key, *nu, "only with contact.model = \"hertz\"");
        else if (!(*nu > -1.0 && *nu < 0.5)) bad(key, *nu, "must be in (-1, 0.5)");
    };
    modulus("youngs_modulus", c.youngs_modulus);
    poisson("poisson_ratio", c.poisson_ratio);
    modulus("wall_youngs_modulus", c.wall_youngs_modulus);
    poisson("wall_poisson_ratio", c.wall_poisson_ratio);
    if (hertz) {
        if (c.youngs_modulus && c.contact_time > 0.0)
            bad("youngs_modulus", *c.youngs_modulus,
                "give either youngs_modulus and poisson_ratio, or contact_time, not both");
        if (c.youngs_modulus && !c.poisson_ratio)
            out.push_back(InputError::missing("contact.poisson_ratio",
                                              "required with contact.youngs_modulus (nu, in (-1, 0.5))"));
        if (c.wall_youngs_modulus.has_value() != c.wall_poisson_ratio.has_value())
            out.push_back(InputError::missing(
                c.wall_youngs_modulus ? "contact.wall_poisson_ratio" : "contact.wall_youngs_modulus",
                "contact.wall_youngs_modulus and contact.wall_poisson_ratio go together (neither: "
                "rigid walls and plate)"));
        if (c.wall_youngs_modulus && !c.youngs_modulus)
            bad("wall_youngs_modulus", *c.wall_youngs_modulus,
                "needs contact.youngs_modulus (with contact_time the walls have their own contact "
                "time, as in the linear law)");
        if (!c.youngs_modulus && c.frictional() && !c.poisson_ratio)
            out.push_back(InputError::missing(
                "contact.poisson_ratio",
                "required by Hertz with friction (Mindlin's tangential stiffness 8 G* sqrt(R* "
                "delta) needs nu; E* follows from contact_time)"));
        if (!c.youngs_modulus && c.poisson_ratio && !c.frictional())
            bad("poisson_ratio", *c.poisson_ratio,
                "with contact_time only used by friction (Mindlin's stiffness); no contact "
                "would use it");
        if (!(c.reference_speed > 0.0 && std::isfinite(c.reference_speed)))
            bad("reference_speed", c.reference_speed, "must be > 0 [m/s]");
    }
    return out;
}

} // namespace vibrobed

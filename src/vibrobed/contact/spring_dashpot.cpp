#include "vibrobed/contact/spring_dashpot.hpp"


#include <fmt/format.h>
#include <stdexcept>

namespace vibrobed {

SpringDashpot SpringDashpot::from_restitution_and_contact_time(double restitution,
                                                               double contact_time,
                                                               double reduced_mass) {
    // The scenario's ranges are checked where they are read (contact_problems); these are
    // preconditions of the function.
    if (!(restitution > 0.0 && restitution <= 1.0) || !(contact_time > 0.0) ||
        !(reduced_mass > 0.0))
        throw std::invalid_argument(fmt::format(
            "SpringDashpot: needs eps in (0, 1], t_c > 0, m_red > 0 (got {}, {}, {})",
            restitution, contact_time, reduced_mass));
    const double omega = std::numbers::pi / contact_time;
    const double gamma = -std::log(restitution) / contact_time;
    return SpringDashpot{reduced_mass * (omega * omega + gamma * gamma), gamma};
}

SpringDashpot SpringDashpot::from_stiffness_per_mass(double stiffness_per_mass, double damping_rate,
                                                     double reduced_mass) {
    if (!(damping_rate >= 0.0) || !(stiffness_per_mass > damping_rate * damping_rate))
        throw std::invalid_argument(fmt::format(
            "SpringDashpot: needs gamma >= 0 and K/m_red > gamma^2 (got {}, {})",
            stiffness_per_mass, damping_rate));
    return SpringDashpot{stiffness_per_mass * reduced_mass, damping_rate};
}

double SpringDashpot::damped_frequency(double reduced_mass) const {
    const double w2 = stiffness / reduced_mass - damping_rate * damping_rate;
    if (!(w2 > 0.0)) throw std::domain_error("SpringDashpot: overdamped contact (omega^2 <= 0)");
    return std::sqrt(w2);
}

double SpringDashpot::max_overlap(double impact_speed, double reduced_mass) const {
    const double w0 = natural_frequency(reduced_mass);
    const double w = damped_frequency(reduced_mass);
    return impact_speed / w0 * std::exp(-(damping_rate / w) * std::asin(w / w0));
}

} // namespace vibrobed

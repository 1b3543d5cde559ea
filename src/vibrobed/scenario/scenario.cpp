#include "vibrobed/scenario/scenario.hpp"

#include "vibrobed/core/error.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>

namespace vibrobed {

double Scenario::mass_of(double d) const {
    return particles.density * std::numbers::pi * d * d * d / 6.0;
}
double Scenario::min_diameter() const {
    return particles.diameter * (1.0 - 0.5 * particles.polydispersity);
}
double Scenario::max_diameter() const {
    return particles.diameter * (1.0 + 0.5 * particles.polydispersity);
}

std::vector<std::string> Scenario::problems() const {
    std::vector<std::string> out;
    auto bad = [&](std::string s) { out.push_back(std::move(s)); };
    const auto& p = particles;
    if (dim < 1 || dim > 3)
        bad(InputError("dimension", fmt::format("{}", dim),
                       "must be 1 (a column), 2 (the paper's box) or 3")
                .what());
    if (p.initial != InitialPlacement::file && p.count < 1)
        bad(fmt::format("particles.count = {}: must be >= 1", p.count));
    if (!(p.diameter > 0.0 && std::isfinite(p.diameter)))
        bad(fmt::format("particles.diameter = {}: must be > 0 [m]", p.diameter));
    if (!(p.polydispersity >= 0.0 && p.polydispersity < 1.0))
        bad(fmt::format("particles.polydispersity = {}: must be in [0, 1)", p.polydispersity));
    if (!(p.density > 0.0 && std::isfinite(p.density)))
        bad(fmt::format("particles.density = {}: must be > 0 [kg/m^3]", p.density));
    if (!(p.random_height_factor >= 1.0))
        bad(fmt::format("particles.random_height_factor = {}: must be >= 1",
                        p.random_height_factor));
    if (!(p.initial_speed >= 0.0 && std::isfinite(p.initial_speed)))
        bad(fmt::format("particles.initial_speed = {}: must be >= 0 [m/s]", p.initial_speed));
    if (!(p.inertia_factor > 0.0 && p.inertia_factor <= 1.0))
        bad(fmt::format("particles.inertia_factor = {}: must be in (0, 1] (I = q m r^2; 0.4 for "
                        "spheres, 0.5 for disks)",
                        p.inertia_factor));
    if (p.initial_velocity == InitialVelocity::random && !(p.initial_speed > 0.0))
        bad(fmt::format("particles.initial_speed = {}: must be > 0 [m/s] when "
                        "initial_velocity = \"random\"",
                        p.initial_speed));

    if (dim >= 1 && dim <= 3)
        for (const auto& e : box_problems(box, dim, p.diameter > 0.0 ? max_diameter() : 0.0))
            bad(e.what());
    if (!(gravity >= 0.0 && std::isfinite(gravity)))
        bad(fmt::format("gravity.g = {}: must be >= 0 [m/s^2] (it acts along -z)", gravity));
    if (!(drive.amplitude >= 0.0 && std::isfinite(drive.amplitude)))
        bad(fmt::format("drive.amplitude = {}: must be >= 0 [m]", drive.amplitude));
    if (!(drive.frequency >= 0.0 && std::isfinite(drive.frequency)))
        bad(fmt::format("drive.frequency = {}: must be >= 0 [1/s]", drive.frequency));
    if (drive.amplitude > 0.0 && !box.has_plate())
        bad(fmt::format("drive.amplitude = {}: a drive needs bottom = \"plate\"",
                        drive.amplitude));
    for (const auto& e : contact_problems(contact)) bad(e.what());
    return out;
}

void Scenario::validate() const {
    // The contact rules are structured (key, value, rule): raise the first as it is.
    for (const auto& e : contact_problems(contact)) throw e;
    const auto list = problems();
    if (list.empty()) return;
    std::string msg = list.front();
    for (std::size_t i = 1; i < list.size(); ++i) msg += "; " + list[i];
    throw InputError(msg);
}

} // namespace vibrobed

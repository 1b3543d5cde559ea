#include "vibrobed/scenario/scenario.hpp"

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

namespace {

bool finite_positive(double v) { return v > 0.0 && std::isfinite(v); }
/// A positive normal double: neither 0, nor subnormal, nor infinite, nor NaN.
bool positive_normal(double v) { return v > 0.0 && std::isnormal(v); }
std::string num(double v) { return number_text(v); }

} // namespace

std::vector<InputError> Scenario::problems() const {
    std::vector<InputError> out;
    auto bad = [&](const std::string& key, const std::string& value, const std::string& rule) {
        out.emplace_back(key, value, rule);
    };
    const auto& p = particles;
    if (dim < 1 || dim > 3)
        bad("dimension", number_text(dim), "must be 1 (a column), 2 (the paper's box) or 3");
    if (p.initial != InitialPlacement::file && p.count < 1)
        bad("particles.count", number_text(p.count), "must be >= 1");
    if (!finite_positive(p.diameter))
        bad("particles.diameter", num(p.diameter), "must be finite and > 0 [m]");
    if (!(p.polydispersity >= 0.0 && p.polydispersity < 1.0))
        bad("particles.polydispersity", num(p.polydispersity), "must be in [0, 1)");
    if (!finite_positive(p.density))
        bad("particles.density", num(p.density), "must be finite and > 0 [kg/m^3]");
    // The masses of the smallest and largest beads must be ordinary numbers: m = rho pi d^3/6
    // underflows to 0 for d ~ 1e-103 m and overflows for rho d^3 ~ 1e308.
    if (finite_positive(p.diameter) && finite_positive(p.density) && p.polydispersity >= 0.0 &&
        p.polydispersity < 1.0) {
        const double m_min = mass_of(min_diameter()), m_max = mass_of(max_diameter());
        if (!positive_normal(m_min) || !positive_normal(m_max)) {
            // Blame the diameter when its cube alone under- or overflows, else the density.
            const double d3_min = std::pow(min_diameter(), 3.0), d3_max = std::pow(max_diameter(), 3.0);
            const bool diameter_fault = !std::isnormal(d3_min) || !std::isfinite(d3_max);
            bad(diameter_fault ? "particles.diameter" : "particles.density",
                num(diameter_fault ? p.diameter : p.density),
                fmt::format("gives a bead mass rho_s pi d^3/6 between {} and {} kg: it must be a "
                            "normal positive number",
                            num(m_min), num(m_max)));
        }
    }
    if (!(p.random_height_factor >= 1.0 && std::isfinite(p.random_height_factor)))
        bad("particles.random_height_factor", num(p.random_height_factor),
            "must be finite and >= 1");
    if (!(p.initial_speed >= 0.0 && std::isfinite(p.initial_speed)))
        bad("particles.initial_speed", num(p.initial_speed), "must be finite and >= 0 [m/s]");
    if (!(p.inertia_factor > 0.0 && p.inertia_factor <= 1.0))
        bad("particles.inertia_factor", num(p.inertia_factor),
            "must be in (0, 1] (I = q m r^2; 0.4 for spheres, 0.5 for disks)");
    if (p.initial_velocity == InitialVelocity::random && !(p.initial_speed > 0.0))
        bad("particles.initial_speed", num(p.initial_speed),
            "must be > 0 [m/s] when initial_velocity = \"random\"");

    const bool diameter_ok =
        finite_positive(p.diameter) && p.polydispersity >= 0.0 && p.polydispersity < 1.0;
    const double dmax = diameter_ok ? max_diameter() : 0.0;
    if (dim >= 1 && dim <= 3) {
        const auto box_list = box_problems(box, dim, dmax);
        out.insert(out.end(), box_list.begin(), box_list.end());
        if (box_list.empty() && diameter_ok) {
            // Boxes are at most this many largest diameters wide, deep or high: cell grids,
            // lattice rows and profiles are then counted in ordinary integers
            // (docs/reliability.md).
            constexpr double max_extent = max_box_extent_in_diameters;
            auto at_most = [&](const char* key, double v) {
                if (v > max_extent * dmax)
                    bad(key, num(v),
                        fmt::format("must be at most {:.0e} bead diameters ({} m)", max_extent,
                                    num(max_extent * dmax)));
            };
            at_most("box.width", box.width);
            at_most("box.depth", box.depth);
            at_most("box.radius", box.radius);
            at_most("box.height", box.height);
            // In 2D between walls the lattice rows hold floor(L/d) and floor(L/d) - 1 beads:
            // below two diameters there is no triangular packing and n_b = L/d0 - 1/2 of
            // Eq. 14 is meaningless (0.5 for L = d0, giving a negative delta_h).
            if (dim == 2 && !box.periodic_sides() && box.width < 2.0 * dmax)
                bad("box.width", num(box.width),
                    fmt::format("between side walls in 2D it must be at least two bead "
                                "diameters (2 d_max = {} m): with one bead per row there is no "
                                "triangular packing, and Eq. 14's n_b = L/d0 - 1/2 is "
                                "meaningless",
                                num(2.0 * dmax)));
            // In 3D between walls the same holds across each horizontal extent: a floor
            // narrower than two diameters holds no hexagonal layer, and n_b (the corrected
            // floor area over A1) drops to zero or below (a tube of one diameter: n_b = 0,
            // h_cm0 undefined; just above it a resting height many times the true one).
            if (dim == 3 && box.cylinder() && box.radius < dmax)
                bad("box.radius", num(box.radius),
                    fmt::format("must be at least one bead diameter (d_max = {} m): a narrower "
                                "tube holds no hexagonal layer, and n_b = pi (R - d0/2)^2 / A1 "
                                "of h_cm0 is meaningless",
                                num(dmax)));
            if (dim == 3 && !box.cylinder() && !box.periodic_sides())
                for (const auto& [key, v] : {std::pair{"box.width", box.width},
                                             std::pair{"box.depth", box.depth_or_width()}})
                    if (v < 2.0 * dmax && (key[4] == 'w' || box.depth > 0.0))
                        bad(key, num(v),
                            fmt::format("between side walls in 3D it must be at least two bead "
                                        "diameters (2 d_max = {} m): a narrower floor holds no "
                                        "hexagonal layer, and its n_b of h_cm0 is meaningless",
                                        num(2.0 * dmax)));
        }
    }
    if (!(gravity >= 0.0 && std::isfinite(gravity)))
        bad("gravity.g", num(gravity), "must be finite and >= 0 [m/s^2] (it acts along -z)");
    if (!(drive.amplitude >= 0.0 && std::isfinite(drive.amplitude)))
        bad("drive.amplitude", num(drive.amplitude), "must be finite and >= 0 [m]");
    if (!(drive.frequency >= 0.0 && std::isfinite(drive.frequency)))
        bad("drive.frequency", num(drive.frequency),
            "must be finite and >= 0 [1/s] (0 = no drive)");
    if (drive.amplitude > 0.0 && !box.has_plate())
        bad("drive.amplitude", num(drive.amplitude), "a drive needs bottom = \"plate\"");
    // Derived: the plate's peak speed A0 omega and acceleration A0 omega^2.
    if (std::isfinite(drive.amplitude) && std::isfinite(drive.frequency)) {
        const double v = drive.max_speed(), a = drive.max_acceleration();
        if (!std::isfinite(v) || !std::isfinite(a))
            bad("drive.amplitude", num(drive.amplitude),
                fmt::format("with drive.frequency = {} gives a plate speed A0 omega = {} m/s and "
                            "acceleration A0 omega^2 = {} m/s^2, which must be finite",
                            num(drive.frequency), num(v), num(a)));
    }
    const auto contact_list = contact_problems(contact);
    out.insert(out.end(), contact_list.begin(), contact_list.end());
    // Derived: the linear law's K/m_red = (pi^2 + ln^2 epsilon)/t_c^2 (Eq. 9) must be an
    // ordinary number for either engine (ED's TC model and the derived parameters use it).
    if (contact_list.empty() && contact.model == NormalLaw::linear && contact.contact_time > 0.0) {
        const double l = std::log(contact.restitution);
        const double k = (std::numbers::pi * std::numbers::pi + l * l) /
                         (contact.contact_time * contact.contact_time);
        if (!std::isnormal(k))
            bad("contact.contact_time", num(contact.contact_time),
                fmt::format("gives K/m_red = (pi^2 + ln^2 epsilon)/t_c^2 = {} 1/s^2: it must be "
                            "a normal positive number",
                            num(k)));
    }
    return out;
}

void Scenario::validate() const {
    auto list = problems();
    if (!list.empty()) throw list.front();
}

} // namespace vibrobed

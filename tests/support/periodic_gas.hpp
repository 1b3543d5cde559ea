#pragma once
// Shared set-up of the kinetic-theory tests: a gas of equal beads in a periodic square or
// cube without gravity or plate.
#include "vibrobed/scenario/scenario.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>

namespace vibrobed::test {

/// n beads of diameter d [m] at area (2D) or volume (3D) fraction phi, random positions and
/// velocities (speed 1 m/s), restitution eps, in a periodic square (cube) of side
/// periodic_gas_side(n, d, phi) without gravity.
template <int Dim> inline double periodic_gas_side(std::size_t n, double d, double phi) {
    static_assert(Dim == 2 || Dim == 3);
    const double N = static_cast<double>(n);
    return Dim == 2 ? std::sqrt(N * std::numbers::pi * d * d / (4.0 * phi))
                    : std::cbrt(N * std::numbers::pi * d * d * d / (6.0 * phi));
}
template <int Dim>
inline Scenario periodic_gas(std::size_t n, double d, double phi, double eps, std::uint64_t seed) {
    const double side = periodic_gas_side<Dim>(n, d, phi);
    Scenario s;
    s.dim = Dim;
    s.seed = seed;
    s.particles.count = n;
    s.particles.diameter = d;
    s.particles.initial = InitialPlacement::random;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 1.0;
    s.box.width = side;
    if (Dim == 3) s.box.depth = side;
    s.box.height = side;
    s.box.sides = SideBoundary::periodic;
    s.box.bottom = BottomBoundary::periodic;
    s.box.top = TopBoundary::periodic;
    s.contact = ContactSpec::linear(eps, 1.0, 0.0);
    s.gravity = 0.0;
    return s;
}

} // namespace vibrobed::test

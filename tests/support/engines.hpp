#pragma once
// Shared set-up for tests that run the same physics through both engines: one engine
// description per engine (how to build it, its tolerances), small scenarios in every
// dimension and container, and energies of a snapshot. A typed test over
// ::testing::Types<support::Md, support::Ed> then asserts the same law for both, each with
// its own tolerance.
#include "vibrobed/ed/ed_engine.hpp"
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>

namespace vibrobed::support {

constexpr double kD0 = 1e-3; ///< bead diameter d0 [m] (the paper's)
constexpr double kG = 9.81;  ///< gravity g [m/s^2]

/// Kinetic + gravitational + contact-spring energy [J] of a snapshot (the springs are 0 in
/// ED).
template <int Dim> double total_energy(const Snapshot<Dim> &s, double g) {
    return kinetic_energy(s) + potential_energy(s, g) + s.elastic_energy;
}

/// Elastic beads (eps = eps_w = 1) with contact time t_c [s] on a resting plate under
/// gravity, placed at random with random velocities of RMS speed `speed` [m/s].
inline Scenario elastic_bed(int dim, std::size_t n, double t_c, double speed) {
    Scenario s;
    s.dim = dim;
    s.particles.count = n;
    s.particles.diameter = kD0;
    s.particles.initial = InitialPlacement::random;
    s.particles.random_height_factor = 3.0;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = speed;
    s.contact = {1.0, 1.0, t_c};
    s.gravity = kG;
    return s;
}

/// A 3D box W x D [in d0] with walls, or a vertical cylinder of radius R = width/2 [in d0].
inline Box box_3d(double width_d0, double depth_d0) {
    Box b;
    b.width = width_d0 * kD0;
    b.depth = depth_d0 * kD0;
    return b;
}
inline Box cylinder_3d(double radius_d0) {
    Box b;
    b.shape = BoxShape::cylinder;
    b.radius = radius_d0 * kD0;
    return b;
}

/// The MD engine: Gear-5 at t_c/200 (energy is conserved to O(dt^2) per contact, the linear
/// spring's kink; docs in tests/property/test_md_conservation.cpp).
struct Md {
    static constexpr const char *name = "md";
    template <int Dim> using Engine = MdEngine<Dim>;
    /// Relative energy tolerance over the runs of these tests.
    static constexpr double energy_tolerance = 1e-4;
    template <int Dim>
    static MdEngine<Dim> make(const Scenario &s, const ParticleState<Dim> &init) {
        MdOptions o;
        o.timestep = s.contact.contact_time / 200.0;
        return MdEngine<Dim>(s, o, init);
    }
    static PackingOptions packing() { return {}; }
};

/// The ED engine without the TC model (elastic collisions need none).
struct Ed {
    static constexpr const char *name = "ed";
    template <int Dim> using Engine = EdEngine<Dim>;
    /// Every event conserves energy exactly; only rounding accumulates.
    static constexpr double energy_tolerance = 1e-10;
    template <int Dim>
    static EdEngine<Dim> make(const Scenario &s, const ParticleState<Dim> &init) {
        EdOptions o;
        o.tc_model = false;
        return EdEngine<Dim>(s, o, init);
    }
    static PackingOptions packing() { return {.play = ed_lattice_play}; }
};

/// Largest relative deviation of the total energy from its initial value, sampled every
/// `interval` [s] up to time `t_end` [s].
template <class E> double worst_energy_drift(E &engine, double g, double t_end, double interval) {
    const double e0 = total_energy(engine.snapshot(), g);
    double worst = 0.0;
    for (double t = interval; t <= t_end * (1.0 + 1e-12); t += interval) {
        engine.advance_to(t);
        worst = std::max(worst, std::abs(total_energy(engine.snapshot(), g) - e0) / std::abs(e0));
    }
    return worst;
}

} // namespace vibrobed::support

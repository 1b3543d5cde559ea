#pragma once
// Both engines behind one test interface, for the tests whose physics is the same for MD and
// ED (bounces, conservation laws): EngineTraits<E> builds an engine from a scenario and an
// initial state, and states the engine's tolerances (ED is exact to rounding, MD to the
// discretisation of its time step).
#include "vibrobed/ed/ed_engine.hpp"
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/observe/sampler.hpp"

#include <cmath>
#include <cstddef>
#include <string>

namespace vibrobed::test {

template <class E> struct EngineTraits;

template <int Dim> struct EngineTraits<MdEngine<Dim>> {
    static constexpr int dim = Dim;
    static constexpr const char* name = "md";
    /// dt = t_c / steps_per_contact; t_c from the scenario.
    static MdEngine<Dim> make(const Scenario& s, const ParticleState<Dim>& init,
                              double steps_per_contact = 50.0) {
        MdOptions o;
        o.timestep = md_min_contact_time(s, 0.0) / steps_per_contact;
        return MdEngine<Dim>(s, o, init);
    }
    /// Relative tolerance of a bounce-height ratio (the contact shifts each apex by O(x_max)).
    static constexpr double bounce_tolerance = 0.005;
    /// Relative energy drift allowed over the elastic-bed run (O(dt^2) per contact at
    /// dt = t_c/200).
    static constexpr double energy_tolerance = 1e-4;
    static constexpr double energy_steps_per_contact = 200.0;
    /// Momentum drift relative to sum m|v| (rounding of the pair forces).
    static constexpr double momentum_tolerance = 1e-12;
};

template <int Dim> struct EngineTraits<EdEngine<Dim>> {
    static constexpr int dim = Dim;
    static constexpr const char* name = "ed";
    static EdEngine<Dim> make(const Scenario& s, const ParticleState<Dim>& init, double = 0.0) {
        EdOptions o;
        o.tc_model = s.contact.contact_time > 0.0;
        return EdEngine<Dim>(s, o, init);
    }
    static constexpr double bounce_tolerance = 1e-9;
    static constexpr double energy_tolerance = 1e-10;
    static constexpr double energy_steps_per_contact = 0.0;
    static constexpr double momentum_tolerance = 1e-13;
};

/// One bead of diameter d at r with velocity v (mass from the scenario's density).
template <int Dim>
ParticleState<Dim> one_bead(const Scenario& s, const Vec<Dim>& r, const Vec<Dim>& v) {
    ParticleState<Dim> st;
    st.position = {r};
    st.velocity = {v};
    st.diameter = {s.particles.diameter};
    st.mass = {s.mass_of(s.particles.diameter)};
    return st;
}

/// A gravity-free box periodic in every direction, of side `side` [m], holding n beads placed
/// at random with random velocities of RMS speed 1 m/s.
inline Scenario periodic_gas(int dim, std::size_t n, double side, double eps, double contact_time) {
    Scenario s;
    s.dim = dim;
    s.particles.count = n;
    s.particles.diameter = 1e-3;
    s.particles.initial = InitialPlacement::random;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 1.0;
    s.box.width = side;
    s.box.depth = side;
    s.box.height = side;
    s.box.sides = SideBoundary::periodic;
    s.box.bottom = BottomBoundary::periodic;
    s.box.top = TopBoundary::periodic;
    s.gravity = 0.0;
    s.contact = ContactSpec::linear(eps, eps, contact_time);
    return s;
}

/// Total momentum and the scale sum m |v| of a snapshot.
template <int Dim> std::pair<Vec<Dim>, double> momentum(const Snapshot<Dim>& sn) {
    Vec<Dim> p{};
    double scale = 0.0;
    for (std::size_t i = 0; i < sn.size(); ++i) {
        p += sn.mass[i] * sn.velocity[i];
        scale += sn.mass[i] * norm(sn.velocity[i]);
    }
    return {p, scale};
}

/// Kinetic (translational and rotational), gravitational and contact energy [J].
template <int Dim> double total_energy(const Snapshot<Dim>& s, double g) {
    double e = kinetic_energy(s) + potential_energy(s, g) + s.elastic_energy;
    if (s.spin.size() == s.size() && s.inertia.size() == s.size())
        for (std::size_t i = 0; i < s.size(); ++i) e += 0.5 * s.inertia[i] * spin_norm2<Dim>(s.spin[i]);
    return e;
}

} // namespace vibrobed::test

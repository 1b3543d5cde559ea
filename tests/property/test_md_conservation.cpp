// MD conservation laws: energy with eps = 1 (gamma = 0) on a resting plate under gravity;
// momentum in a periodic gas without gravity; Newton's third law through momentum.
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/observe/sampler.hpp"

#include <gtest/gtest.h>

using namespace vibrobed;

namespace {
double total_energy(const Snapshot<2>& s, double g) {
    return kinetic_energy(s) + potential_energy(s, g) + s.elastic_energy;
}
} // namespace

namespace {
/// Largest relative total-energy deviation over `steps` steps of an elastic bed: N = 50
/// beads from a lattice with random velocities (RMS 0.5 m/s), eps = eps_w = 1 (gamma = 0),
/// static plate, walls, gravity.
double elastic_bed_drift(Integrator integ, double dt_over_tc, std::uint64_t steps,
                         std::uint64_t* collisions = nullptr) {
    Scenario s;
    s.particles.count = 50;
    s.particles.diameter = 1e-3;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 0.5;
    s.box.width = 13e-3;
    s.contact = ContactSpec::linear(1.0, 1.0, 7e-5);
    MdOptions o;
    o.timestep = 7e-5 * dt_over_tc;
    o.integrator = integ;
    MdEngine<2> e(s, o, build_initial_state<2>(s));
    const double e0 = total_energy(e.snapshot(), s.gravity);
    double worst = 0.0;
    while (e.steps() < steps) {
        for (int k = 0; k < 1000; ++k) e.step();
        worst = std::max(worst, std::abs(total_energy(e.snapshot(), s.gravity) - e0) / std::abs(e0));
    }
    if (collisions) *collisions = e.stats().collisions.total();
    return worst;
}
} // namespace

TEST(MdConservation, EnergyErrorIsSecondOrderInTheStep) {
    // The linear spring's force has a kink where a contact opens (F = K max(delta, 0)), so
    // the energy error of any integrator is O(dt^2) per contact, not Gear's O(dt^5):
    // halving dt over the same simulated time must cut the drift about four times.
    const double coarse = elastic_bed_drift(Integrator::gear5, 1.0 / 50.0, 25000);
    const double fine = elastic_bed_drift(Integrator::gear5, 1.0 / 100.0, 50000);
    EXPECT_GT(coarse / fine, 2.5);
    EXPECT_LT(coarse / fine, 8.0);
}

// Energy with eps = 1 and momentum: tests/property/test_both_engines.cpp (both engines).

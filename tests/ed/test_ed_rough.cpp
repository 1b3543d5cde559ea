// Rough hard disks in ED: homogeneous cooling with a constant tangential restitution beta
// reaches the ratio of rotational to translational temperature of the two-temperature
// kinetic theory (Huthmann & Zippelius, PRE 56, R6275 (1997); Luding, Huthmann, McNamara &
// Zippelius, PRE 58, 3416 (1998)); and a bead sliding on the plate ends rolling.
#include "support/periodic_gas.hpp"
#include "vibrobed/core/rng.hpp"
#include "vibrobed/ed/ed_engine.hpp"
#include "vibrobed/observe/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace vibrobed {
namespace {

/// The stationary ratio r = T_rot / T_tr of the homogeneous cooling state of rough
/// particles (D dimensions, D_rot rotational degrees of freedom, inertia factor q, normal and
/// tangential restitution e and beta), for Maxwellian velocities and spins
/// (docs/physics.md, "Rough particles: the cooling state"): with eta = q(1 + beta)/(2(1 + q)),
/// a collision changes the pair's energies on average (collision-weighted) by
///   dE_tr = -(1 - e^2) T + 2(D - 1)[eta^2 (T + R/q) - eta T],
///   dE_rot = 2(D - 1)[(eta^2/q)(T + R/q) - eta R/q],
/// and dT/dt = nu dE_tr / D, dR/dt = nu dE_rot / D_rot; r is the positive root of
/// d ln T/dt = d ln R/dt.
double temperature_ratio(int D, double q, double e, double beta) {
    const double eta = q * (1.0 + beta) / (2.0 * (1.0 + q));
    const double a = 2.0 * (D - 1);
    const double d_rot = D == 3 ? 3.0 : 1.0;
    const double c2 = a * eta * eta / (q * D);
    const double c1 = (-(1.0 - e * e) + a * (eta * eta - eta)) / D -
                      a / d_rot * (eta * eta / (q * q) - eta / q);
    const double c0 = -a / d_rot * eta * eta / q;
    return (-c1 + std::sqrt(c1 * c1 - 4.0 * c2 * c0)) / (2.0 * c2);
}

/// A periodic, gravity-free 2D gas of n disks (q = 1/2, as the disks of the theory) at area
/// fraction phi with random velocities and spins drawn so that T_rot = r0 T_tr.
struct RoughGas {
    Scenario scenario;
    ParticleState<2> init;
};
RoughGas rough_gas(std::size_t n, double phi, double e, double r0, std::uint64_t seed) {
    const double d = 1e-3, q = 0.5;
    RoughGas g;
    Scenario& s = g.scenario;
    s = test::periodic_gas<2>(n, d, phi, e, seed);
    s.particles.inertia_factor = q;
    g.init = build_initial_state<2>(s);
    double t_tr = 0.0;
    for (std::size_t i = 0; i < n; ++i) t_tr += g.init.mass[i] * norm2(g.init.velocity[i]);
    t_tr /= 2.0 * static_cast<double>(n);
    Rng rng(seed, RngStream::initial_spins);
    g.init.spin.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double I = q * g.init.mass[i] * 0.25 * d * d;
        g.init.spin[i][0] = rng.normal() * std::sqrt(r0 * t_tr / I);
    }
    return g;
}

/// Mean T_rot/T_tr over [c_lo, c_hi] collisions per bead.
double mean_ratio(const RoughGas& g, double beta, double c_lo, double c_hi) {
    EdOptions o;
    o.tc_model = false;
    o.tangential_restitution = beta;
    EdEngine<2> e(g.scenario, o, g.init);
    const double n = static_cast<double>(g.init.size());
    const double d = g.scenario.particles.diameter, phi = 0.05;
    double t = 0.0, sum = 0.0;
    int samples = 0;
    while (true) {
        const auto sn = e.snapshot();
        const auto r = rotation_sample(sn);
        const double per_bead = 2.0 * static_cast<double>(e.stats().collisions.pair) / n;
        if (per_bead > c_hi) break;
        if (per_bead >= c_lo) {
            sum += r.rotational_temperature / r.translational_temperature;
            ++samples;
        }
        // Sample every twentieth of a mean free time.
        const double v = std::sqrt(2.0 * r.translational_temperature / sn.mass[0]);
        t += 0.05 * d / (4.0 * phi) / v;
        e.advance_to(t);
    }
    return sum / samples;
}

} // namespace

TEST(RoughGasTheory, PerfectlyRoughElasticDisksAndSpheresAreEquipartitioned) {
    // e = 1, beta = 1 conserves energy and mixes every degree of freedom: r = 1.
    EXPECT_NEAR(temperature_ratio(2, 0.5, 1.0, 1.0), 1.0, 1e-12);
    EXPECT_NEAR(temperature_ratio(3, 0.4, 1.0, 1.0), 1.0, 1e-12);
}

TEST(EdRough, HomogeneousCoolingKeepsTheTheoreticalTemperatureRatio) {
    // Area fraction 0.05, e = 0.9; r from docs/physics.md: 0.2528 (beta = -0.5), 0.4695 (0),
    // 0.7904 (0.5). Started at the predicted ratio, the gas keeps it within 5% over 2 to 12
    // collisions per bead (before clustering sets in); the remaining deviation is the
    // non-Maxwellian and correlated part that the theory leaves out.
    for (double beta : {-0.5, 0.0, 0.5}) {
        const double r = temperature_ratio(2, 0.5, 0.9, beta);
        double sum = 0.0;
        for (std::uint64_t seed : {1u, 2u}) sum += mean_ratio(rough_gas(4000, 0.05, 0.9, r, seed), beta, 2.0, 12.0);
        std::printf("  beta %+.1f: T_rot/T_tr = %.4f, theory %.4f\n", beta, 0.5 * sum, r);
        EXPECT_NEAR(0.5 * sum / r, 1.0, 0.05) << "beta " << beta;
    }
}

TEST(EdRough, TheTemperatureRatioIsAttractedToTheTheory) {
    // Started at half and at twice the prediction (beta = 0.5, the strongest coupling of the
    // three), the ratio moves towards it: after 8 to 12 collisions per bead it is at least
    // twice as close as at the start.
    const double beta = 0.5, r = temperature_ratio(2, 0.5, 0.9, beta);
    for (double f : {0.5, 2.0}) {
        const auto gas = rough_gas(4000, 0.05, 0.9, f * r, 2);
        const double late = mean_ratio(gas, beta, 8.0, 12.0);
        EXPECT_LT(std::abs(late - r), 0.5 * std::abs(f * r - r)) << "start " << f;
    }
}

// The paper's lattice start (rows touching wall to wall, with the ED play) with a constant
// beta on beads and walls: the first impacts jam a bead between a wall and a neighbour,
// where a constant beta without a Coulomb limit turned spin into normal motion without end
// (1e13 events per bead and cycle within 1e-10 s, then "beads resting on each other").
// Collisions closer than the TC window are smooth, so the jam decays as for smooth beads.
TEST(EdRough, ConstantBetaFromTheLatticeStartDoesNotCollapse) {
    for (const double beta : {0.3, -0.5}) {
        Scenario s;
        s.particles.count = 20;
        s.particles.diameter = 1e-3;
        s.box.width = 8e-3;
        s.gravity = 9.81;
        const double w = 2.0 * std::numbers::pi * 40.0;
        s.drive = {10.0 * 9.81 / (w * w), 40.0};
        s.contact = ContactSpec::linear(0.92, 0.96, 1e-4);
        EdOptions o;
        o.tangential_restitution = beta;
        EdEngine<2> e(s, o, build_initial_state<2>(s, PackingOptions{.play = ed_lattice_play}));
        EXPECT_NO_THROW(e.advance_to(10.0 / 40.0)) << "beta = " << beta;
        const auto sn = e.snapshot();
        double h = 0.0, spin2 = 0.0;
        for (std::size_t k = 0; k < sn.position.size(); ++k) {
            h += sn.position[k].z() / 20.0;
            spin2 += sn.spin[k][0] * sn.spin[k][0];
        }
        EXPECT_GT(h, 2e-3) << "the bed is fluidised (h_cm0 = 1.6 mm)";
        EXPECT_GT(spin2, 0.0) << "rough collisions spin the beads";
    }
}

// The same slide with the defaults (TC model on, automatic resting speed g t_c/2): a
// resting bead's hops last t_c, at the TC window's edge, and the landings the TC model made
// elastic (hence smooth) once lost their friction, from 20% to 91% of them by rounding
// (deceleration 0.05 mu g at t_c = 2.2e-6 s). Resting landings are not the TC model's.
TEST(EdRough, ASlidingBeadDeceleratesAtMuGWithTheDefaults) {
    for (const double tc : {1e-6, 2.2e-6, 1e-5}) {
        const double d = 1e-3, u0 = 0.1, mu = 0.3, g = 9.81;
        Scenario s;
        s.particles.count = 1;
        s.particles.diameter = d;
        s.particles.inertia_factor = 0.4;
        s.box.width = 0.05;
        s.gravity = g;
        s.contact = ContactSpec::linear(0.9, 0.9, tc);
        s.contact.friction = mu;
        EdOptions o;
        o.tangential_restitution = 0.5;
        ParticleState<2> st;
        st.position = {Vec<2>{{5e-3, 0.5 * d}}};
        st.velocity = {Vec<2>{{u0, 0.0}}};
        st.diameter = {d};
        st.mass = {s.mass_of(d)};
        EdEngine<2> e(s, o, st);
        // Speed at 1 ms and 5 ms, both before the stick at 2 u0/(7 mu g) = 9.7 ms.
        e.advance_to(1e-3);
        const double v1 = e.snapshot().velocity[0][0];
        e.advance_to(5e-3);
        const double v5 = e.snapshot().velocity[0][0];
        EXPECT_NEAR((v1 - v5) / 4e-3 / (mu * g), 1.0, 0.02) << "t_c = " << tc;
    }
}

TEST(EdRough, SlidingBeadOnThePlateEndsRolling) {
    // ED's picture of a bead on the plate: it hops with the resting speed v_rest, and each
    // landing is a Walton collision (mu = 0.3, beta0 = 0.5). While it slides, every landing
    // takes the Coulomb impulse mu J_n, and the landings' normal impulses add up to m g per
    // unit time, so on average the friction force is mu m g, as in MD: the bead slows and
    // spins up until the contact point sticks, after t_s = 2 u0/(7 mu g), and then rolls at
    // 5 u0/7 with w r = v (q = 2/5); sticking landings shrink the remaining slip by -beta0
    // each. Within 2%: the hops (2 v_rest / g = 2e-4 s) make the transition grainy.
    const double d = 1e-3, u0 = 0.5, mu = 0.3, g = 9.81, q = 0.4, v_rest = 1e-3;
    Scenario s;
    s.particles.count = 1;
    s.particles.diameter = d;
    s.particles.inertia_factor = q;
    s.box.width = 0.2;
    s.box.sides = SideBoundary::periodic;
    s.gravity = g;
    s.contact = ContactSpec::linear(0.9, 0.9, 0.0);
    s.contact.friction = mu;
    EdOptions o;
    o.tc_model = false;
    o.resting_speed = v_rest;
    o.tangential_restitution = 0.5;
    ParticleState<2> st;
    st.position = {Vec<2>{{0.1, 0.5 * d}}};
    st.velocity = {Vec<2>{{u0, 0.0}}};
    st.diameter = {d};
    st.mass = {s.mass_of(d)};
    EdEngine<2> e(s, o, st);
    const double ts = 2.0 * u0 / (7.0 * mu * g), r = 0.5 * d;
    double t_roll = -1.0;
    for (double t = 1e-4; t < 3.0 * ts; t += 1e-4) {
        e.advance_to(t);
        const auto sn = e.snapshot();
        const double slip = sn.velocity[0][0] + sn.spin[0][0] * r; // 2D: rolling right, w < 0
        if (t_roll < 0.0 && std::abs(slip) < 1e-2 * u0) t_roll = t;
    }
    const auto sn = e.snapshot();
    EXPECT_NEAR(t_roll / ts, 1.0, 0.02);
    EXPECT_NEAR(sn.velocity[0][0] / (5.0 * u0 / 7.0), 1.0, 0.02);
    EXPECT_NEAR(-sn.spin[0][0] * r / sn.velocity[0][0], 1.0, 0.02);
}

} // namespace vibrobed

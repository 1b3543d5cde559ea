// Two-bead head-on MD collision: measured epsilon and t_c against Eqs. 8, 9; a bead on a
// resting plate: bounce heights fall by eps_w^2 per bounce.
#include "vibrobed/md/md_engine.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace vibrobed;

namespace {
struct CollisionResult {
    double restitution;
    double contact_time;
};

/// Two beads in a gravity-free periodic box approach head-on at relative speed v0.
CollisionResult collide(Integrator integ, double eps, double tc, double dt) {
    Scenario s;
    s.particles.count = 2;
    s.particles.diameter = 1e-3;
    s.box = {20e-3, SideBoundary::periodic, BottomBoundary::periodic, TopBoundary::periodic, 20e-3};
    s.gravity = 0.0;
    s.contact = ContactSpec::linear(eps, eps, tc);
    ParticleState<2> st;
    st.position = {Vec<2>{{9.4e-3, 10e-3}}, Vec<2>{{10.6e-3, 10e-3}}};
    const double v0 = 1.0;
    st.velocity = {Vec<2>{{0.5 * v0, 0.0}}, Vec<2>{{-0.5 * v0, 0.0}}};
    st.diameter = {1e-3, 1e-3};
    st.mass = {s.mass_of(1e-3), s.mass_of(1e-3)};
    MdOptions o;
    o.timestep = dt;
    o.integrator = integ;
    MdEngine<2> e(s, o, st);
    // Overlap x(t) = d - r; find the zero crossings by linear interpolation.
    auto overlap = [&] {
        const auto sn = e.snapshot();
        return 1e-3 - norm(sn.position[0] - sn.position[1]);
    };
    double prev = overlap(), t_start = -1.0, t_end = -1.0;
    for (int k = 0; k < 2000000 && t_end < 0.0; ++k) {
        e.step();
        const double x = overlap();
        const double t = e.time();
        if (prev <= 0.0 && x > 0.0 && t_start < 0.0) t_start = t - dt * x / (x - prev);
        if (prev > 0.0 && x <= 0.0 && t_start >= 0.0) t_end = t - dt * x / (x - prev);
        prev = x;
    }
    for (int k = 0; k < 10; ++k) e.step(); // well clear of the contact
    const auto sn = e.snapshot();
    const double v_after = sn.velocity[1][0] - sn.velocity[0][0];
    return {v_after / v0, t_end - t_start};
}
} // namespace

class MdCollision : public ::testing::TestWithParam<Integrator> {};

TEST_P(MdCollision, RestitutionAndContactTimeMatchEqs8And9) {
    for (double eps : {0.5, 0.87, 0.92}) {
        const double tc = 7e-5;
        const auto r = collide(GetParam(), eps, tc, tc / 50.0);
        EXPECT_NEAR(r.restitution, eps, 0.01 * eps) << "eps = " << eps;
        EXPECT_NEAR(r.contact_time, tc, 0.02 * tc) << "eps = " << eps;
    }
}

TEST_P(MdCollision, ErrorShrinksWithTimeStep) {
    const double tc = 7e-5;
    const auto coarse = collide(GetParam(), 0.87, tc, tc / 20.0);
    const auto fine = collide(GetParam(), 0.87, tc, tc / 160.0);
    EXPECT_LT(std::abs(fine.restitution - 0.87), std::abs(coarse.restitution - 0.87) + 1e-6);
    EXPECT_NEAR(fine.restitution, 0.87, 0.002);
    EXPECT_NEAR(fine.contact_time, tc, 0.005 * tc);
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, MdCollision,
                         ::testing::Values(Integrator::gear5, Integrator::verlet),
                         [](const auto& info) {
                             return info.param == Integrator::gear5 ? "gear5" : "verlet";
                         });

// Bounce heights on the plate: tests/property/test_both_engines.cpp (both engines).

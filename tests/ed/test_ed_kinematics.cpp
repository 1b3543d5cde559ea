// Free flight and analytic event times (ed/kinematics.hpp).
#include "vibrobed/ed/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace vibrobed::ed {
namespace {

TEST(Kinematics, FreeFlightIsTheParabola) {
    const Vec<2> r{{1.0, 2.0}};
    const Vec<2> v{{0.5, 3.0}};
    const double g = 9.81, t = 0.25;
    const Vec<2> p = flight_position(r, v, g, t);
    EXPECT_DOUBLE_EQ(p[0], 1.0 + 0.5 * t);
    EXPECT_DOUBLE_EQ(p.z(), 2.0 + 3.0 * t - 0.5 * g * t * t);
    EXPECT_DOUBLE_EQ(flight_velocity(v, g, t).z(), 3.0 - g * t);
}

TEST(Kinematics, HeadOnPairTime) {
    // Two unit-diameter beads 3 apart closing at speed 2: contact after (3 - 1)/2 = 1.
    const Vec<2> dr{{3.0, 0.0}};
    const Vec<2> dv{{-2.0, 0.0}};
    EXPECT_DOUBLE_EQ(pair_collision_time(dr, dv, 1.0), 1.0);
    EXPECT_EQ(pair_collision_time(dr, -dv, 1.0), never);          // separating
    EXPECT_EQ(pair_collision_time(Vec<2>{{1.0, 0.0}}, dv, 1.0), 0.0); // touching, approaching
    EXPECT_EQ(pair_collision_time(Vec<2>{{0.999, 0.0}}, dv, 1.0), 0.0); // overlap by round-off
    EXPECT_EQ(pair_collision_time(Vec<2>{{1.0, 0.0}}, Vec<2>{{0.0, 1.0}}, 1.0), never); // b = 0
}

TEST(Kinematics, GlancingPairTimeIsStable) {
    // Impact parameter b_i < sigma: contact when (x0 - v t)^2 + b_i^2 = sigma^2,
    // t = (x0 - sqrt(sigma^2 - b_i^2)) / v; the stable formula keeps full precision when the
    // contact is nearly tangential (b_i -> sigma) and when x0 >> sigma.
    const double sigma = 1e-3, v = 1e-2;
    for (double bi : {0.0, 0.5e-3, 0.999e-3, 0.9999999e-3}) {
        for (double x0 : {2e-3, 1.0}) {
            const Vec<2> dr{{x0, bi}};
            const Vec<2> dv{{-v, 0.0}};
            const double root = std::sqrt(sigma * sigma - bi * bi);
            const double exact = (x0 - root) / v;
            // Rounding bound: a few ulps of each term, plus the conditioning of the square
            // root near tangency, d(root)/root = (sigma^2 / root^2) d(sigma^2)/sigma^2.
            const double eps = std::numeric_limits<double>::epsilon();
            const double tol = 8.0 * eps * (exact + sigma * sigma / root / v);
            EXPECT_NEAR(pair_collision_time(dr, dv, sigma), exact, tol) << bi << " " << x0;
        }
    }
    EXPECT_EQ(pair_collision_time(Vec<2>{{2e-3, 1.0001e-3}}, Vec<2>{{-1.0, 0.0}}, 1e-3), never);
}

TEST(Kinematics, RiseAndFallTimes) {
    const double g = 9.81;
    // Falling from rest through h: sqrt(2h/g); thrown up at v, back to the start after 2v/g.
    EXPECT_NEAR(fall_time(1.0, 0.0, g, 0.0), std::sqrt(2.0 / g), 1e-15);
    EXPECT_NEAR(fall_time(0.0, 1.0, g, 0.0), 2.0 / g, 1e-15);
    EXPECT_NEAR(fall_time(1.0, -1.0, g, 0.0), (-1.0 + std::sqrt(1.0 + 2.0 * g)) / g, 1e-15);
    // Rising v^2/(2g) is exactly the apex: reachable; a hair higher is not.
    EXPECT_NEAR(rise_time(0.0, 1.0, g, 0.25 / g), (1.0 - std::sqrt(0.5)) / g, 1e-15);
    EXPECT_EQ(rise_time(0.0, 1.0, g, 0.5 / g * 1.000001), never);
    EXPECT_EQ(rise_time(0.0, -1.0, g, 0.1), never);
    // Without gravity the motion is uniform.
    EXPECT_DOUBLE_EQ(fall_time(1.0, -2.0, 0.0, 0.0), 0.5);
    EXPECT_EQ(fall_time(1.0, 2.0, 0.0, 0.0), never);
    EXPECT_DOUBLE_EQ(rise_time(0.0, 2.0, 0.0, 1.0), 0.5);
    EXPECT_DOUBLE_EQ(linear_exit_time(0.5, 2.0, 0.0, 1.0), 0.25);
    EXPECT_DOUBLE_EQ(linear_exit_time(0.5, -2.0, 0.0, 1.0), 0.25);
    EXPECT_EQ(linear_exit_time(0.5, 0.0, 0.0, 1.0), never);
}

} // namespace
} // namespace vibrobed::ed

// The curved wall of a vertical cylinder: ED collision time and rule (ed/cylinder.hpp), MD
// contact geometry (md/cylinder_wall.hpp). Exact cases, brute-force time stepping, billiard
// identities, and energy and angular momentum of an elastic bead integrated inside.
#include "vibrobed/core/rng.hpp"
#include "vibrobed/ed/cylinder.hpp"
#include "vibrobed/md/cylinder_wall.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

using namespace vibrobed;
using ed::cylinder_wall_collision;
using ed::cylinder_wall_time;

namespace {
constexpr double kR = 5e-3;    // cylinder radius [m]
constexpr double kr = 0.5e-3;  // bead radius [m]
constexpr double kS = kR - kr; // reach of the centre [m]
constexpr double kAxis = kR;   // axis at x = y = R
Vec<3> at(double x, double y, double z = 1e-3) { return Vec<3>{{kAxis + x, kAxis + y, z}}; }
} // namespace

TEST(CylinderWallTime, ExactCases) {
    // From the axis, any direction: S / |v_h|.
    EXPECT_NEAR(cylinder_wall_time(at(0, 0), Vec<3>{{0.3, -0.4, 2.0}}, kAxis, kS), kS / 0.5, 1e-15);
    // From (x0, 0) moving along y: sqrt(S^2 - x0^2) / v.
    EXPECT_NEAR(cylinder_wall_time(at(3e-3, 0), Vec<3>{{0, 0.2, 0}}, kAxis, kS),
                std::sqrt(kS * kS - 9e-6) / 0.2, 1e-15);
    // Moving towards the axis from (x0, 0): through the axis to the far side, (x0 + S) / v.
    EXPECT_NEAR(cylinder_wall_time(at(3e-3, 0), Vec<3>{{-0.1, 0, 0}}, kAxis, kS), (3e-3 + kS) / 0.1,
                1e-14);
    // On the wall moving inward at 60 degrees to the normal: the chord 2 S cos(60) in
    // 2 S cos(60) / |v| (= -2 b / a).
    const double c60 = 0.5, s60 = std::sqrt(3.0) / 2;
    EXPECT_NEAR(cylinder_wall_time(at(kS, 0), Vec<3>{{-c60, s60, 0}}, kAxis, kS), 2 * kS * c60,
                1e-15);
    // On the wall, or beyond it by rounding, moving outward: now.
    EXPECT_EQ(cylinder_wall_time(at(kS, 0), Vec<3>{{0.1, 0.1, 0}}, kAxis, kS), 0.0);
    EXPECT_EQ(cylinder_wall_time(at(kS * (1 + 1e-15), 0), Vec<3>{{0.1, 0, 0}}, kAxis, kS), 0.0);
    // Beyond it by rounding and moving inward: the far end of the chord, 2 S / v head-on.
    EXPECT_NEAR(cylinder_wall_time(at(kS * (1 + 1e-15), 0), Vec<3>{{-0.1, 0, 0}}, kAxis, kS),
                2 * kS / 0.1, 1e-12);
    // No horizontal motion (gravity is along the axis): never; exactly tangent at the wall: never.
    EXPECT_EQ(cylinder_wall_time(at(1e-3, 2e-3), Vec<3>{{0, 0, -3.0}}, kAxis, kS), ed::never);
    EXPECT_EQ(cylinder_wall_time(0.0, kS, 0.2, 0.0, kS), ed::never);
    // Tangent, but beyond the wall by rounding: at the wall now (the engine then turns the
    // bead inward), never "never", which would let it drift out.
    EXPECT_EQ(cylinder_wall_time(0.0, kS * (1 + 1e-15), 0.2, 0.0, kS), 0.0);
    EXPECT_EQ(cylinder_wall_time(0.0, kS * (1 + 1e-15), 0.2, -1e-9, kS), 0.0);
}

TEST(CylinderWallTime, AgreesWithBruteForceTimeStepping) {
    // Random states inside; straight horizontal motion stepped with dt until |rho| > S.
    Rng rng(11, RngStream::initial_positions);
    for (int trial = 0; trial < 200; ++trial) {
        double x = 0, y = 0;
        do {
            x = rng.uniform(-kS, kS);
            y = rng.uniform(-kS, kS);
        } while (x * x + y * y >= kS * kS);
        const double vx = rng.normal(), vy = rng.normal();
        const double t = cylinder_wall_time(x, y, vx, vy, kS);
        const double dt = 1e-5 * (2 * kS) / std::hypot(vx, vy);
        double tb = 0.0;
        while (std::hypot(x + vx * tb, y + vy * tb) <= kS) tb += dt;
        EXPECT_LE(t, tb + 1e-15) << trial;
        EXPECT_GT(t, tb - dt - 1e-15) << trial;
        // The root is on the circle.
        EXPECT_NEAR(std::hypot(x + vx * t, y + vy * t), kS, 1e-15) << trial;
    }
}

TEST(CylinderWallCollision, ReflectsTheNormalComponentOnly) {
    const double e = 0.8;
    const double th = 0.7;
    const Vec<3> r = at(kS * std::cos(th), kS * std::sin(th), 2e-3);
    const Vec<3> n{{std::cos(th), std::sin(th), 0}};
    const Vec<3> t{{-std::sin(th), std::cos(th), 0}};
    const Vec<3> v0 = 0.3 * n + 0.2 * t + Vec<3>{{0, 0, -1.1}};
    Vec<3> v = v0;
    cylinder_wall_collision(v, r, kAxis, e);
    EXPECT_NEAR(dot(v, n), -e * 0.3, 1e-15);
    EXPECT_NEAR(dot(v, t), 0.2, 1e-15);
    EXPECT_EQ(v.z(), -1.1);
    // Kinetic energy per unit mass lost: (1 - e^2) v_n^2 / 2.
    EXPECT_NEAR(0.5 * (norm2(v0) - norm2(v)), 0.5 * (1 - e * e) * 0.09, 1e-15);
    // Moving away from the wall: unchanged.
    Vec<3> w = -0.3 * n + 0.2 * t;
    const Vec<3> w0 = w;
    cylinder_wall_collision(w, r, kAxis, e);
    EXPECT_EQ(w, w0);
}

TEST(CylinderWallCollision, ElasticBilliardRepeatsTheSameChord) {
    // e = 1: the angle to the wall is kept, so every chord takes the same time, the speed is
    // kept and the bead stays inside to rounding, over 10^4 collisions.
    Vec<3> r = at(0.7e-3, -1.3e-3);
    Vec<3> v{{0.31, 0.17, 0.0}};
    const double speed = norm(v);
    double chord = -1.0;
    for (int k = 0; k < 10000; ++k) {
        const double t = cylinder_wall_time(r, v, kAxis, kS);
        ASSERT_TRUE(std::isfinite(t));
        r[0] += v[0] * t;
        r[1] += v[1] * t;
        EXPECT_LE(std::hypot(r[0] - kAxis, r[1] - kAxis), kS * (1 + 1e-12));
        cylinder_wall_collision(v, r, kAxis, 1.0);
        if (k == 1) chord = t; // the first chord starts from inside
        if (k > 1) ASSERT_NEAR(t, chord, 1e-9 * chord) << k;
    }
    EXPECT_NEAR(norm(v), speed, 1e-12 * speed);
}

TEST(CylinderWallCollision, InelasticWallShrinksTheAngleGeometrically) {
    // A chord meets the wall at the angle psi to the tangent at which it left; a collision
    // with restitution e turns tan psi into e tan psi (tangential kept, normal times e). The
    // chords, 2 S sin psi / |v_h|, then shorten geometrically: the collapse onto sliding along
    // the wall that the engine must handle (ed/cylinder.hpp).
    const double e = 0.7;
    Vec<3> r = at(kS, 0);
    Vec<3> v{{-0.2, 0.3, 0.0}}; // leaving the wall: tan psi = 0.2/0.3
    double tan_psi = 0.2 / 0.3;
    for (int k = 0; k < 8; ++k) {
        const double t = cylinder_wall_time(r, v, kAxis, kS);
        const double vh = std::hypot(v[0], v[1]);
        EXPECT_NEAR(t, 2 * kS * std::sin(std::atan(tan_psi)) / vh, 1e-12 * t) << k;
        r[0] += v[0] * t;
        r[1] += v[1] * t;
        const double rho = std::hypot(r[0] - kAxis, r[1] - kAxis);
        const double vn = (v[0] * (r[0] - kAxis) + v[1] * (r[1] - kAxis)) / rho;
        const double vt = std::sqrt(std::max(0.0, vh * vh - vn * vn));
        EXPECT_NEAR(vn / vt, tan_psi, 1e-9) << k; // arrives at the angle it left
        cylinder_wall_collision(v, r, kAxis, e);
        tan_psi *= e;
    }
}

TEST(CylinderWallContact, OverlapAndNormalPointToTheAxis) {
    // Bead centres at several angles, pressed delta = 1e-5 m into the wall: the contact law's
    // force K delta n pushes straight towards the axis, horizontal, with |F| = K delta.
    const double K = 2e3, delta = 1e-5;
    for (double th : {0.0, 0.3, 1.5707963267948966, 2.5, -2.0}) {
        const double rho = kR - kr + delta;
        const Vec<3> p = at(rho * std::cos(th), rho * std::sin(th), 3e-3);
        const auto c = cylinder_wall_contact(p, kr, kAxis, kR);
        EXPECT_NEAR(c.overlap, delta, 1e-17);
        const Vec<3> F = K * c.overlap * c.normal;
        const Vec<3> out{{std::cos(th), std::sin(th), 0.0}};
        // delta is the difference of lengths of order R: rounding 1e-18 m, 1e-13 relative.
        EXPECT_NEAR(dot(F, out), -K * delta, 1e-12 * K * delta);
        EXPECT_NEAR(norm(F), K * delta, 1e-12 * K * delta);
        EXPECT_EQ(F.z(), 0.0);
        // The contact point is on the wall at the bead's height, along the bead's direction.
        EXPECT_NEAR(std::hypot(c.point[0] - kAxis, c.point[1] - kAxis), kR, 1e-15);
        EXPECT_NEAR(norm(c.point - p), kr - delta, 1e-15);
        EXPECT_EQ(c.point.z(), 3e-3);
    }
    // Inside, clear of the wall: no overlap; on the axis: no normal.
    EXPECT_LT(cylinder_wall_contact(at(1e-3, 1e-3), kr, kAxis, kR).overlap, 0.0);
    const auto axis = cylinder_wall_contact(at(0, 0), kr, kAxis, kR);
    EXPECT_EQ(axis.overlap, kr - kR);
    EXPECT_EQ(axis.normal, Vec<3>{});
}

namespace {
/// Energy and angular momentum drift of a frictionless elastic bead (mass m) bouncing
/// inside the cylinder with the linear wall spring F = K delta n, integrated by velocity
/// Verlet with time step t_c / steps_per_contact (t_c = pi sqrt(m / K)).
struct Drift {
    double energy = 0.0;
    double angular_momentum = 0.0;
    int contacts = 0;
};
Drift bounce(int steps_per_contact) {
    const double m = 4e-6, K = 5e2;
    const double tc = std::numbers::pi * std::sqrt(m / K);
    const double dt = tc / steps_per_contact;
    Vec<3> r = at(1.1e-3, -0.4e-3, 2e-3);
    Vec<3> v{{0.23, 0.41, 0.05}};
    auto accel = [&](const Vec<3>& p) {
        const auto c = cylinder_wall_contact(p, kr, kAxis, kR);
        return c.overlap > 0.0 ? (K / m * c.overlap) * c.normal : Vec<3>{};
    };
    auto energy = [&] {
        const auto c = cylinder_wall_contact(r, kr, kAxis, kR);
        const double el = c.overlap > 0.0 ? 0.5 * K * c.overlap * c.overlap : 0.0;
        return 0.5 * m * norm2(v) + el;
    };
    auto lz = [&] { return m * ((r[0] - kAxis) * v[1] - (r[1] - kAxis) * v[0]); };
    const double e0 = energy(), l0 = lz();
    Drift d;
    Vec<3> a = accel(r);
    bool in_contact = false;
    const double t_end = 0.4; // s: about 20 wall contacts
    for (double t = 0.0; t < t_end; t += dt) {
        r += dt * v + (0.5 * dt * dt) * a;
        const Vec<3> a1 = accel(r);
        v += (0.5 * dt) * (a + a1);
        a = a1;
        const bool touching = norm2(a) > 0.0;
        if (touching && !in_contact) ++d.contacts;
        in_contact = touching;
        if (!touching) d.energy = std::max(d.energy, std::abs(energy() - e0) / e0);
        d.angular_momentum = std::max(d.angular_momentum, std::abs(lz() - l0) / std::abs(l0));
    }
    return d;
}
} // namespace

TEST(CylinderWallContact, ElasticBeadConservesEnergyAndAngularMomentum) {
    // The wall force is central (along -rho, through the axis), so the angular momentum about
    // the axis is conserved; velocity Verlet conserves it exactly but for rounding (about
    // 1e-16 per step over 7e4 steps). The energy between contacts is conserved to the
    // integrator's accuracy: velocity Verlet's energy error in a harmonic half oscillation is
    // at most (omega dt)^2 / 8 of the energy in the spring, omega dt = pi / steps, and the
    // contact's start and end falling between steps adds an error of the same order; the
    // bound allows four times that.
    for (int steps : {50, 100}) {
        const Drift d = bounce(steps);
        EXPECT_GE(d.contacts, 10);
        EXPECT_LT(d.angular_momentum, 1e-10) << steps;
        EXPECT_LT(d.energy, 0.5 * std::pow(std::numbers::pi / steps, 2)) << steps;
    }
}

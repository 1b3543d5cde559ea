// Contact laws (contact/contact_law.hpp, contact/hertz.hpp) and ED collision rules
// (contact/collision_rule.hpp) against hand numbers and exact identities.
#include "vibrobed/contact/collision_rule.hpp"
#include "vibrobed/contact/contact_law.hpp"
#include "vibrobed/contact/hertz.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace vibrobed;

TEST(LinearSpringDashpot, ForceIsRepulsiveSpringPlusDashpot) {
    // F = K delta - gamma m_ij v_n with m_ij = 2 m_red: approaching (v_n < 0) adds to the
    // spring. K = 10, gamma = 2, m_red = 1.5 (m_ij = 3), delta = 0.5.
    ContactCoefficients c;
    c.stiffness = 10.0;
    c.damping = 2.0;
    EXPECT_DOUBLE_EQ(LinearSpringDashpot::evaluate(c, 0.5, -1.0, 1.5, 0.0).force, 5.0 + 6.0);
    EXPECT_DOUBLE_EQ(LinearSpringDashpot::evaluate(c, 0.5, 1.0, 1.5, 0.0).force, 5.0 - 6.0);
    EXPECT_DOUBLE_EQ(LinearSpringDashpot::evaluate(c, 0.5, 1.0, 1.5, 0.0).energy, 0.5 * 10 * 0.25);
}

TEST(HertzTsuji, ForceAndEnergyAreHertzs) {
    // F = (4/3) E* sqrt(R*) delta^(3/2) without damping; energy (2/5) k delta^(5/2).
    ContactCoefficients c;
    c.stiffness = 4.0 / 3.0 * 1e9;
    const double R = 2.5e-4, d = 1e-6;
    const auto r = HertzTsuji::evaluate(c, d, 0.0, 1e-6, R);
    const double k = 4.0 / 3.0 * 1e9 * std::sqrt(R);
    EXPECT_NEAR(r.force, k * std::pow(d, 1.5), 1e-12 * r.force);
    EXPECT_NEAR(r.energy, 0.4 * k * std::pow(d, 2.5), 1e-12 * r.energy);
}

TEST(HertzCollision, ElasticLimitIsTheClassicalHertzImpact) {
    // xi'' = -xi^(3/2): xi_max = (5/4)^(2/5) from energy conservation, eps = 1, and
    // tau_c = 2 xi_max int_0^1 du / sqrt(1 - u^(5/2)) = 2 xi_max (2/5) B(2/5, 1/2), i.e. the
    // classical t_c = 2.9432 x_max / v0 of Hertz theory (Johnson, Contact Mechanics, 11.1).
    const auto h = hertz_collision(0.0);
    EXPECT_NEAR(h.restitution, 1.0, 1e-8);
    EXPECT_NEAR(h.max_overlap, std::pow(1.25, 0.4), 1e-7);
    const double integral = 0.4 * std::tgamma(0.4) * std::sqrt(std::numbers::pi) / std::tgamma(0.9);
    EXPECT_NEAR(h.contact_time, 2.0 * std::pow(1.25, 0.4) * integral, 1e-7);
    EXPECT_NEAR(h.contact_time / h.max_overlap, 2.9432, 1e-4);
}

TEST(HertzCollision, CalibrationHitsTheRestitutionAndIsMonotone) {
    double previous = 1.0;
    for (double eps : {0.95, 0.9, 0.8, 0.6, 0.3}) {
        const auto h = hertz_collision_for_restitution(eps);
        EXPECT_NEAR(h.restitution, eps, 1e-12) << eps;
        EXPECT_GT(h.damping, 0.0);
        EXPECT_LT(h.restitution, previous);
        previous = h.restitution;
        // Damping shortens the excursion.
        EXPECT_LT(h.max_overlap, std::pow(1.25, 0.4));
    }
}

TEST(HertzScales, StiffnessForContactTimeInvertsTheTimeScale) {
    const double m = 2e-6, tc = 1e-5, v = 0.7;
    const auto h = hertz_collision_for_restitution(0.9);
    const double k = hertz_stiffness_for_contact_time(m, tc, v, h.contact_time);
    EXPECT_NEAR(h.contact_time * hertz_time_scale(m, k, v), tc, 1e-12 * tc);
}

TEST(EffectiveModuli, IdenticalBodiesAndRigidWall) {
    const double E = 2e11, nu = 0.3;
    EXPECT_NEAR(effective_youngs_modulus(E, nu, E, nu), E / (2 * (1 - nu * nu)), 1e-3);
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_NEAR(effective_youngs_modulus(E, nu, inf, 0.0), E / (1 - nu * nu), 1e-3);
    const double G = E / (2 * (1 + nu));
    EXPECT_NEAR(effective_shear_modulus(E, nu, E, nu), G / (2 * (2 - nu)), 1e-3);
    // The same ratio 8 G*/E* = 4 (1 - nu)/(2 - nu) for both, used with contact_time.
    EXPECT_NEAR(effective_shear_modulus(E, nu, E, nu) / effective_youngs_modulus(E, nu, E, nu),
                effective_shear_modulus(E, nu, inf, 0) / effective_youngs_modulus(E, nu, inf, 0),
                1e-12);
}

namespace {

/// A contact of two beads in 3D with n = e_x.
ContactPoint<3> point(double overlap) {
    ContactPoint<3> p;
    p.normal = Vec<3>{{1.0, 0.0, 0.0}};
    p.overlap = overlap;
    p.lever_i = p.lever_j = 1e-3;
    p.reduced_mass = 1e-6;
    p.effective_radius = 5e-4;
    return p;
}

} // namespace

TEST(CoulombSpring, SticksBelowTheLimitWithTheSpringForce) {
    ContactCoefficients c;
    c.stiffness = 1e3;
    c.tangential_stiffness = 300.0;
    c.friction = 0.5;
    TangentialSpring<3> h;
    ContactMotion<3> m;
    m.dv = Vec<3>{{0.0, 1e-3, 0.0}}; // tangential, along y
    const double dt = 1e-6;
    const auto r = LinearFrictional::evaluate(point(1e-5), m, c, h, dt, true);
    // xi = g_t dt; the spring that acts is half a step back, xi - g_t dt/2 (the trapezoidal
    // rule for a contact that began within the step): F_t = -k_t g_t dt/2 (|F_t| = 1.5e-7 N
    // << mu F_n = 5e-3 N), and the stored energy is that spring's.
    EXPECT_DOUBLE_EQ(h.xi[1], 1e-9);
    EXPECT_DOUBLE_EQ(r.force[1], -300.0 * 0.5e-9);
    EXPECT_DOUBLE_EQ(r.energy, 0.5 * 1e3 * 1e-10 + 0.5 * 300.0 * 0.25e-18);
    // A second step at the same g_t: the spring grows by g_t dt.
    const auto r2 = LinearFrictional::evaluate(point(1e-5), m, c, h, dt, true);
    EXPECT_DOUBLE_EQ(h.xi[1], 2e-9);
    EXPECT_DOUBLE_EQ(r2.force[1], -300.0 * 1.5e-9);
    EXPECT_DOUBLE_EQ(r.force[0], 1e3 * 1e-5);
    // Torques: -a n x F_t on both, a = 1e-3: n x F_t = e_x x (F_y e_y) = F_y e_z.
    EXPECT_DOUBLE_EQ(r.torque_i[2], -1e-3 * r.force[1]);
    EXPECT_DOUBLE_EQ(r.torque_j[2], -1e-3 * r.force[1]);
}

TEST(CoulombSpring, SlidesAtMuTimesTheNormalForce) {
    ContactCoefficients c;
    c.stiffness = 1e3;
    c.tangential_stiffness = 300.0;
    c.friction = 0.2;
    TangentialSpring<3> h;
    h.xi = Vec<3>{{0.0, 0.0, 1.0}}; // a large stretched spring along z
    ContactMotion<3> m;
    const auto r = LinearFrictional::evaluate(point(1e-5), m, c, h, 1e-6, true);
    const double fn = 1e3 * 1e-5;
    EXPECT_NEAR(std::hypot(r.force[1], r.force[2]), 0.2 * fn, 1e-15);
    // The spring is rescaled to the sliding force.
    EXPECT_NEAR(300.0 * norm(h.xi), 0.2 * fn, 1e-15);
}

TEST(CoulombSpring, ContactPointVelocityIncludesSpin) {
    // Bead i spinning about z with w; n = e_x, the contact point of i at -a n moves with
    // w x (-a e_x) = -a w e_y; j at rest. g = dv + n x (a_i w_i) = a w (e_x x e_z) = -a w e_y.
    ContactCoefficients c;
    c.stiffness = 1e3;
    c.tangential_stiffness = 1.0;
    c.friction = 1e9;
    TangentialSpring<3> h;
    ContactMotion<3> m;
    m.w_i = Spin<3>{{0.0, 0.0, 2.0}};
    (void)LinearFrictional::evaluate(point(1e-5), m, c, h, 1.0, true);
    EXPECT_DOUBLE_EQ(h.xi[1], -1e-3 * 2.0);
}

TEST(CoulombSpring, TwoDimensionalSpinIsCounterClockwise) {
    // A bead on the plate (n = +z), rolling to the right (v_x > 0) without slipping spins
    // clockwise: omega = -v/r, and the contact point is then at rest.
    ContactPoint<2> p;
    p.normal = Vec<2>{{0.0, 1.0}};
    p.overlap = 1e-6;
    p.lever_i = 1e-3;
    p.reduced_mass = 1.0;
    ContactCoefficients c;
    c.stiffness = 1e3;
    c.tangential_stiffness = 1.0;
    c.friction = 1.0;
    TangentialSpring<2> h;
    ContactMotion<2> m;
    m.dv = Vec<2>{{0.5, 0.0}};
    m.w_i = Spin<2>{{-0.5 / 1e-3}};
    (void)LinearFrictional::evaluate(p, m, c, h, 1.0, true);
    EXPECT_NEAR(h.xi[0], 0.0, 1e-15);
}

TEST(CollisionRule, SmoothPairConservesMomentumAndAppliesRestitution) {
    Vec<3> vi{{-1.0, -0.5, 0.25}};
    Vec<3> vj{{0.3, 0.2, 0.0}};
    const double mi = 2.0, mj = 3.0, e = 0.7;
    const double s = std::sqrt(3.0);
    const Vec<3> n{{1.0 / s, 1.0 / s, 1.0 / s}};
    const Vec<3> p0 = mi * vi + mj * vj;
    const double vn0 = dot(vi - vj, n);
    ASSERT_LT(vn0, 0.0);
    const Vec<3> t0 = (vi - vj) - vn0 * n;
    CollisionRule rule{e};
    Spin<3> wi{}, wj{};
    collide(rule, false, n, CollisionBody<3>{&vi, &wi, mi, 1 / mi, 1.0, 0.1},
            CollisionBody<3>{&vj, &wj, mj, 1 / mj, 1.0, 0.1});
    const Vec<3> p1 = mi * vi + mj * vj;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p1[k], p0[k], 1e-15);
    EXPECT_NEAR(dot(vi - vj, n), -e * vn0, 1e-15);
    const Vec<3> t1 = (vi - vj) - dot(vi - vj, n) * n;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(t1[k], t0[k], 1e-15);
    EXPECT_EQ(wi[0], 0.0);
}

TEST(CollisionRule, AxisAlignedWallReversesTheComponentExactly) {
    // The textbook bits: v_k -> -eps v_k, the other components untouched.
    Vec<2> v{{-0.3, 0.123456789}};
    Vec<2> wall{};
    Spin<2> w{};
    CollisionRule rule{0.9};
    collide(rule, false, Vec<2>{{1.0, 0.0}}, CollisionBody<2>{&v, &w, 1.0, 1.0, 1.0, 1.0},
            CollisionBody<2>{&wall, nullptr, 0.0, 0.0, 0.0, 0.0});
    EXPECT_EQ(v[0], -0.9 * -0.3);
    EXPECT_EQ(v[1], 0.123456789);
}

namespace {

/// Two equal spheres (q = 2/5) colliding with normal and tangential relative motion; returns
/// the post-collision tangential relative velocity of the surfaces, and checks linear and
/// angular momentum (about the contact point) conservation.
struct RoughOutcome {
    double gt_before, gt_after, gn_before, gn_after;
};
RoughOutcome rough_collision(const CollisionRule& rule, double vt) {
    const double m = 2.0, r = 0.5, q = 0.4, I = q * m * r * r;
    Vec<3> vi{{-1.0, vt, 0.0}}, vj{};
    Spin<3> wi{}, wj{};
    const Vec<3> n{{1.0, 0.0, 0.0}};
    auto g = [&] {
        Spin<3> W{};
        for (int k = 0; k < 3; ++k) W[k] = r * wi[k] + r * wj[k];
        return (vi - vj) - spin_cross(W, n);
    };
    const Vec<3> g0 = g();
    // Angular momentum about the contact point (origin): L = sum r_c x m v + I w, with
    // bead i at +r n and j at -r n.
    auto L = [&] {
        const Vec<3> ri = n * r, rj = n * -r;
        const Spin<3> li = lever_torque(ri, vi * m), lj = lever_torque(rj, vj * m);
        Spin<3> out{};
        for (int k = 0; k < 3; ++k) out[k] = li[k] + lj[k] + I * wi[k] + I * wj[k];
        return out;
    };
    const Spin<3> L0 = L();
    const Vec<3> p0 = vi * m + vj * m;
    collide(rule, false, n, CollisionBody<3>{&vi, &wi, m, 1 / m, 1 / I, r},
            CollisionBody<3>{&vj, &wj, m, 1 / m, 1 / I, r});
    const Vec<3> g1 = g();
    const Spin<3> L1 = L();
    const Vec<3> p1 = vi * m + vj * m;
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(L1[k], L0[k], 1e-14);
        EXPECT_NEAR(p1[k], p0[k], 1e-14);
    }
    return {g0[1], g1[1], g0[0], g1[0]};
}

} // namespace

TEST(CollisionRule, ConstantBetaReversesTheTangentialVelocityByBeta) {
    CollisionRule rule{0.8, TangentialRule::constant, 0.0, 0.4};
    const auto o = rough_collision(rule, 0.7);
    EXPECT_NEAR(o.gn_after, -0.8 * o.gn_before, 1e-14);
    EXPECT_NEAR(o.gt_after, -0.4 * o.gt_before, 1e-14);
}

TEST(CollisionRule, WaltonSticksBelowPsi0AndSlidesAbove) {
    // psi0 = mu (1 + eps)(1 + 1/q)/(1 + beta0) = 0.3 * 1.8 * 3.5 / 1.6 = 1.18125.
    const double mu = 0.3, eps = 0.8, beta0 = 0.6, q = 0.4;
    CollisionRule rule{eps, TangentialRule::walton, mu, beta0};
    const double psi0 = mu * (1 + eps) * (1 + 1 / q) / (1 + beta0);
    {
        const auto o = rough_collision(rule, 0.9 * psi0); // |g_n| = 1
        EXPECT_NEAR(o.gt_after, -beta0 * o.gt_before, 1e-14);
    }
    {
        const double psi = 1.5 * psi0;
        const auto o = rough_collision(rule, psi);
        const double beta = -1 + mu * (1 + eps) * (1 + 1 / q) / psi;
        EXPECT_NEAR(o.gt_after, -beta * o.gt_before, 1e-14);
    }
}

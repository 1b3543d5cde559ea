// The Hertz and Hertz-Mindlin contact laws against the DEM benchmark tests 1-4 of Chung & Ooi
// (Granular Matter 13, 643 (2011)), with their materials, and a bead that slides on the plate
// until it rolls. Reference numbers are Hertz theory (Johnson, Contact Mechanics, 1985) and
// rigid-body mechanics; docs/validation.md lists the results.
#include "support/two_body.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace vibrobed;
using test::hertz_scenario;
using test::record_collision;

namespace {

constexpr double kPi = std::numbers::pi;

double sphere_mass(double rho, double r) { return rho * 4.0 / 3.0 * kPi * r * r * r; }

/// Hertz theory of a head-on elastic impact at relative normal speed v of bodies of reduced
/// mass m, effective radius R and modulus E*: x_max from energy conservation,
/// F_max = (4/3) E* sqrt(R) x_max^(3/2), and t_c = 2.9432 x_max / v (Johnson, 11.1).
struct HertzImpact {
    double max_overlap, max_force, contact_time;
};
HertzImpact hertz_theory(double m, double R, double E_star, double v) {
    const double x = std::pow(15.0 * m * v * v / (16.0 * E_star * std::sqrt(R)), 0.4);
    return {x, 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(x, 1.5), 2.9432 * x / v};
}

/// A periodic, gravity-free 3D box of side L (no walls, no plate).
void make_periodic(Scenario& s, double L) {
    s.box.sides = SideBoundary::periodic;
    s.box.bottom = BottomBoundary::periodic;
    s.box.top = TopBoundary::periodic;
    s.box.height = L;
}

bool pair_touches(const MdEngine<3>& e) {
    for (auto c : e.state().pair_contact)
        if (c) return true;
    return false;
}
bool plate_touches(const MdEngine<3>& e) {
    return (e.state().wall_contact[0] & (1u << (2 * 2))) != 0; // face 2 (Dim - 1): the plate
}

/// A single sphere of radius r above the resting plate (periodic sides), moving with
/// velocity (vx, 0, -vz).
MdEngine<3> sphere_on_plane(const Scenario& s, double r, double vx, double vz, double dt) {
    ParticleState<3> st;
    st.position = {Vec<3>{{0.5 * s.box.width, 0.5 * s.box.width, r * 1.001}}};
    st.velocity = {Vec<3>{{vx, 0.0, -vz}}};
    st.diameter = {2 * r};
    st.mass = {s.mass_of(2 * r)};
    MdOptions o;
    o.timestep = dt;
    return MdEngine<3>(s, o, st);
}

} // namespace

// Test 1: elastic normal impact of two identical spheres (glass and limestone, r = 10 mm,
// +-10 m/s).
TEST(ChungOoi, Test1HeadOnImpactOfTwoSpheresMatchesHertzTheory) {
    struct Material {
        const char* name;
        double E, nu, rho;
    };
    for (const Material mat : {Material{"glass", 4.8e10, 0.20, 2800}, Material{"limestone", 2.0e10, 0.25, 2500}}) {
        const double r = 0.010, v = 10.0, L = 0.2;
        Scenario s = hertz_scenario(2, 2 * r, mat.rho, mat.E, mat.nu, 0.0, 1.0, L);
        make_periodic(s, L);
        const double m = sphere_mass(mat.rho, r);
        const auto th = hertz_theory(0.5 * m, 0.5 * r, mat.E / (2 * (1 - mat.nu * mat.nu)), 2 * v);
        ParticleState<3> st;
        st.position = {Vec<3>{{0.1 - r * 1.001, 0.1, 0.1}}, Vec<3>{{0.1 + r * 1.001, 0.1, 0.1}}};
        st.velocity = {Vec<3>{{v, 0, 0}}, Vec<3>{{-v, 0, 0}}};
        st.diameter = {2 * r, 2 * r};
        st.mass = {m, m};
        MdOptions o;
        o.timestep = th.contact_time / 2000.0;
        MdEngine<3> e(s, o, st);
        const auto rec = record_collision(e, pair_touches);
        EXPECT_NEAR(rec.max_overlap / th.max_overlap, 1.0, 0.01) << mat.name;
        EXPECT_NEAR(rec.max_force / th.max_force, 1.0, 0.01) << mat.name;
        EXPECT_NEAR(rec.duration / th.contact_time, 1.0, 0.01) << mat.name;
        // Elastic: the spheres leave with their impact speeds, reversed.
        EXPECT_NEAR(rec.after.velocity[0][0], -v, 1e-3 * v) << mat.name;
        EXPECT_NEAR(rec.after.velocity[1][0], v, 1e-3 * v) << mat.name;
    }
}

// Test 2: elastic normal impact of a sphere (r = 0.1 m, 0.2 m/s) with a rigid plane
// (aluminium and magnesium alloy).
TEST(ChungOoi, Test2SphereOnRigidPlaneMatchesHertzTheory) {
    struct Material {
        const char* name;
        double E, nu, rho;
    };
    for (const Material mat : {Material{"Al alloy", 7.0e10, 0.30, 2699}, Material{"Mg alloy", 4.0e10, 0.35, 1800}}) {
        const double r = 0.10, v = 0.2, L = 1.0;
        Scenario s = hertz_scenario(1, 2 * r, mat.rho, mat.E, mat.nu, 0.0, 1.0, L);
        s.box.sides = SideBoundary::periodic;
        const double m = sphere_mass(mat.rho, r);
        const auto th = hertz_theory(m, r, mat.E / (1 - mat.nu * mat.nu), v);
        MdEngine<3> e = sphere_on_plane(s, r, 0.0, v, th.contact_time / 2000.0);
        const auto rec = record_collision(e, plate_touches);
        EXPECT_NEAR(rec.max_overlap / th.max_overlap, 1.0, 0.01) << mat.name;
        EXPECT_NEAR(rec.max_force / th.max_force, 1.0, 0.01) << mat.name;
        EXPECT_NEAR(rec.duration / th.contact_time, 1.0, 0.01) << mat.name;
        EXPECT_NEAR(rec.after.velocity[0][2], v, 1e-3 * v) << mat.name;
    }
}

// Test 3: normal impact on a rigid plane with a set restitution (aluminium oxide and cast
// iron, r = 2.5 mm, 3.9 m/s): the measured restitution is the one set, at any speed
// (Tsuji's damping).
TEST(ChungOoi, Test3RestitutionIsTheOneSetAtEverySpeed) {
    struct Material {
        const char* name;
        double E, nu, rho;
    };
    for (const Material mat : {Material{"Al oxide", 3.8e11, 0.23, 4000}, Material{"cast iron", 1.0e11, 0.25, 7000}}) {
        const double r = 0.0025;
        for (double eps : {0.2, 0.5, 0.8, 0.95, 1.0})
            for (double v : {0.39, 3.9}) {
                Scenario s = hertz_scenario(1, 2 * r, mat.rho, mat.E, mat.nu, 0.0, eps, 0.05);
                s.box.sides = SideBoundary::periodic;
                const double m = sphere_mass(mat.rho, r);
                const auto th = hertz_theory(m, r, mat.E / (1 - mat.nu * mat.nu), v);
                MdEngine<3> e = sphere_on_plane(s, r, 0.0, v, th.contact_time / 2000.0);
                const auto rec = record_collision(e, plate_touches);
                EXPECT_NEAR(rec.after.velocity[0][2] / v, eps, 0.01 * eps)
                    << mat.name << " eps " << eps << " v " << v;
            }
    }
}

// Test 4: oblique impact of an aluminium-oxide sphere (r = 2.5 mm, mu = 0.092) on a rigid plane
// at 3.9 m/s and incident angles theta from the normal. In the gross-sliding regime
// (tan theta > mu (1 + eps)(1 + 1/q) = 0.644, theta > 32.8 deg) the friction force is mu F_n
// throughout, so v_t' = v_t - mu (1 + eps) v_n and w' = mu (1 + eps) v_n / (q r) exactly;
// below it the contact point sticks (Mindlin-Deresiewicz micro-slip), and energy can only be
// lost and the tangential impulse can never exceed mu times the normal one (the spin stays
// at or below the sliding value, the tangential speed at or above it). Measured values are in
// docs/validation.md.
TEST(ChungOoi, Test4ObliqueImpactFollowsCoulombInGrossSliding) {
    const double E = 3.8e11, nu = 0.23, rho = 4000, r = 0.0025, mu = 0.092, V = 3.9;
    const double q = 0.4, eps = 1.0;
    const double m = sphere_mass(rho, r);
    const double tc = hertz_theory(m, r, E / (1 - nu * nu), V).contact_time;
    for (double deg : {5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0}) {
        const double th = deg * kPi / 180.0;
        const double vn = V * std::cos(th), vt = V * std::sin(th);
        Scenario s = hertz_scenario(1, 2 * r, rho, E, nu, mu, eps, 0.05);
        s.box.sides = SideBoundary::periodic;
        MdEngine<3> e = sphere_on_plane(s, r, vt, vn, tc / 2000.0);
        const auto rec = record_collision(e, plate_touches);
        const double vt_after = rec.after.velocity[0][0];
        const double w_after = rec.after.spin[0][1];
        const double et = vt_after / vt;
        // Energy is never created; the normal part is elastic.
        const double I = q * m * r * r;
        const double e_before = 0.5 * m * V * V;
        const double e_after = 0.5 * m * norm2(rec.after.velocity[0]) + 0.5 * I * w_after * w_after;
        EXPECT_LE(e_after, e_before * (1 + 1e-9)) << deg;
        EXPECT_NEAR(rec.after.velocity[0][2], vn, 1e-3 * vn) << deg;
        if (std::tan(th) > mu * (1 + eps) * (1 + 1 / q) * 1.05) {
            EXPECT_NEAR(et, 1.0 - mu * (1 + eps) * vn / vt, 0.01) << deg;
            EXPECT_NEAR(w_after * q * r / (mu * (1 + eps) * vn), 1.0, 0.01) << deg;
        } else {
            // Sticking regime: the sphere leaves spinning forward (w > 0 about +y), within
            // the Coulomb bounds.
            EXPECT_GT(w_after, 0.0) << deg;
            EXPECT_LE(w_after * q * r, mu * (1 + eps) * vn * (1 + 1e-6)) << deg;
            EXPECT_GE(et, 1.0 - mu * (1 + eps) * vn / vt - 1e-6) << deg;
            EXPECT_LT(et, 1.0) << deg;
        }
        std::printf("  theta %4.0f deg: e_t = %.4f, w' = %.2f 1/s\n", deg, et, w_after);
    }
}

namespace {

/// A bead resting on the plate, given a horizontal speed u0 and no spin, slides until friction
/// has made it roll: with I = q m r^2 the sliding ends at t_s = q u0 / ((1 + q) mu g) and it
/// rolls on at u0 / (1 + q) with w r = v (q = 2/5: t_s = 2 u0 / (7 mu g), 5 u0 / 7).
template <int Dim> void slide_then_roll(NormalLaw law) {
    const double d = 1e-3, u0 = 0.5, mu = 0.3, g = 9.81, q = 0.4;
    Scenario s;
    s.particles.count = 1;
    s.particles.diameter = d;
    s.box.width = 0.1;
    s.box.depth = 0.1;
    s.box.sides = SideBoundary::periodic;
    s.gravity = g;
    s.contact.model = law;
    s.contact.restitution = 0.9;
    s.contact.wall_restitution = 0.9;
    s.contact.contact_time = 5e-5;
    if (law == NormalLaw::hertz) s.contact.poisson_ratio = 0.3;
    s.contact.friction = mu;
    s.particles.inertia_factor = q;
    const double m = s.mass_of(d), r = 0.5 * d;
    ParticleState<Dim> st;
    Vec<Dim> x{};
    x[0] = 0.05;
    if constexpr (Dim == 3) x[1] = 0.05;
    // Resting depth: m g = K_w delta (linear) or k_w delta^(3/2) (Hertz), from the engine's
    // own coefficients.
    const auto model = make_md_contact_model(s);
    const auto wc = model.wall(m, r);
    const double delta = law == NormalLaw::linear ? m * g / wc.stiffness
                                                  : std::pow(m * g / (wc.stiffness * std::sqrt(r)), 2.0 / 3.0);
    x.z() = r - delta;
    Vec<Dim> v{};
    v[0] = u0;
    st.position = {x};
    st.velocity = {v};
    st.diameter = {d};
    st.mass = {m};
    MdOptions o;
    o.timestep = 1e-6;
    MdEngine<Dim> e(s, o, st);
    const double ts = q * u0 / ((1 + q) * mu * g);
    // Rolling: the contact point is at rest, v_x = w r (3D, w about +y) or v_x = -w r (2D).
    auto slip = [&](const Snapshot<Dim>& sn) {
        const double wr = (Dim == 3 ? sn.spin[0][1] : -sn.spin[0][0]) * r;
        return sn.velocity[0][0] - wr;
    };
    double t_roll = -1.0;
    while (e.time() < 2.0 * ts) {
        e.step();
        if (t_roll < 0.0 && slip(e.snapshot()) < 1e-3 * u0) t_roll = e.time();
    }
    EXPECT_NEAR(t_roll / ts, 1.0, 0.01);
    // Rolling on: average over the rest of the run (the stuck spring oscillates a little).
    double v_sum = 0.0, wr_sum = 0.0;
    int n = 0;
    while (e.time() < 3.0 * ts) {
        e.step();
        const auto sn = e.snapshot();
        v_sum += sn.velocity[0][0];
        wr_sum += (Dim == 3 ? sn.spin[0][1] : -sn.spin[0][0]) * r;
        ++n;
    }
    EXPECT_NEAR(v_sum / n / (u0 / (1 + q)), 1.0, 0.01);
    EXPECT_NEAR(wr_sum / v_sum, 1.0, 0.01);
}

} // namespace

TEST(SlideThenRoll, LinearLaw2D) { slide_then_roll<2>(NormalLaw::linear); }
TEST(SlideThenRoll, LinearLaw3D) { slide_then_roll<3>(NormalLaw::linear); }
TEST(SlideThenRoll, HertzLaw3D) { slide_then_roll<3>(NormalLaw::hertz); }

// The automatic MD step resolves a sticking Hertz-Mindlin contact's tangential oscillation,
// which is faster than the normal one (omega_t/omega_n = sqrt(2 (1 - nu)/(2 - nu) (1 + q)/q),
// 1.70 for nu = 0.3 spheres): a sphere hits the plate at a small angle with a large mu and
// sticks; its contact point's tangential restitution beta0 = -g_t'/g_t (about -0.91: the
// tangential spring reverses the contact point almost twice) depends on where within a step
// the contact begins, so the worst error over eight starting heights within a step is compared.
TEST(HertzMindlin, AutomaticStepResolvesTheStickingTangentialOscillation) {
    const double E = 2.1e11, nu = 0.3, rho = 7850, r = 0.5e-3, mu = 1.0, eps = 0.9, V = 1.0;
    const double th = 10.0 * kPi / 180.0;
    const double vn = V * std::cos(th), vt = V * std::sin(th);
    Scenario s = hertz_scenario(1, 2 * r, rho, E, nu, mu, eps, 0.05);
    s.dim = 3;
    s.box.sides = SideBoundary::periodic;
    const double ratio = md_tangential_frequency_ratio(s);
    EXPECT_NEAR(ratio, std::sqrt(2 * (1 - nu) / (2 - nu) * (1 + 0.4) / 0.4), 1e-12);
    const double dt_auto = md_automatic_timestep(s, V);
    const double dt_old = md_min_contact_time(s, V) / 50.0; // the step without the ratio
    EXPECT_NEAR(dt_old / dt_auto, ratio, 1e-12);
    auto beta0 = [&](double dt, double start) {
        ParticleState<3> st;
        st.position = {Vec<3>{{0.025, 0.025, r + 1e-7 + start * vn * dt}}};
        st.velocity = {Vec<3>{{vt, 0.0, -vn}}};
        st.diameter = {2 * r};
        st.mass = {s.mass_of(2 * r)};
        MdOptions o;
        o.timestep = dt;
        MdEngine<3> e(s, o, st);
        const auto rec = record_collision(e, plate_touches);
        // Contact point at -r e_z: g_t = v_x - r w_y.
        return -(rec.after.velocity[0][0] - r * rec.after.spin[0][1]) / vt;
    };
    const double converged = beta0(dt_old / 100.0, 0.0); // t_c,min/5000
    auto worst_error = [&](double dt) {
        double worst = 0.0;
        for (int k = 0; k < 8; ++k)
            worst = std::max(worst, std::abs(beta0(dt, k / 8.0) - converged));
        return worst;
    };
    const double at_auto = worst_error(dt_auto), at_old = worst_error(dt_old);
    std::printf("  Hertz-Mindlin sticking beta0 = %.5f (t_c,min/5000); worst error over the "
                "contact's start in a step: %.4f at the automatic step, %.4f at t_c,min/50\n",
                converged, at_auto, at_old);
    // The error is first order in the step (where the contact begins within it): 0.021 at
    // the automatic step (2% of beta0, as the normal restitution's error at t_c/50,
    // docs/validation.md), against 0.036 at the step that ignored the tangential spring; a
    // first-order error shrinks by the ratio of the steps, 1.70.
    EXPECT_LT(std::abs(converged), 1.0);
    EXPECT_LT(at_auto, 0.025);
    EXPECT_LT(at_auto, at_old / 1.4);
}

// omega_t/omega_n is 1 where the step needs no change: no friction, the linear law (whose
// k_t the pre-flight checks), a column; for disks q = 1/2 gives a smaller ratio.
TEST(HertzMindlin, TangentialFrequencyRatioOnlyShortensHertzFrictionSteps) {
    Scenario s = hertz_scenario(10, 1e-3, 7850, 2.1e11, 0.3, 0.5, 0.9, 0.05);
    s.dim = 2;
    s.particles.inertia_factor = 0.5;
    // 2 (1 - nu)/(2 - nu) = 1.4/1.7, (1 + q)/q = 3.
    EXPECT_NEAR(md_tangential_frequency_ratio(s), std::sqrt(1.4 / 1.7 * 3.0), 1e-12);
    s.dim = 1;
    EXPECT_EQ(md_tangential_frequency_ratio(s), 1.0);
    s.dim = 3;
    s.contact.friction = 0.0;
    s.contact.wall_friction = 0.0;
    EXPECT_EQ(md_tangential_frequency_ratio(s), 1.0);
    Scenario lin = s;
    lin.contact = ContactSpec::linear(0.9, 0.9, 1e-4);
    lin.contact.friction = 0.5;
    EXPECT_EQ(md_tangential_frequency_ratio(lin), 1.0);
    EXPECT_EQ(md_automatic_timestep(lin, 0.0), md_min_contact_time(lin, 0.0) / 50.0);
}

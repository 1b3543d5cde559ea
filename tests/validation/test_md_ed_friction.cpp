// MD with friction against ED with Walton's rule on a bed with sigma >> 1 (issue of the
// contact laws, acceptance): the paper's Fig. 2(b) bed (N = 50, f = 100 Hz, alpha = 10,
// eps = 0.92, eps_w = 0.96) with mu = 0.5 for beads, walls and plate. ED's sticking tangential
// restitution beta0 is what MD's tangential spring gives for sticking impacts, measured here
// from two-body MD collisions with the same coefficients: with k_t/k_n = 2/7 and q = 2/5 the
// tangential and normal oscillations have the same undamped period, so beta0 is close to +1.
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/runner/run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace vibrobed;

namespace {

constexpr double kContactTime = 2.2e-5, kMu = 0.5;

/// -g_t'/g_t of a nearly head-on (g_t/g_n = 0.1: sticking) MD collision of two beads
/// (pair = true) or of a bead with the plate, eps and eps_w as on the bed.
double md_sticking_beta(bool pair) {
    Scenario s;
    s.particles.count = pair ? 2 : 1;
    s.particles.diameter = 1e-3;
    s.box.width = 20e-3;
    s.box.sides = SideBoundary::periodic;
    if (pair) {
        s.box.bottom = BottomBoundary::periodic;
        s.box.top = TopBoundary::periodic;
        s.box.height = 20e-3;
    }
    s.gravity = 0.0;
    s.contact = ContactSpec::linear(0.92, 0.96, kContactTime);
    s.contact.friction = kMu;
    const double vn = 0.5, vt = 0.1 * vn, r = 0.5e-3;
    ParticleState<2> st;
    if (pair) {
        // Nearly touching (a gap of 1e-7 m): the line of centres at contact is the x axis
        // to 1e-5 rad, so g_t below is along the contact's tangent (from 0.2 mm apart the
        // tangential approach tilted it by 0.02 rad, which made g_t/g_n 0.12, not 0.1).
        st.position = {Vec<2>{{9.5e-3 - 0.5e-7, 10e-3}}, Vec<2>{{10.5e-3 + 0.5e-7, 10e-3}}};
        st.velocity = {Vec<2>{{0.5 * vn, 0.5 * vt}}, Vec<2>{{-0.5 * vn, -0.5 * vt}}};
        st.diameter = {1e-3, 1e-3};
        st.mass = {s.mass_of(1e-3), s.mass_of(1e-3)};
    } else {
        st.position = {Vec<2>{{10e-3, 0.6e-3}}};
        st.velocity = {Vec<2>{{vt, -vn}}};
        st.diameter = {1e-3};
        st.mass = {s.mass_of(1e-3)};
    }
    // The bed's automatic step (t_c/50): the spring is second order in the step, so this is
    // the beta0 of the MD bed below (to 1e-3 at t_c/200, docs/physics.md).
    MdOptions o;
    o.timestep = kContactTime / 50.0;
    MdEngine<2> e(s, o, st);
    e.advance_to(std::round(0.003 / o.timestep) * o.timestep);
    const auto sn = e.snapshot();
    // Contact-point relative velocity g = v_i - v_j + n x (a_i w_i + a_j w_j) (core/vec.hpp).
    if (pair) {
        const Vec<2> n{{-1.0, 0.0}}; // from bead 1 to bead 0
        const Spin<2> W{{r * sn.spin[0][0] + r * sn.spin[1][0]}};
        const Vec<2> g = sn.velocity[0] - sn.velocity[1] - spin_cross<2>(W, n);
        return -g[1] / vt;
    }
    // On the plate (n = +z): the contact point moves with v_x + w r.
    return -(sn.velocity[0][0] + sn.spin[0][0] * r) / vt;
}

Observables run_bed(const std::string& engine, double beta_pair, double beta_wall) {
    std::vector<std::string> sets = {"engine=\"" + engine + "\"",
                                     "contact.friction=" + std::to_string(kMu),
                                     "run.transient_cycles=200", "run.measure_cycles=1000",
                                     "run.samples_per_cycle=4"};
    if (engine == "ed") {
        sets.push_back("contact.contact_time=2.2e-6"); // TC model as a collapse guard only
        sets.push_back("ed.tangential_restitution=" + std::to_string(beta_pair));
        sets.push_back("ed.wall_tangential_restitution=" + std::to_string(beta_wall));
    }
    const auto c = load_scenario_file(
        std::string(VIBROBED_SOURCE_DIR) + "/examples/fig2b_n50_f100_alpha10.toml", sets);
    return run_scenario(c).observables;
}

} // namespace

TEST(MdEdFriction, SpringGivesANearlyElasticStickingRestitution) {
    const double bp = md_sticking_beta(true), bw = md_sticking_beta(false);
    std::printf("MD sticking impacts: beta0 = %.4f (bead-bead), %.4f (bead-plate)\n", bp, bw);
    // -cos(omega_t t_c) with omega_t = omega0 (k_t/K = 2/7, q = 2/5) and t_c slightly above
    // pi/omega0 (the normal damping): 1 - O(1e-4). A first-order spring gave 0.95 here.
    EXPECT_GT(bp, 0.99);
    EXPECT_LT(bp, 1.0 + 1e-6);
    EXPECT_GT(bw, 0.99);
    EXPECT_LT(bw, 1.0 + 1e-6);
}

TEST(MdEdFriction, DeltaHAgreesWithinErrorsOnAFluidisedBed) {
    const double bp = md_sticking_beta(true), bw = md_sticking_beta(false);
    const auto md = run_bed("md", bp, bw);
    const auto ed = run_bed("ed", bp, bw);
    const double a = md.delta_h, ea = md.delta_h_error.value();
    const double b = ed.delta_h, eb = ed.delta_h_error.value();
    const double comb = std::hypot(ea, eb);
    std::printf("mu = %.1f: MD %.4e +- %.1e m (sigma %.0f, T_rot/T_tr %.3f), ED %.4e +- %.1e m "
                "(T_rot/T_tr %.3f): %.2f sigma\n",
                kMu, a, ea, md.sigma.value(), md.temperature_ratio.value_or(0.0), b, eb,
                ed.temperature_ratio.value_or(0.0), std::abs(a - b) / comb);
    EXPECT_GT(md.sigma.value(), 10.0);
    EXPECT_LT(comb, 0.05 * b);
    EXPECT_LT(std::abs(a - b), 3.0 * comb);
    // Friction matters: the frictionless bed rises much higher (MD: 4.03 mm, docs/validation.md).
    EXPECT_LT(a, 0.8 * 4.03e-3);
}

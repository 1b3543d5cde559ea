// The event-driven engine in a vertical cylinder and in the 1D column: curved-wall events
// against brute-force time stepping, the grazing collapse at an inelastic curved wall (the
// TC model keeps the run going; without it the safety net stops it), and the inelastic
// collapse of a column (the same two outcomes).
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/rng.hpp"
#include "vibrobed/ed/ed_engine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace vibrobed {
namespace {

constexpr double kD0 = 1e-3;
constexpr double kR = 4e-3; // cylinder radius R [m]

/// A cylinder of radius kR, periodic top and bottom of height 10 d0, no gravity: the
/// horizontal billiard of one bead (the vertical motion is uniform and periodic).
Scenario billiard(double eps_w, double t_c) {
    Scenario s;
    s.dim = 3;
    s.particles.count = 1;
    s.particles.diameter = kD0;
    s.box.shape = BoxShape::cylinder;
    s.box.radius = kR;
    s.box.bottom = BottomBoundary::periodic;
    s.box.top = TopBoundary::periodic;
    s.box.height = 10 * kD0;
    s.gravity = 0.0;
    s.contact = ContactSpec::linear(1.0, eps_w, t_c);
    return s;
}

ParticleState<3> one_bead(const Vec<3>& r, const Vec<3>& v) {
    ParticleState<3> st;
    st.position = {r};
    st.velocity = {v};
    st.diameter = {kD0};
    st.mass = {7850.0 * std::numbers::pi * kD0 * kD0 * kD0 / 6.0};
    return st;
}

/// Brute force: straight flight in steps of dt; a step that ends beyond the reach S = R - r
/// is cut at the crossing (bisection on the segment to 1e-15 of a step) and the velocity
/// reflected there with restitution e: v -= (1 + e)(v.n) n, n the outward normal.
struct BruteForce {
    double x, y, vx, vy;
    BruteForce(double x0, double y0, double vx0, double vy0) : x(x0), y(y0), vx(vx0), vy(vy0) {}
    std::size_t hits = 0;
    std::vector<double> hit_times;
    void run(double t_end, double dt, double S, double e, std::size_t max_hits = SIZE_MAX) {
        double t = 0.0;
        while (t < t_end && hits < max_hits) {
            const double h = std::min(dt, t_end - t);
            if (std::hypot(x + vx * h, y + vy * h) <= S) {
                x += vx * h;
                y += vy * h;
                t += h;
                continue;
            }
            double lo = 0.0, hi = h;
            for (int k = 0; k < 200 && hi - lo > 1e-15 * h; ++k) {
                const double mid = 0.5 * (lo + hi);
                (std::hypot(x + vx * mid, y + vy * mid) <= S ? lo : hi) = mid;
            }
            x += vx * lo;
            y += vy * lo;
            t += lo;
            const double rho = std::hypot(x, y);
            const double nx = x / rho, ny = y / rho;
            const double vn = vx * nx + vy * ny;
            vx -= (1.0 + e) * vn * nx;
            vy -= (1.0 + e) * vn * ny;
            ++hits;
            hit_times.push_back(t);
        }
    }
};

TEST(EdCylinder, WallEventsAgreeWithBruteForceTimeStepping) {
    // Random beads inside, elastic and inelastic walls, up to about 20 wall hits each: the
    // same hits, and positions and velocities within the brute force's own accuracy.
    Rng rng(7, RngStream::initial_positions);
    const double S = kR - 0.5 * kD0;
    for (int trial = 0; trial < 40; ++trial) {
        const double e = trial % 2 == 0 ? 1.0 : 0.9;
        double x = 0, y = 0;
        do {
            x = rng.uniform(-S, S);
            y = rng.uniform(-S, S);
        } while (std::hypot(x, y) >= 0.95 * S);
        const double vx = rng.normal(), vy = rng.normal(), vz = rng.normal();
        double t_end = 20 * (2 * S) / std::hypot(vx, vy) * 0.7;
        const double dt = 1e-3 * S / std::hypot(vx, vy);
        if (e < 1.0) {
            // An inelastic wall shortens the chords (the grazing collapse below): stop
            // halfway between the 8th and the 9th hit.
            BruteForce probe{x, y, vx, vy};
            probe.run(t_end, dt, S, e, 9);
            if (probe.hits == 9) t_end = 0.5 * (probe.hit_times[7] + probe.hit_times[8]);
        }
        EdOptions o;
        o.tc_model = false;
        EdEngine<3> engine(billiard(e, 0.0), o,
                           one_bead(Vec<3>{{kR + x, kR + y, 5 * kD0}}, Vec<3>{{vx, vy, vz}}));
        engine.advance_to(t_end);
        const auto snap = engine.snapshot();
        BruteForce b{x, y, vx, vy};
        b.run(t_end, dt, S, e);
        EXPECT_EQ(engine.stats().collisions.wall, b.hits) << trial;
        EXPECT_GT(b.hits, 5u) << trial;
        EXPECT_NEAR(snap.position[0][0] - kR, b.x, 1e-9 * kD0) << trial;
        EXPECT_NEAR(snap.position[0][1] - kR, b.y, 1e-9 * kD0) << trial;
        EXPECT_NEAR(snap.velocity[0][0], b.vx, 1e-9 * std::hypot(vx, vy)) << trial;
        EXPECT_NEAR(snap.velocity[0][1], b.vy, 1e-9 * std::hypot(vx, vy)) << trial;
        // The vertical motion is untouched by the curved wall.
        EXPECT_EQ(snap.velocity[0][2], vz) << trial;
        EXPECT_LT(engine.stats().max_overlap, 1e-12 * kD0) << trial;
    }
}

TEST(EdCylinder, GrazingCollapseAtAnInelasticWallIsCaughtByTheTcModel) {
    // eps_w = 0.8: each bounce turns tan(psi) into 0.8 tan(psi) (psi the angle to the
    // tangent) and the chords shorten at least by the factor 0.8, so a lone bead would make
    // infinitely many collisions in a finite time. With the TC model the chords shrink to
    // t_c and then stay there (collisions closer than t_c are elastic and keep psi).
    const double t_c = 1e-5;
    const Vec<3> r{{kR + 1e-3, kR, 5 * kD0}}, v{{0.3, 0.4, 0.0}};
    EdOptions o;
    EdEngine<3> engine(billiard(0.8, t_c), o, one_bead(r, v));
    engine.advance_to(1.0);
    const auto st = engine.stats();
    const auto firings = st.extra[7].second; // tc_model_firings
    EXPECT_GT(firings, 0.9 * static_cast<double>(st.collisions.wall));
    // About one collision per t_c at most: the rate is bounded.
    EXPECT_GT(st.collisions.wall, 10000u);
    EXPECT_LT(static_cast<double>(st.collisions.wall), 1.0 / (0.8 * 0.5 * t_c));
    // The bead keeps circulating along the wall with its tangential speed.
    const auto snap = engine.snapshot();
    const double rho = std::hypot(snap.position[0][0] - kR, snap.position[0][1] - kR);
    EXPECT_LE(rho, kR - 0.5 * kD0 + 1e-12 * kD0);
    EXPECT_GT(std::hypot(snap.velocity[0][0], snap.velocity[0][1]), 0.1);

    // Without the TC model the collision rate runs away and the safety net stops the run.
    EdOptions off;
    off.tc_model = false;
    off.max_events_per_bead_per_cycle = 1e5;
    EdEngine<3> bare(billiard(0.8, 0.0), off, one_bead(r, v));
    EXPECT_THROW(bare.advance_to(1.0), SimulationError);
}

/// A column of n beads on a plate at f = 50 Hz and acceleration alpha, restitution eps =
/// eps_w.
Scenario column(std::size_t n, double eps, double alpha, double t_c) {
    Scenario s;
    s.dim = 1;
    s.particles.count = n;
    s.particles.diameter = kD0;
    const double f = 50.0, w = 2 * std::numbers::pi * f;
    s.drive = {alpha * 9.81 / (w * w), f};
    s.contact = ContactSpec::linear(eps, eps, t_c);
    return s;
}

TEST(EdColumn, InelasticCollapseIsCaughtByThePublishedTcModel) {
    // N = 20 beads with eps = 0.7 (X = N(1 - eps) = 6, far beyond the fluidised range),
    // from the lattice (gaps of 1e-9 d0): the column collapses at once (ever faster
    // collisions, McNamara & Young), with intervals far below any fraction of t_c. The
    // published TC model (ed.tc_min_interval = 0: every collision within t_c of the previous
    // one is elastic) keeps the run going; the TC window of the default
    // (tc_min_interval = 0.5, docs/ed.md) does not reach those intervals, and without the TC
    // model there is nothing to stop the collapse: both runs are stopped by the safety nets
    // with a SimulationError instead of hanging.
    const Scenario s = column(20, 0.7, 4.0, 1e-5);
    const auto init = build_initial_state<1>(s, {.play = ed_lattice_play});
    EdOptions published;
    published.tc_min_interval = 0.0;
    EdEngine<1> with_tc(s, published, init);
    with_tc.advance_to(1.0);
    const auto st = with_tc.stats();
    EXPECT_GT(st.extra[8].second, 0.1); // tc_model_fraction: the column is dense
    EXPECT_GT(st.collisions.pair, 10000u);
    // The column stays ordered (no bead passes another: overlaps are round-off only).
    EXPECT_LT(st.max_overlap, 1e-9 * kD0);
    const auto snap = with_tc.snapshot();
    for (std::size_t i = 1; i < snap.size(); ++i)
        EXPECT_GT(snap.position[i].z() - snap.position[i - 1].z(), kD0 * (1 - 1e-9)) << i;

    EdEngine<1> window(s, EdOptions{}, init);
    EXPECT_THROW(window.advance_to(1.0), SimulationError);
    EdOptions off;
    off.tc_model = false;
    off.max_events_per_bead_per_cycle = 1e5;
    EdEngine<1> bare(s, off, init);
    EXPECT_THROW(bare.advance_to(1.0), SimulationError);
}

TEST(EdColumn, FluidisedColumnRarelyNeedsTheTcModel) {
    // X = 10 (1 - 0.995) = 0.05, the regime of Eq. 4 (A0 omega = 0.2 m/s): after the start
    // the TC model fires in well under 1% of the collisions, with the default window and
    // with the published rule alike.
    const Scenario s = column(10, 0.995, 6.4, 1e-5);
    for (const double tc_min : {0.5, 0.0}) {
        EdOptions o;
        o.tc_min_interval = tc_min;
        EdEngine<1> e(s, o, build_initial_state<1>(s, {.play = ed_lattice_play}));
        e.advance_to(2.0); // 100 cycles of transient
        const auto a = e.stats();
        e.advance_to(42.0);
        const auto b = e.stats();
        const double collisions = static_cast<double>(b.collisions.total() - a.collisions.total());
        EXPECT_GT(collisions, 10000.0) << tc_min;
        EXPECT_LT((b.extra[7].second - a.extra[7].second) / collisions, 0.01) << tc_min;
    }
}

} // namespace
} // namespace vibrobed

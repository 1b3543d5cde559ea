// Event-driven engine (ed/ed_engine.hpp): exact free flight and bounces, conservation laws,
// the plate at alpha just below and above 1, overlap bounds, no hangs (issue 3, acceptance
// tests (a), (c), (e), (g)).
#include "vibrobed/core/error.hpp"
#include "vibrobed/ed/ed_engine.hpp"
#include "vibrobed/ed/kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace vibrobed {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kD0 = 1e-3; // d0 [m], the paper's bead diameter
constexpr double kG = 9.81;  // g [m/s^2], the paper's gravity

static_assert(Engine<EdEngine<2>>);
static_assert(Engine<EdEngine<3>>);

/// A bed in a box with side walls and an open top on a plate driven at frequency f [Hz] and
/// dimensionless acceleration alpha (A0 = alpha g / omega^2).
Scenario bed(std::size_t n, double width_d0, double f, double alpha, double eps, double eps_w,
             double t_c) {
    Scenario s;
    s.particles.count = n;
    s.particles.diameter = kD0;
    s.box.width = width_d0 * kD0;
    const double w = 2 * kPi * f;
    s.drive = {f > 0.0 ? alpha * kG / (w * w) : 0.0, f};
    s.contact = ContactSpec::linear(eps, eps_w, t_c);
    s.gravity = kG;
    return s;
}

/// A gas with no gravity, periodic in every direction, in a square (cube) of side width_d0.
Scenario periodic_gas(std::size_t n, double width_d0, double eps, double speed) {
    Scenario s;
    s.particles.count = n;
    s.particles.diameter = kD0;
    s.box.width = width_d0 * kD0;
    s.box.sides = SideBoundary::periodic;
    s.box.bottom = BottomBoundary::periodic;
    s.box.top = TopBoundary::periodic;
    s.box.height = width_d0 * kD0;
    s.particles.initial = InitialPlacement::random;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = speed;
    s.contact = ContactSpec::linear(eps, 1.0, 0.0);
    s.gravity = 0.0;
    return s;
}

EdOptions no_tc() {
    EdOptions o;
    o.tc_model = false;
    return o;
}

/// Kinetic energy sum m v^2/2 [J].
template <int Dim> double kinetic(const Snapshot<Dim>& s) {
    double e = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) e += 0.5 * s.mass[i] * norm2(s.velocity[i]);
    return e;
}
/// Kinetic plus gravitational energy sum (m v^2/2 + m g z) [J].
template <int Dim> double total_energy(const Snapshot<Dim>& s, double g) {
    double e = kinetic(s);
    for (std::size_t i = 0; i < s.size(); ++i) e += s.mass[i] * g * s.position[i].z();
    return e;
}

template <int Dim> ParticleState<Dim> one_bead(const Vec<Dim>& r, const Vec<Dim>& v) {
    ParticleState<Dim> st;
    st.position = {r};
    st.velocity = {v};
    st.diameter = {kD0};
    st.mass = {7850.0 * kPi * kD0 * kD0 * kD0 / 6.0};
    return st;
}

/// Largest overlap [m] in a snapshot: bead pairs (minimum image on periodic axes), side
/// walls, lid, plate. Brute force over all pairs.
template <int Dim> double snapshot_overlap(const Snapshot<Dim>& s, const Scenario& sc) {
    double worst = -std::numeric_limits<double>::infinity();
    const double L = sc.box.width;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double ri = 0.5 * s.diameter[i];
        for (std::size_t j = i + 1; j < s.size(); ++j) {
            Vec<Dim> dr = s.position[i] - s.position[j];
            for (int k = 0; k < Dim - 1; ++k)
                if (sc.box.periodic_sides()) dr[k] -= L * std::round(dr[k] / L);
            if (sc.box.periodic_vertical())
                dr.z() -= sc.box.height * std::round(dr.z() / sc.box.height);
            worst = std::max(worst, ri + 0.5 * s.diameter[j] - norm(dr));
        }
        if (!sc.box.periodic_sides())
            for (int k = 0; k < Dim - 1; ++k)
                worst = std::max({worst, ri - s.position[i][k], s.position[i][k] + ri - L});
        if (sc.box.has_plate())
            worst = std::max(worst, s.plate_position + ri - s.position[i].z());
    }
    return worst;
}

TEST(EdEngine, FreeFallIsExactToRounding) {
    // One bead far from everything: its state at any t is the parabola r0 + v0 t - g t^2/2,
    // evaluated in the same expression, so it must agree to the last few ulps even though
    // the bead crosses many cells on the way.
    Scenario s = bed(1, 1000.0, 0.0, 0.0, 1.0, 1.0, 0.0);
    const Vec<2> r0{{0.3, 0.5}};
    const Vec<2> v0{{0.7, 1.5}};
    EdEngine<2> e(s, no_tc(), one_bead<2>(r0, v0));
    for (double t : {1e-3, 0.05, 0.1, 0.2, 0.3}) {
        e.advance_to(t);
        const auto snap = e.snapshot();
        const double x = r0[0] + v0[0] * t;
        const double z = 0.5 + 1.5 * t - 0.5 * kG * t * t;
        EXPECT_NEAR(snap.position[0][0], x, 4 * std::numeric_limits<double>::epsilon() * x);
        EXPECT_NEAR(snap.position[0].z(), z, 4 * std::numeric_limits<double>::epsilon() * 0.6);
        EXPECT_DOUBLE_EQ(snap.velocity[0].z(), 1.5 - kG * t);
        EXPECT_DOUBLE_EQ(snap.velocity[0][0], 0.7);
    }
    EXPECT_GT(e.stats().extra[3].second, 10.0); // events_cell: the bead did cross cells
    EXPECT_EQ(e.stats().collisions.total(), 0u);
}

// Two beads that collided meet again through the periodic image: elastic head-on bounces
// every (L - 2 d)/(2 v), here 4 ms. The last-partner rule (no second contact "now" after a
// collision) once skipped the image too, and the beads passed through each other.
TEST(EdEngine, LastPartnersMeetAgainThroughThePeriodicImage) {
    for (const bool vertical : {false, true}) {
        Scenario s;
        s.particles.count = 2;
        s.particles.diameter = 1e-3;
        s.box.width = 10e-3;
        s.box.height = 10e-3;
        s.box.sides = SideBoundary::periodic;
        s.box.bottom = BottomBoundary::periodic;
        s.box.top = TopBoundary::periodic;
        s.gravity = 0.0;
        s.contact = ContactSpec::linear(1.0, 1.0, 1e-6);
        ParticleState<2> st;
        const int k = vertical ? 1 : 0;
        Vec<2> a{{5e-3, 5e-3}}, b{{5e-3, 5e-3}}, va{}, vb{};
        a[k] = 2e-3;
        b[k] = 5e-3;
        va[k] = 1.0;
        vb[k] = -1.0;
        st.position = {a, b};
        st.velocity = {va, vb};
        st.diameter = {1e-3, 1e-3};
        st.mass = {s.mass_of(1e-3), s.mass_of(1e-3)};
        EdEngine<2> e(s, no_tc(), st);
        e.advance_to(20e-3); // collisions at 1, 5, 9, 13, 17 ms
        EXPECT_EQ(e.stats().collisions.pair, 5u) << (vertical ? "vertical" : "horizontal");
        EXPECT_LT(e.stats().max_overlap, 1e-12);
    }
}

// (Bounce heights, momentum and energy with eps = 1 are tested for both engines alike in
// tests/property/test_both_engines.cpp; this is the long ED-only version.)
TEST(EdEngine, ElasticBedConservesEnergyOver1e6Events) {
    // eps = eps_w = 1, resting plate, gravity: E = sum m v^2/2 + m g z is conserved by every
    // event exactly, so only rounding (~1e-16 per event, random signs) accumulates.
    Scenario s = bed(80, 10.0, 0.0, 0.0, 1.0, 1.0, 0.0);
    s.particles.initial = InitialPlacement::random;
    s.particles.random_height_factor = 3.0;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 0.3;
    const auto init = build_initial_state<2>(s);
    EdEngine<2> e(s, no_tc(), init);
    const double e0 = total_energy(e.snapshot(), kG);
    double t = 0.0;
    double worst = 0.0;
    while (e.events() < 1000000) {
        t += 0.01;
        e.advance_to(t);
        worst = std::max(worst, std::abs(total_energy(e.snapshot(), kG) - e0) / e0);
    }
    EXPECT_LT(worst, 1e-10);
    // With eps_w = 1 the resting speed never had to act.
    EXPECT_EQ(e.stats().extra[9].second, 0.0); // resting_speed_bounces
}

struct PlateRun {
    double max_gap = 0.0; ///< largest bead-plate gap seen [m]
    double events = 0.0;  ///< events processed
};

/// A single bead on the plate (f = 100 Hz, eps_w = 0.96, TC with t_c = 1e-5 s), starting at
/// rest relative to the plate at t = 0, sampled `per_cycle` times per cycle.
PlateRun bead_on_plate(double alpha, int cycles, int per_cycle) {
    const double f = 100.0;
    Scenario s = bed(1, 5.0, f, alpha, 0.92, 0.96, 1e-5);
    const double r = 0.5 * kD0;
    const auto init = one_bead<2>(Vec<2>{{2.5 * kD0, r}}, Vec<2>{{0.0, s.drive.velocity(0.0)}});
    EdEngine<2> e(s, EdOptions{}, init);
    PlateRun run;
    for (int k = 1; k <= cycles * per_cycle; ++k) {
        e.advance_to(static_cast<double>(k) / (per_cycle * f));
        const auto sn = e.snapshot();
        run.max_gap = std::max(run.max_gap, sn.position[0].z() - r - sn.plate_position);
    }
    run.events = static_cast<double>(e.events());
    return run;
}

/// Largest height [m] of the first free flight of a bead that leaves the plate where the
/// plate's deceleration first exceeds g (sin(omega t_d) = 1/alpha) with the plate's velocity:
/// gap(t) = z0(t_d) + v0(t_d)(t - t_d) - g (t - t_d)^2/2 - z0(t), scanned on a fine grid
/// until it returns to zero (independent of the engine).
double first_flight_apex(double alpha, double f) {
    const double w = 2 * kPi * f;
    const double A = alpha * kG / (w * w);
    const double td = std::asin(1.0 / alpha) / w;
    const double z = A * std::sin(w * td);
    const double v = A * w * std::cos(w * td);
    double best = 0.0;
    for (int k = 1; k < 2000000; ++k) {
        const double tau = k * 1e-8;
        const double gap = z + v * tau - 0.5 * kG * tau * tau - A * std::sin(w * (td + tau));
        if (gap < 0.0) break;
        best = std::max(best, gap);
    }
    return best;
}

TEST(EdEngine, BeadStaysOnPlateBelowAlphaOneAndLeavesAbove) {
    // alpha = 0.9: the plate never decelerates faster than g, so a bead at rest on it never
    // leaves; with the TC model and the resting speed v_rest = g t_c/2 it hops at most
    // ~ (3 v_rest)^2 / (2 g (1 - alpha)) ~ 1e-8 m (the factor 3 bounds the adiabatic change
    // of the hop speed, v ~ g_eff^(1/3), as g_eff = g + plate acceleration varies between
    // g(1 - alpha) and g(1 + alpha)). alpha = 1.2: the bead detaches each cycle and its
    // first flight reaches first_flight_apex.
    const PlateRun below = bead_on_plate(0.9, 20, 64);
    const double v_rest = 0.5 * kG * 1e-5;
    const double bound = std::pow(3.0 * v_rest, 2) / (2.0 * kG * 0.1);
    EXPECT_LT(below.max_gap, bound);
    const double apex = first_flight_apex(1.2, 100.0);
    ASSERT_GT(apex, 100.0 * bound); // the two cases are distinguishable
    const PlateRun above = bead_on_plate(1.2, 20, 64);
    EXPECT_GT(above.max_gap, 0.5 * apex);
    // No hang: a hop lasts about t_c = 1e-5 s or longer, so 20 cycles (0.2 s) need at most
    // ~2e4 hops; allow a factor 10.
    EXPECT_LT(below.events, 2e5);
    EXPECT_LT(above.events, 2e5);
}

TEST(EdEngine, OverlapsStayBelow1e9D0OnThePaperBed) {
    // N = 50, L = 13 d0, f = 100 Hz, alpha = 10, eps = 0.92, eps_w = 0.96, t_c = 1e-5 s,
    // lattice start (touching beads, touching plate moving up): issue 3 (e).
    const Scenario s = bed(50, 13.0, 100.0, 10.0, 0.92, 0.96, 1e-5);
    EdEngine<2> e(s, EdOptions{}, build_initial_state<2>(s));
    double worst = -1.0;
    for (int k = 1; k <= 50 * 32; ++k) {
        e.advance_to(k / (32 * 100.0));
        worst = std::max(worst, snapshot_overlap(e.snapshot(), s));
    }
    EXPECT_LT(worst, 1e-9 * kD0);
    EXPECT_LT(e.stats().max_overlap, 1e-9 * kD0);
    EXPECT_GT(e.stats().collisions.plate, 500u);
}

TEST(EdEngine, OverlapsStayBelow1e9D0InADenseGas) {
    // Area fraction 0.5 in 2D, elastic, periodic: many near-simultaneous collisions.
    Scenario s = periodic_gas(600, 30.0, 1.0, 1.0);
    s.particles.random_height_factor = 1.0;
    EdEngine<2> e(s, no_tc(), build_initial_state<2>(s));
    double worst = -1.0;
    for (int k = 1; k <= 20; ++k) {
        e.advance_to(k * 1e-4);
        worst = std::max(worst, snapshot_overlap(e.snapshot(), s));
    }
    EXPECT_LT(worst, 1e-9 * kD0);
    EXPECT_LT(e.stats().max_overlap, 1e-9 * kD0);
}

TEST(EdEngine, JammedRestingBedTripsTheSafetyNetInsteadOfHanging) {
    // Lattice start (rows of 13 beads touching wall to wall) on a plate at alpha = 0.5: the
    // bed never fluidizes and its collision rate grows without bound (inelastic collapse of
    // a static pile, which binary collisions cannot represent; docs/ed.md, "Limits"). The
    // engine must stop with a clear SimulationError, not hang.
    const Scenario s = bed(50, 13.0, 100.0, 0.5, 0.92, 0.96, 1e-5);
    EdOptions o;
    o.max_events_per_bead_per_cycle = 1e3;
    EdEngine<2> e(s, o, build_initial_state<2>(s));
    try {
        e.advance_to(0.05);
        FAIL() << "expected SimulationError";
    } catch (const SimulationError& err) {
        EXPECT_NE(std::string(err.what()).find("events per bead"), std::string::npos);
    }
}

TEST(EdEngine, SafetyNetStopsARunawayEventRate) {
    Scenario s = periodic_gas(400, 40.0, 1.0, 1.0);
    EdOptions o = no_tc();
    o.max_events_per_bead_per_cycle = 5.0; // per second: the plate does not move
    EdEngine<2> e(s, o, build_initial_state<2>(s));
    EXPECT_THROW(e.advance_to(1.0), SimulationError);
}

TEST(EdEngine, SamplingDoesNotPerturbTheTrajectory) {
    // Delayed update: advancing in many small steps gives bit-identical states to one step.
    const Scenario s = bed(50, 13.0, 100.0, 10.0, 0.92, 0.96, 1e-5);
    const auto init = build_initial_state<2>(s);
    EdEngine<2> a(s, EdOptions{}, init);
    EdEngine<2> b(s, EdOptions{}, init);
    a.advance_to(0.1);
    for (int k = 1; k <= 1000; ++k) b.advance_to(k * 1e-4);
    b.advance_to(0.1);
    const auto sa = a.snapshot();
    const auto sb = b.snapshot();
    for (std::size_t i = 0; i < sa.size(); ++i) {
        EXPECT_EQ(sa.position[i], sb.position[i]) << i;
        EXPECT_EQ(sa.velocity[i], sb.velocity[i]) << i;
    }
    EXPECT_EQ(a.events(), b.events());
}

TEST(EdEngine, RejectsBadInput) {
    Scenario s = bed(50, 13.0, 100.0, 10.0, 0.92, 0.96, 0.0);
    const auto init = build_initial_state<2>(s);
    EXPECT_THROW(EdEngine<2>(s, EdOptions{}, init), InputError); // TC needs t_c > 0
    auto overlapping = init;
    overlapping.position[1] = overlapping.position[0];
    EXPECT_THROW(EdEngine<2>(s, no_tc(), overlapping), InputError);
    auto below = init;
    below.position[0].z() = 0.0;
    EXPECT_THROW(EdEngine<2>(s, no_tc(), below), InputError);
}

TEST(EdEngine, StatsListTheDocumentedCountersInOrder) {
    const Scenario s = bed(50, 13.0, 100.0, 10.0, 0.92, 0.96, 1e-5);
    EdEngine<2> e(s, EdOptions{}, build_initial_state<2>(s));
    e.advance_to(0.05);
    const auto st = e.stats();
    const char* names[] = {"events_pair",       "events_wall",        "events_plate",
                           "events_cell",       "events_recheck",     "events_stale",
                           "events_total",      "tc_model_firings",   "tc_model_fraction",
                           "resting_speed_bounces", "grid_cells",     "grid_top",
                           "overflow_beads_max"};
    ASSERT_EQ(st.extra.size(), std::size(names));
    for (std::size_t k = 0; k < st.extra.size(); ++k) EXPECT_EQ(st.extra[k].first, names[k]);
    EXPECT_EQ(st.extra[0].second, static_cast<double>(st.collisions.pair));
    EXPECT_EQ(st.extra[1].second, static_cast<double>(st.collisions.wall));
    EXPECT_EQ(st.extra[2].second, static_cast<double>(st.collisions.plate));
    double sum = 0.0;
    for (int k = 0; k < 6; ++k) sum += st.extra[k].second;
    EXPECT_EQ(st.extra[6].second, sum);
    EXPECT_EQ(st.extra[6].second, static_cast<double>(e.events()));
}

} // namespace
} // namespace vibrobed

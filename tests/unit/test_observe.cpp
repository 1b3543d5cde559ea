// Observables: block averaging, density profile normalisation, the sampler's protocol.
#include "vibrobed/core/rng.hpp"
#include "vibrobed/observe/block_average.hpp"
#include "vibrobed/observe/density_profile.hpp"
#include "vibrobed/observe/sampler.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace vibrobed;

TEST(BlockAverage, IndependentSamplesGiveNaiveError) {
    // For iid normal samples of unit variance, SE = 1/sqrt(n); the maximum over blocking
    // levels stays within a few tens of percent of it.
    Rng rng(7, RngStream::initial_velocities);
    std::vector<double> x(4096);
    for (auto& v : x) v = rng.normal();
    const auto b = block_average(x);
    EXPECT_NEAR(b.mean, 0.0, 4.0 / 64.0);
    ASSERT_TRUE(b.error.has_value());
    EXPECT_GT(*b.error, 0.8 / 64.0);
    EXPECT_LT(*b.error, 1.6 / 64.0);
}

TEST(BlockAverage, CorrelatedSamplesGetLargerError) {
    // AR(1) with coefficient a: the error of the mean grows by sqrt((1+a)/(1-a)) = 3 for a=0.8.
    Rng rng(9, RngStream::initial_velocities);
    std::vector<double> x(1 << 14);
    double y = 0.0;
    const double a = 0.8;
    for (auto& v : x) v = y = a * y + std::sqrt(1 - a * a) * rng.normal();
    const auto b = block_average(x);
    const double naive = 1.0 / std::sqrt(static_cast<double>(x.size()));
    ASSERT_TRUE(b.error.has_value());
    EXPECT_GT(*b.error, 2.2 * naive);
    EXPECT_LT(*b.error, 4.0 * naive);
}

TEST(BlockAverage, TooFewSamplesGiveAnUnknownErrorNotZero) {
    // Seven samples: no blocking level has the 8 blocks a variance estimate needs, so the
    // error is unknown; eight give one level and a finite, positive error.
    std::vector<double> x = {1.0, 2.0, 0.5, 3.0, 1.5, 2.5, 0.0};
    const auto few = block_average(x);
    EXPECT_DOUBLE_EQ(few.mean, 10.5 / 7.0);
    EXPECT_FALSE(few.error.has_value());
    x.push_back(4.0);
    const auto enough = block_average(x);
    ASSERT_TRUE(enough.error.has_value());
    EXPECT_GT(*enough.error, 0.0);
    // A constant series has a known error of exactly zero.
    const auto flat = block_average(std::vector<double>(16, 2.0));
    ASSERT_TRUE(flat.error.has_value());
    EXPECT_EQ(*flat.error, 0.0);
}

TEST(DensityProfile, NormalisedAndGrowsWithoutLosingBeads) {
    DensityProfile p(10, 1.0, true);
    Snapshot<2> s;
    for (double h : {0.05, 0.15, 0.95, 3.5}) s.position.push_back(Vec<2>{{0.0, h}});
    p.add(s);
    EXPECT_DOUBLE_EQ(p.max_height(), 4.0);
    double integral = 0.0;
    for (std::size_t k = 0; k < p.bins(); ++k) integral += p.density(k) * p.bin_width();
    EXPECT_NEAR(integral, 1.0, 1e-12);
    EXPECT_DOUBLE_EQ(p.outside_fraction(), 0.0);
}

// The temperature of a bin is sum m (v - u)^2 / (n - 1) per axis, u the bin's mass-weighted
// mean velocity over all its observations: here by hand for beads of two masses in one bin,
// the coherent drift u removed, and the same after the range doubles (the moments of
// merged bins add).
TEST(DensityProfile, TemperaturePerAxisRemovesTheBinsMeanVelocity) {
    DensityProfile p(4, 1.0, true);
    Snapshot<3> s;
    // Bin 0 (h < 0.25): three observations; bin 1 one; bin 2 none.
    const double m[] = {1.0, 2.0, 1.0, 3.0};
    const Vec<3> v[] = {Vec<3>{{1.0, 5.0, -2.0}}, Vec<3>{{3.0, 5.0, 0.0}},
                        Vec<3>{{-1.0, 5.0, 4.0}}, Vec<3>{{7.0, 7.0, 7.0}}};
    const double h[] = {0.1, 0.2, 0.05, 0.3};
    for (int i = 0; i < 4; ++i) {
        s.position.push_back(Vec<3>{{0.0, 0.0, h[i]}});
        s.velocity.push_back(v[i]);
        s.mass.push_back(m[i]);
    }
    p.add(s);
    // Axis 0: u = (1 + 6 - 1)/4 = 1.5; sum m (v-u)^2 = 0.25 + 4.5 + 6.25 = 11, / (3 - 1).
    // Axis 1: every bead moves with 5: no temperature. Axis 2: u = (-2 + 0 + 4)/4 = 0.5;
    // 6.25 + 0.5 + 12.25 = 19, / 2.
    ASSERT_TRUE(p.temperature(0, 0).has_value());
    EXPECT_NEAR(*p.temperature(0, 0), 5.5, 1e-12);
    EXPECT_NEAR(*p.temperature(0, 1), 0.0, 1e-12);
    EXPECT_NEAR(*p.temperature(0, 2), 9.5, 1e-12);
    EXPECT_FALSE(p.temperature(1, 0).has_value()); // one observation
    EXPECT_FALSE(p.temperature(2, 0).has_value()); // none
    EXPECT_FALSE(p.temperature(0, 3).has_value()); // no such axis
    EXPECT_TRUE(p.consistent());
    // A bead at h = 1.5 doubles the range: bins 0 and 1 merge (four observations).
    Snapshot<3> t;
    t.position = {Vec<3>{{0.0, 0.0, 1.5}}};
    t.velocity = {Vec<3>{{0.0, 0.0, 0.0}}};
    t.mass = {1.0};
    p.add(t);
    ASSERT_DOUBLE_EQ(p.max_height(), 2.0);
    // Axis 0 over the four: u = (6 + 21)/7; sum m v^2 = 1 + 18 + 1 + 147 = 167.
    const double u = 27.0 / 7.0;
    EXPECT_NEAR(*p.temperature(0, 0), (167.0 - 7.0 * u * u) / 3.0, 1e-12);
    // A profile histogrammed elsewhere has no velocities.
    const auto q = DensityProfile::from_counts({3.0, 1.0}, 1.0, 4.0, 0.0);
    EXPECT_FALSE(q.has_velocities());
    EXPECT_FALSE(q.temperature(0, 0).has_value());
    EXPECT_TRUE(q.consistent());
}

namespace {
/// A fake engine with a prescribed h(t) = 1 + sin(2 pi t) for checking the protocol.
struct FakeEngine {
    static constexpr int dim = 2;
    double t = 0.0;
    void advance_to(double tt) { t = tt; }
    double time() const { return t; }
    Snapshot<2> snapshot() const {
        Snapshot<2> s;
        s.time = t;
        s.position = {Vec<2>{{0.0, 1.0 + std::sin(2 * std::numbers::pi * t)}}};
        s.velocity = {Vec<2>{}};
        s.diameter = {0.1};
        s.mass = {1.0};
        return s;
    }
    EngineStats stats() const { return {}; }
};
} // namespace

TEST(Sampler, PhaseZeroAndTimeAverage) {
    static_assert(Engine<FakeEngine>);
    FakeEngine e;
    SamplingPlan plan;
    plan.period = 1.0;
    plan.transient_cycles = 3;
    plan.measure_cycles = 10;
    plan.samples_per_cycle = 8;
    plan.gravity = 10.0;
    int frames = 0;
    plan.snapshot_interval = 5;
    const auto m = sample(e, plan, [&](const auto&, std::size_t) { ++frames; }, [](double) {});
    // At phase zero sin = 0 -> h = 1; over a cycle the sine averages to zero.
    EXPECT_NEAR(m.com_height_phase0.mean, 1.0, 1e-9);
    EXPECT_NEAR(m.com_height_mean.mean, 1.0, 1e-9);
    EXPECT_NEAR(m.potential_energy, 10.0, 1e-9);
    EXPECT_EQ(m.cycles.size(), 10u);
    EXPECT_EQ(m.samples, 80u);
    EXPECT_EQ(frames, 3); // cycles 0, 5, 10
    EXPECT_DOUBLE_EQ(e.time(), 13.0);
}

namespace {
/// An engine that collides at a steady 1000 pair collisions per second and is stopped (as
/// by a signal) at stop_at, within a cycle.
struct CollidingEngine : FakeEngine {
    CancelToken* cancel = nullptr;
    double stop_at = 0.0;
    void advance_to(double tt) {
        t = tt;
        if (t >= stop_at) cancel->request(15);
    }
    EngineStats stats() const {
        EngineStats s;
        s.collisions.pair = static_cast<std::uint64_t>(std::llround(1000.0 * t));
        return s;
    }
};
} // namespace

// A measurement stopped within a cycle counts the collisions of the cycles it completed,
// the interval its measured_time covers, so that their rate (t_ev, sigma) is not biased by
// the part of a cycle.
TEST(Sampler, AStoppedMeasurementCountsTheCollisionsOfItsCompletedCycles) {
    CancelToken token;
    CollidingEngine e;
    e.cancel = &token;
    e.stop_at = 5.5; // 2 transient cycles, then 3 measured and half of the fourth
    SamplingPlan plan;
    plan.period = 1.0;
    plan.transient_cycles = 2;
    plan.measure_cycles = 10;
    plan.samples_per_cycle = 8;
    SamplerState st;
    EXPECT_THROW(sample_from(e, plan, st, [](const auto&, std::size_t) {}, [](double) {},
                             [](const SamplerState&) {}, &token),
                 Cancelled);
    const Measurement m = measurement_of(st, plan);
    EXPECT_EQ(m.cycles.size(), 3u);
    EXPECT_DOUBLE_EQ(m.measured_time, 3.0);
    EXPECT_EQ(m.collisions.pair, 3000u);
    // A complete run counts all of its cycles.
    CollidingEngine whole;
    whole.cancel = &token;
    whole.stop_at = 1e9;
    token.clear();
    const Measurement full = sample(whole, plan, [](const auto&, std::size_t) {}, [](double) {});
    EXPECT_EQ(full.collisions.pair, 10000u);
    EXPECT_DOUBLE_EQ(full.measured_time, 10.0);
}

// Throughput of the event-driven engine (docs/ed.md, "Benchmarks"). Run the Release build:
//   cmake --build build --target bench_ed && ./build/bench/bench_ed
// Counters: events/s (all queue events: collisions, cell crossings, stale), collisions/s.
#include "vibrobed/ed/ed_engine.hpp"
#include "vibrobed/ed/event_queue.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace {

using namespace vibrobed;

constexpr double kD0 = 1e-3;

/// The paper's ED bed (Fig. 2b): d0 = 1 mm, f = 100 Hz, alpha = 10, eps = 0.92,
/// eps_w = 0.96, side walls, open top, lattice start, TC model with t_c = 1e-5 s. `rows`
/// of the lattice are filled: N = 50 in L = 13 d0 is four rows (13 + 12 + 13 + 12).
Scenario paper_bed(std::size_t n, double width_d0) {
    Scenario s;
    s.particles.count = n;
    s.particles.diameter = kD0;
    s.box.width = width_d0 * kD0;
    const double f = 100.0, w = 2.0 * std::numbers::pi * f;
    s.drive = {10.0 * 9.81 / (w * w), f};
    s.contact = ContactSpec::linear(0.92, 0.96, 1e-5);
    s.gravity = 9.81;
    return s;
}

/// Walton's rule for rough beads (issue: rough collisions on the N = 50 bed): mu = 0.5 and
/// beta0 = 0.4 for pairs, walls and plate (q = 0.4, solid spheres).
constexpr double kWaltonFriction = 0.5, kWaltonBeta0 = 0.4;

void run_bed(benchmark::State& state, std::size_t n, double width_d0, bool lattice,
             bool rough = false) {
    Scenario s = paper_bed(n, width_d0);
    EdOptions o;
    if (rough) {
        s.contact.friction = kWaltonFriction;
        o.tangential_restitution = kWaltonBeta0;
    }
    if (!lattice) {
        s.particles.initial = InitialPlacement::random;
        s.particles.random_height_factor = 2.0;
    }
    const auto init = build_initial_state<2>(s);
    EdEngine<2> e(s, o, init);
    const double period = 0.01;
    e.advance_to(50 * period); // transient: the bed fluidizes
    const auto ev0 = e.events();
    const auto c0 = e.stats().collisions.total();
    double t = e.time();
    for (auto _ : state) {
        // One cycle, sampled 16 times as the Sampler does.
        for (int j = 1; j <= 16; ++j) e.advance_to(t + j * period / 16.0);
        t += period;
        benchmark::DoNotOptimize(e.snapshot());
    }
    const auto ev = static_cast<double>(e.events() - ev0);
    const auto coll = static_cast<double>(e.stats().collisions.total() - c0);
    state.counters["events/s"] = benchmark::Counter(ev, benchmark::Counter::kIsRate);
    state.counters["collisions/s"] = benchmark::Counter(coll, benchmark::Counter::kIsRate);
    state.counters["events/cycle"] =
        benchmark::Counter(ev / static_cast<double>(state.iterations()));
}

// Paper bed: N = 50, L = 13 d0.
void BM_EdPaperBedN50(benchmark::State& state) { run_bed(state, 50, 13.0, true); }
BENCHMARK(BM_EdPaperBedN50)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The same bed with rough beads (Walton's rule, mu = 0.5, beta0 = 0.4).
void BM_EdPaperBedN50Walton(benchmark::State& state) { run_bed(state, 50, 13.0, true, true); }
BENCHMARK(BM_EdPaperBedN50Walton)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Wide bed with the same four layers: L = 250.5 d0 holds lattice rows of 250 and 249
// beads, so N = 1000 is four layers (plus two beads). Random start (beads placed in a
// region twice the dense height): the lattice start of such long rows is a chain of 250
// touching beads whose t = 0 collision cascade ED resolves only very slowly (docs/ed.md,
// "Limits").
void BM_EdWideBedN1000(benchmark::State& state) { run_bed(state, 1000, 250.5, false); }
BENCHMARK(BM_EdWideBedN1000)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// Elastic hard-disk gas, gravity 0, periodic square, area fraction phi = 0.5.
void run_gas(benchmark::State& state, std::size_t n) {
    const double phi = 0.5;
    const double side = std::sqrt(static_cast<double>(n) * std::numbers::pi * kD0 * kD0 /
                                  (4.0 * phi));
    Scenario s;
    s.particles.count = n;
    s.particles.diameter = kD0;
    s.particles.initial = InitialPlacement::random;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 1.0;
    s.box.width = side;
    s.box.height = side;
    s.box.sides = SideBoundary::periodic;
    s.box.bottom = BottomBoundary::periodic;
    s.box.top = TopBoundary::periodic;
    s.contact = ContactSpec::linear(1.0, 1.0, 0.0);
    s.gravity = 0.0;
    EdOptions o;
    o.tc_model = false;
    const auto init = build_initial_state<2>(s);
    EdEngine<2> e(s, o, init);
    // Warm up: a few collisions per disk relax the random packing (5 per disk; 2 for the
    // largest systems). Steps of dt = 1e-5 s are about 0.1 collisions per disk.
    const double dt = 1e-5;
    const std::uint64_t warm = n > 100000 ? 2 * n : 5 * n;
    double t = 0.0;
    while (e.stats().collisions.pair < warm) e.advance_to(t += dt);
    const auto ev0 = e.events();
    const auto c0 = e.stats().collisions.pair;
    for (auto _ : state) e.advance_to(t += dt);
    const auto ev = static_cast<double>(e.events() - ev0);
    state.counters["events/s"] = benchmark::Counter(ev, benchmark::Counter::kIsRate);
    state.counters["collisions/s"] = benchmark::Counter(
        static_cast<double>(e.stats().collisions.pair - c0), benchmark::Counter::kIsRate);
    // CPU time per event: its growth with N is the cost of the queue (log N) and of
    // memory (the working set leaving the caches).
    state.counters["s/event"] = benchmark::Counter(
        ev, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// N = 10^4 (the comparison with l09rin/EDMD, bench/ed_vs_edmd.py).
void BM_EdDiskGasN10000(benchmark::State& state) { run_gas(state, 10000); }
BENCHMARK(BM_EdDiskGasN10000)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// Cost per event against N: 10^3 ... 10^6 disks (run alone: --benchmark_filter=LargeN).
void BM_EdDiskGasLargeN(benchmark::State& state) {
    run_gas(state, static_cast<std::size_t>(state.range(0)));
}
BENCHMARK(BM_EdDiskGasLargeN)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

// Event queue alone: pop the minimum and reschedule it a random time later (the engine's
// access pattern), N = 1e4.
void BM_EdEventQueuePopReschedule(benchmark::State& state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    ed::EventQueue q(n);
    std::uint64_t x = 88172645463325252ULL;
    auto rnd = [&] {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        return static_cast<double>(x >> 11) * 0x1.0p-53;
    };
    for (std::size_t i = 0; i < n; ++i) q.update(i, rnd());
    for (auto _ : state) {
        const std::size_t i = q.top();
        q.update(i, q.time(i) + rnd());
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EdEventQueuePopReschedule)->Arg(50)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000);

} // namespace

BENCHMARK_MAIN();

// MD cost per particle-step (single thread) on the paper's bed: N = 50, L = 13 d0,
// f = 40 Hz, alpha = 10, t_MD = 1e-6 s (section III), and a wide bed of the same four
// layers, N = 5000, L = 1250.5 d0. Reported as per_particle_step [s].
// Run: build/bench/bench_md  (see docs/performance.md).
#include "vibrobed/md/md_engine.hpp"

#include <benchmark/benchmark.h>
#include <numbers>

namespace {

using namespace vibrobed;

Scenario bed(std::size_t n, double width_over_d) {
    Scenario s;
    s.particles.count = n;
    s.particles.diameter = 1e-3;
    s.box.width = width_over_d * 1e-3;
    const double f = 40.0, w = 2.0 * std::numbers::pi * f;
    s.drive = {10.0 * 9.81 / (w * w), f};
    s.contact = ContactSpec::linear(0.92, 0.96, 7e-5);
    return s;
}

/// The contact law of a benchmark: the paper's, with friction (mu = 0.5 for beads, walls and
/// plate, k_t = 2/7 K), or Hertz with the same contact time at 1 m/s and friction (nu = 0.3).
enum class Law { paper, friction, hertz_friction };

void run_bed(benchmark::State& state, std::size_t n, double width, Integrator integ,
             Law law = Law::paper) {
    Scenario s = bed(n, width);
    if (law != Law::paper) s.contact.friction = 0.5;
    if (law == Law::hertz_friction) {
        s.contact.model = NormalLaw::hertz;
        s.contact.poisson_ratio = 0.3;
    }
    MdOptions o;
    o.timestep = 1e-6;
    o.integrator = integ;
    MdEngine<2> e(s, o, build_initial_state<2>(s));
    // Fluidise first: 20 plate cycles (0.5 s).
    e.advance_to(0.5);
    std::uint64_t steps = 0;
    for (auto _ : state) {
        for (int k = 0; k < 1000; ++k) e.step();
        steps += 1000;
    }
    // Seconds per particle-step (printed with an SI prefix: "7.7n" = 7.7 ns).
    state.counters["per_particle_step"] = benchmark::Counter(
        static_cast<double>(steps * n), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_bed_N50_gear5(benchmark::State& s) { run_bed(s, 50, 13.0, Integrator::gear5); }
void BM_bed_N50_verlet(benchmark::State& s) { run_bed(s, 50, 13.0, Integrator::verlet); }
void BM_bed_N5000_gear5(benchmark::State& s) { run_bed(s, 5000, 1250.5, Integrator::gear5); }
// Friction (the Cundall-Strack spring, spins integrated): the step's cost against the
// frictionless one above (issue target: at most 2x).
void BM_bed_N50_gear5_friction(benchmark::State& s) {
    run_bed(s, 50, 13.0, Integrator::gear5, Law::friction);
}
void BM_bed_N5000_gear5_friction(benchmark::State& s) {
    run_bed(s, 5000, 1250.5, Integrator::gear5, Law::friction);
}
void BM_bed_N50_gear5_hertz_friction(benchmark::State& s) {
    run_bed(s, 50, 13.0, Integrator::gear5, Law::hertz_friction);
}

} // namespace

BENCHMARK(BM_bed_N50_gear5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_bed_N50_verlet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_bed_N5000_gear5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_bed_N50_gear5_friction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_bed_N5000_gear5_friction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_bed_N50_gear5_hertz_friction)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();

// The cost of 3D beds against 2D ones, side by side in one run (docs/performance.md, "3D"):
// MD per particle-step and ED events per second on fluidised beds of N = 200 beads of
// d0 = 1 mm, f = 40 Hz, alpha = 10, eps = 0.92, eps_w = 0.96, t_c = 7e-5 s (MD t_MD = 1e-6 s;
// ED: the TC model with t_c), each after 20 plate cycles of fluidisation:
//   2D: a box L = 50.5 d0 with walls (n_b = 50, four layers, as the paper's N = 50 bed);
//   3D: a box 8 d0 x 8 d0 with walls (n_b = 64.4, 3.1 layers; bench/lammps/bed3d_n200.in);
//   3D: a cylinder of radius 4.5 d0 (n_b = 58.0, 3.4 layers).
// Memory: the heap an engine holds after 20 cycles (its state, per-bead parameters,
// neighbour list or event queue and cells, measured with glibc's mallinfo2, so independent
// of the engines' layout) per bead, reported as bytes_per_bead.
// Run: build/bench/bench_dim3
#include "vibrobed/ed/ed_engine.hpp"
#include "vibrobed/md/md_engine.hpp"

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <numbers>

namespace {

using namespace vibrobed;

enum class Container { box2d, box3d, cylinder3d };

Scenario bed(Container c) {
    Scenario s;
    s.particles.count = 200;
    s.particles.diameter = 1e-3;
    switch (c) {
    case Container::box2d:
        s.dim = 2;
        s.box.width = 50.5e-3;
        break;
    case Container::box3d:
        s.dim = 3;
        s.box.width = 8e-3;
        s.box.depth = 8e-3;
        break;
    case Container::cylinder3d:
        s.dim = 3;
        s.box.shape = BoxShape::cylinder;
        s.box.radius = 4.5e-3;
        break;
    }
    const double f = 40.0, w = 2.0 * std::numbers::pi * f;
    s.drive = {10.0 * 9.81 / (w * w), f};
    s.contact = ContactSpec::linear(0.92, 0.96, 7e-5);
    return s;
}

/// Bytes allocated on the heap and still in use (glibc), to measure an engine's footprint
/// without depending on its internal layout.
std::size_t heap_in_use() { return mallinfo2().uordblks; }

template <int Dim> void md_bed(benchmark::State& state, Container c, Integrator integ) {
    const Scenario s = bed(c);
    MdOptions o;
    o.timestep = 1e-6;
    o.integrator = integ;
    auto init = build_initial_state<Dim>(s);
    const std::size_t heap0 = heap_in_use();
    MdEngine<Dim> e(s, o, std::move(init));
    e.advance_to(0.5); // 20 cycles
    const std::size_t heap1 = heap_in_use();
    std::uint64_t steps = 0;
    for (auto _ : state) {
        for (int k = 0; k < 1000; ++k) e.step();
        steps += 1000;
    }
    const double n = static_cast<double>(s.particles.count);
    state.counters["per_particle_step"] =
        benchmark::Counter(static_cast<double>(steps) * n,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["bytes_per_bead"] = (static_cast<double>(heap1) - static_cast<double>(heap0)) / n;
    // Neighbour-list builds per 1000 steps and listed pairs per bead, over the whole run.
    const auto st = e.stats();
    state.counters["builds_per_kstep"] = st.extra[1].second / st.extra[0].second * 1000;
    state.counters["pairs_per_bead"] = st.extra[2].second / n;
}

template <int Dim> void ed_bed(benchmark::State& state, Container c) {
    const Scenario s = bed(c);
    auto init = build_initial_state<Dim>(s, {.play = ed_lattice_play});
    const std::size_t heap0 = heap_in_use();
    EdEngine<Dim> e(s, EdOptions{}, std::move(init));
    e.advance_to(0.5); // 20 cycles
    const std::size_t heap1 = heap_in_use();
    const std::uint64_t events0 = e.events();
    double t = 0.5;
    for (auto _ : state) {
        t += 0.025; // one cycle per iteration
        e.advance_to(t);
    }
    state.counters["events_per_second"] =
        benchmark::Counter(static_cast<double>(e.events() - events0), benchmark::Counter::kIsRate);
    state.counters["bytes_per_bead"] = (static_cast<double>(heap1) - static_cast<double>(heap0)) /
                                       static_cast<double>(s.particles.count);
}

void BM_md_2d_box_N200_gear5(benchmark::State& s) {
    md_bed<2>(s, Container::box2d, Integrator::gear5);
}
void BM_md_3d_box_N200_gear5(benchmark::State& s) {
    md_bed<3>(s, Container::box3d, Integrator::gear5);
}
void BM_md_3d_cylinder_N200_gear5(benchmark::State& s) {
    md_bed<3>(s, Container::cylinder3d, Integrator::gear5);
}
void BM_md_2d_box_N200_verlet(benchmark::State& s) {
    md_bed<2>(s, Container::box2d, Integrator::verlet);
}
void BM_md_3d_box_N200_verlet(benchmark::State& s) {
    md_bed<3>(s, Container::box3d, Integrator::verlet);
}
void BM_ed_2d_box_N200(benchmark::State& s) { ed_bed<2>(s, Container::box2d); }
void BM_ed_3d_box_N200(benchmark::State& s) { ed_bed<3>(s, Container::box3d); }
void BM_ed_3d_cylinder_N200(benchmark::State& s) { ed_bed<3>(s, Container::cylinder3d); }

} // namespace

BENCHMARK(BM_md_2d_box_N200_gear5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_md_3d_box_N200_gear5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_md_3d_cylinder_N200_gear5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_md_2d_box_N200_verlet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_md_3d_box_N200_verlet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ed_2d_box_N200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ed_3d_box_N200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ed_3d_cylinder_N200)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();

// MD cost per particle-step on a wide resting bed (the first plate cycle of a bed four
// layers deep: f = 40 Hz, alpha = 10, t_c = 7e-5 s, t_MD = 1e-6 s, d0 = 1 mm), for strong
// scaling (threads) and the growth of the cost with N (memory locality; beads kept in cell
// order). Prints one line: dim, N, threads, seconds per particle-step (wall, and CPU time of
// all threads), steps, and the peak resident memory per bead [bytes] (whole process, an
// upper bound).
// Run: build/bench/bench_md_scale --dim 2 --n 100000 --threads 2 [--steps 500] [--reorder 0]
// (--reorder 0: beads never reordered, for comparison; --shuffle 1: the lattice's beads in
// a random input order)
// (bench/md_scaling.sh runs the comparisons of docs/performance.md, alternated).
// Every N is timed over the same window of the bed's history (by default steps 51-550, i.e.
// 0.05-0.55 ms: the bed pressed on the plate until it lifts off, where the plate's
// acceleration 10 g sin(wt) passes g, at 0.4 ms), so that costs at different N compare the
// same physical state. The cost per step depends on it (compressed contacts, beads on the
// plate): later in the flight (--steps 2000) it is about half as large at N = 1e4.
#include "vibrobed/md/md_engine.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <sys/resource.h>

namespace {

using namespace vibrobed;

Scenario wide_bed(int dim, std::size_t n, bool shuffled) {
    Scenario s;
    s.dim = dim;
    s.particles.count = n;
    s.particles.diameter = 1e-3;
    const double layers = 4.0;
    if (dim == 2) {
        s.box.width = static_cast<double>(n) / layers * 1e-3 + 0.5e-3;
    } else {
        // A square floor holding n / 4 beads per layer (close-packed layers: 2/sqrt(3) d^2
        // of floor per bead).
        s.box.width = std::sqrt(static_cast<double>(n) / layers * 2.0 / std::sqrt(3.0)) * 1e-3;
    }
    const double f = 40.0, w = 2.0 * std::numbers::pi * f;
    s.drive = {10.0 * 9.81 / (w * w), f};
    s.contact = ContactSpec::linear(0.92, 0.96, 7e-5);
    return s;
}

/// Process CPU time (user + system, all threads) [s].
double cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peak_rss_bytes() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss) * 1024.0;
}

template <int Dim>
int run(std::size_t n, std::size_t threads, std::size_t steps, bool reorder, bool shuffled) {
    const Scenario s = wide_bed(Dim, n, shuffled);
    MdOptions o;
    o.timestep = 1e-6;
    o.threads = threads;
    if (!reorder) o.reorder_interval = 0;
    ParticleState<Dim> init = build_initial_state<Dim>(s);
    if (shuffled) {
        // The beads of the lattice in a random input order (a mixed bed: input order says
        // nothing about where a bead is).
        std::mt19937_64 rng(1);
        for (std::size_t i = init.size(); i > 1; --i) {
            const std::size_t j = rng() % i;
            std::swap(init.position[i - 1], init.position[j]);
        }
    }
    MdEngine<Dim> e(s, o, init);
    for (int k = 0; k < 50; ++k) e.step(); // first build and reorder done, caches warm
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < steps; ++k) e.step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_seconds() - c0;
    const double ps = static_cast<double>(steps * e.size());
    std::printf("dim %d N %zu threads %zu per_particle_step %.4g s cpu_per_particle_step %.4g s "
                "steps %zu builds %llu bytes_per_bead %.0f\n",
                Dim, e.size(), e.threads(), wall / ps, cpu / ps, steps,
                static_cast<unsigned long long>(e.neighbour_list_builds()),
                peak_rss_bytes() / static_cast<double>(e.size()));
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    int dim = 2;
    std::size_t n = 10000, threads = 1, steps = 0;
    bool reorder = true, shuffled = false;
    for (int k = 1; k + 1 < argc; k += 2) {
        const std::string key = argv[k];
        const auto v = std::strtoull(argv[k + 1], nullptr, 10);
        if (key == "--dim") dim = static_cast<int>(v);
        else if (key == "--n") n = v;
        else if (key == "--threads") threads = v;
        else if (key == "--steps") steps = v;
        else if (key == "--reorder") reorder = v != 0;
        else if (key == "--shuffle") shuffled = v != 0;
        else {
            std::fprintf(stderr, "usage: bench_md_scale --dim 2|3 --n N --threads T [--steps S] [--reorder 0|1] [--shuffle 0|1]\n");
            return 2;
        }
    }
    // The same window at every N (see the head of this file).
    if (steps == 0) steps = 500;
    if (dim == 2) return run<2>(n, threads, steps, reorder, shuffled);
    if (dim == 3) return run<3>(n, threads, steps, reorder, shuffled);
    std::fprintf(stderr, "--dim must be 2 or 3\n");
    return 2;
}

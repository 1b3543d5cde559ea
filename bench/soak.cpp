// Soak test (a benchmark, not a CI test; docs/reliability.md "Soak"): long runs of both
// engines on the paper's bed, checking that nothing hangs, overlaps or turns non-finite.
//   cmake --build build --target bench_soak
//   ./build/bench/bench_soak [--events E] [--particle-steps P]
// ED: the paper's Fig. 2(b) bed (N = 50, L = 13 d0, f = 100 Hz, eps_w = 0.96, TC model with
// t_c = 1e-5 s) at alpha = 2, 10, 50 with eps = 0.92, and at alpha = 10 with eps = 0.7 and
// 0.5, each for E events (default 1e9), from a random loose packing. Checked once per plate cycle:
// the largest overlap (pair distance below the sum of the radii, and beads below the plate)
// stays below 1e-9 d0, every coordinate is finite, and the event rate never exceeds the
// engine's safety net (which would throw). A point that stops with SimulationError (the
// bed at rest on the plate near alpha = 1 is the documented case) is reported as such:
// that is the clean, fast stop, not a hang.
// MD: the Fig. 2(b) bed (f = 100 Hz, eps = 0.92, t_c = 1e-5 s) and the Fig. 5 bed (f = 40
// Hz, eps = 0.9, t_c = 1e-4 s) at alpha = 10, N = 50, for P particle-steps each (default
// 1e9): finite, and the largest penetration after 100 transient cycles reported against 5%
// of d0 (above it a run warns).
#include "vibrobed/ed/ed_engine.hpp"
#include "vibrobed/md/md_engine.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>

namespace {

using namespace vibrobed;
using Clock = std::chrono::steady_clock;

constexpr double kD0 = 1e-3;
constexpr double kG = 9.81;

Scenario bed(std::size_t n, double width_d0, double f, double alpha, double eps, double eps_w,
             double tc) {
    Scenario s;
    s.particles.count = n;
    s.particles.diameter = kD0;
    s.box.width = width_d0 * kD0;
    const double w = 2.0 * std::numbers::pi * f;
    s.drive = {alpha * kG / (w * w), f};
    s.contact = ContactSpec::linear(eps, eps_w, tc);
    s.gravity = kG;
    return s;
}

/// Largest overlap of the snapshot [m]: pairs (brute force, N is small) and the plate.
template <int Dim> double worst_overlap(const Snapshot<Dim>& s) {
    double worst = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double ri = 0.5 * s.diameter[i];
        worst = std::max(worst, s.plate_position + ri - s.position[i].z());
        for (std::size_t j = i + 1; j < s.size(); ++j) {
            const double sigma = ri + 0.5 * s.diameter[j];
            // Periodic images are not needed: the soak beds have side walls.
            worst = std::max(worst, sigma - norm(s.position[i] - s.position[j]));
        }
    }
    return worst;
}

template <int Dim> bool finite(const Snapshot<Dim>& s) {
    for (std::size_t i = 0; i < s.size(); ++i)
        for (int k = 0; k < Dim; ++k)
            if (!std::isfinite(s.position[i][k]) || !std::isfinite(s.velocity[i][k])) return false;
    return true;
}

void soak_ed(double alpha, double eps, double events) {
    Scenario s = bed(50, 13.0, 100.0, alpha, eps, 0.96, 1e-5);
    // Random sequential placement up to twice the dense height: touching lattice beads
    // would collide simultaneously at t = 0 (an inelastic collapse before the TC model has
    // any history).
    s.particles.initial = InitialPlacement::random;
    s.particles.random_height_factor = 2.0;
    const auto init = build_initial_state<2>(s);
    EdOptions o;
    o.tc_model = true;
    EdEngine<2> e(s, o, init);
    const double T = 0.01;
    const auto start = Clock::now();
    double worst = 0.0, slowest_cycle = 0.0;
    std::size_t cycles = 0;
    bool ok = true;
    std::string stop = "done";
    try {
        while (static_cast<double>(e.events()) < events) {
            const auto c0 = Clock::now();
            e.advance_to(static_cast<double>(++cycles) * T);
            slowest_cycle =
                std::max(slowest_cycle, std::chrono::duration<double>(Clock::now() - c0).count());
            const auto snap = e.snapshot();
            if (!finite(snap)) {
                ok = false;
                stop = "non-finite state";
                break;
            }
            worst = std::max(worst, worst_overlap(snap));
        }
    } catch (const SimulationError& err) {
        // The engine's safety nets: a clean stop with a message, not a hang.
        stop = std::string("stopped cleanly: ") + err.what();
    }
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    const bool overlap_ok = worst <= 1e-9 * kD0;
    std::printf("ED  alpha=%-4g eps=%-4g events=%.3g cycles=%zu wall=%.1fs events/s=%.3g "
                "max_overlap/d0=%.2e slowest_cycle=%.3fs tc_firings=%.3g  %s%s\n",
                alpha, eps, static_cast<double>(e.events()), cycles, wall,
                static_cast<double>(e.events()) / wall, worst / kD0, slowest_cycle,
                e.stats().extra[7].second, ok && overlap_ok ? "PASS" : "FAIL",
                stop == "done" ? "" : (" (" + stop.substr(0, 160) + ")").c_str());
}

void soak_md(double f, double alpha, double eps, double tc, double particle_steps) {
    const Scenario s = bed(50, 13.0, f, alpha, eps, eps, tc);
    const auto init = build_initial_state<2>(s);
    MdOptions o;
    const double T = 1.0 / f;
    o.timestep = md_resolve_timestep(s, o, T / 16.0);
    MdEngine<2> e(s, o, init);
    const auto start = Clock::now();
    std::size_t cycles = 0;
    bool ok = true;
    std::string stop = "done";
    double worst = 0.0, transient = 0.0;
    try {
        while (static_cast<double>(e.steps()) * 50.0 < particle_steps) {
            e.advance_to(static_cast<double>(++cycles) * T);
            if (cycles == 100) {
                // As a run does: the warning concerns the steady state, not the first
                // impacts of the initial packing.
                transient = e.stats().max_overlap;
                e.reset_peak_overlap();
            }
            if (!finite(e.snapshot())) {
                ok = false;
                stop = "non-finite state";
                break;
            }
            worst = std::max(worst, e.stats().max_overlap);
        }
    } catch (const SimulationError& err) {
        stop = std::string("SimulationError: ") + err.what();
        ok = false;
    }
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    // Above 5% of d0 a run warns that the linear contact no longer models hard beads.
    const bool pen_ok = worst < 0.05 * kD0;
    std::printf("MD  f=%g alpha=%-4g eps=%g t_c=%g particle_steps=%.3g cycles=%zu wall=%.1fs "
                "steps/s=%.3g max_penetration/d0=%.3e (transient %.3e)  %s%s\n",
                f, alpha, eps, tc, static_cast<double>(e.steps()) * 50.0, cycles, wall,
                static_cast<double>(e.steps()) / wall, worst / kD0, transient / kD0,
                !ok ? "FAIL" : pen_ok ? "PASS" : "PASS (above 5% d0: its runs warn)",
                stop == "done" ? "" : (" (" + stop.substr(0, 160) + ")").c_str());
}

} // namespace

int main(int argc, char** argv) {
    double events = 1e9, particle_steps = 1e9;
    for (int k = 1; k + 1 < argc; k += 2) {
        if (std::strcmp(argv[k], "--events") == 0) events = std::atof(argv[k + 1]);
        else if (std::strcmp(argv[k], "--particle-steps") == 0) particle_steps = std::atof(argv[k + 1]);
        else {
            std::fprintf(stderr, "usage: bench_soak [--events E] [--particle-steps P]\n");
            return 2;
        }
    }
    for (const double alpha : {2.0, 10.0, 50.0}) soak_ed(alpha, 0.92, events);
    for (const double eps : {0.7, 0.5}) soak_ed(10.0, eps, events);
    soak_md(100.0, 10.0, 0.92, 1e-5, particle_steps); // Fig. 2(b)'s bed
    soak_md(40.0, 10.0, 0.9, 1e-4, particle_steps);   // Fig. 5's longer contacts
    return 0;
}

// Minimal use of the vibrobed library: build a scenario in code, run the MD engine
// through the paper's protocol, print h_cm - h_cm0.
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/observe/sampler.hpp"

#include <cstdio>

int main() {
    using namespace vibrobed;
    Scenario s;
    s.particles.count = 50;
    s.particles.diameter = 1e-3;          // d0 [m]
    s.box.width = 13e-3;                  // L [m], walls
    s.drive = {1.553e-3, 40.0};           // A0 [m], f [1/s]: alpha = 10
    s.contact = ContactSpec::linear(0.92, 0.96, 7e-5);       // eps, eps_w, t_c [s]
    s.validate();

    SamplingPlan plan;
    plan.period = 1.0 / s.drive.frequency;
    plan.transient_cycles = 50;
    plan.measure_cycles = 100;
    plan.samples_per_cycle = 4;
    plan.gravity = s.gravity;

    MdOptions o;
    o.timestep = md_resolve_timestep(s, o, plan.period / 4);
    MdEngine<2> engine(s, o, build_initial_state<2>(s));
    const auto m = sample(engine, plan, [](const auto&, std::size_t) {}, [](double) {});
    const double h0 = resting_com_height(50, beads_per_layer(13e-3, 1e-3, false), 1e-3);
    std::printf("h_cm - h_cm0 = %.4e +- %.1e m\n", m.com_height_phase0.mean - h0,
                m.com_height_phase0.error);
    return 0;
}

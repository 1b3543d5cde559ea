#include "vibrobed/runner/run.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/scenario/initial_state.hpp"
#ifdef VIBROBED_HAVE_ED
#include "vibrobed/ed/ed_engine.hpp"
#endif

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace vibrobed {
namespace {

double sample_interval(const RunConfig& c) {
    return c.period() / static_cast<double>(c.run.samples_per_cycle);
}

SamplingPlan plan_of(const RunConfig& c) {
    SamplingPlan p;
    p.period = c.period();
    p.transient_cycles = c.run.transient_cycles;
    p.measure_cycles = c.run.measure_cycles;
    p.samples_per_cycle = c.run.samples_per_cycle;
    p.gravity = c.scenario.gravity;
    p.profile_bins = c.output.profile_bins;
    // Start the histogram at 8 dense heights; it doubles as needed.
    p.profile_initial_height = 8.0 * c.scenario.particles.diameter *
                               std::max(1.0, static_cast<double>(c.scenario.particles.count) /
                                                 std::max(1.0, c.scenario.box.width /
                                                                   c.scenario.particles.diameter));
    p.profile_all_phases = c.output.profile_all_phases;
    p.snapshot_interval = c.output.snapshot_interval;
    return p;
}

double beads_per_layer_of(const Scenario& s) {
    return beads_per_layer(s.box.width, s.particles.diameter, s.box.periodic_sides());
}

template <class E>
void run_engine(E& engine, const RunConfig& c, const RunCallbacks& cb, RunResult& out) {
    auto on_frame = [&](const auto& snap, std::size_t cycle) {
        if constexpr (E::dim == 2)
            if (cb.frame) cb.frame(snap, cycle);
    };
    auto on_progress = [&](double f) {
        if (cb.progress) cb.progress(f);
    };
    out.measurement = sample(engine, plan_of(c), on_frame, on_progress);
    out.stats = engine.stats();
    out.final_state = engine.snapshot();
}

} // namespace

nlohmann::json derived_parameters(const RunConfig& c) {
    const Scenario& s = c.scenario;
    using nlohmann::json;
    json d;
    const double m0 = s.mass_of(s.particles.diameter);
    const double mred = 0.5 * m0;
    const double tc = s.contact.contact_time;
    d["bead_mass"] = m0;
    d["restitution"] = s.contact.restitution;
    d["wall_restitution"] = s.contact.wall_restitution;
    d["contact_time"] = tc;
    if (tc > 0.0) {
        const auto mdp = md_contact_parameters(s);
        d["stiffness_per_mass"] = mdp.pair.stiffness / mred;
        d["stiffness"] = mdp.pair.stiffness;
        d["damping"] = mdp.pair.damping_rate;
        d["wall_stiffness_per_mass"] = mdp.wall_stiffness_per_mass;
        d["wall_damping"] = mdp.wall_damping_rate;
        d["max_overlap_at_1mps"] = mdp.pair.max_overlap(1.0, mred);
        d["min_contact_time"] = md_min_contact_time(s);
    }
    d["period"] = c.period();
    d["angular_frequency"] = s.drive.angular_frequency();
    d["amplitude"] = s.drive.amplitude;
    d["frequency"] = s.drive.frequency;
    d["alpha"] = s.drive.dimensionless_accel(s.gravity);
    d["A0_omega"] = s.drive.max_speed();
    const double nb = beads_per_layer_of(s);
    const double n = static_cast<double>(s.particles.count);
    d["n_b"] = nb;
    d["h_cm0"] = resting_com_height(n, nb, s.particles.diameter);
    d["X"] = dissipation_parameter(n, nb, s.contact.restitution);
    d["sample_interval"] = sample_interval(c);
    if (c.engine == EngineKind::md && tc > 0.0) {
        const double dt = md_resolve_timestep(s, c.md, sample_interval(c));
        d["timestep"] = dt;
        d["timestep_over_contact_time"] = dt / md_min_contact_time(s);
        d["steps_per_cycle"] = std::llround(c.period() / dt);
        d["skin"] = c.md.skin > 0.0 ? c.md.skin : 0.5 * s.particles.diameter;
    }
    return d;
}

RunResult run_scenario(const RunConfig& c, const RunCallbacks& cb) {
    const auto start = std::chrono::steady_clock::now();
    c.scenario.validate();
    if (c.scenario.dim != 2)
        throw InputError("dimension", number_text(c.scenario.dim), "only 2 is available");
    check_engine_parameters(c);
    RunResult out;
    out.derived = derived_parameters(c);
    const auto init = initial_state<2>(c);
    validate_initial_state<2>(c, init);
    if (c.engine == EngineKind::md) {
        MdOptions o = c.md;
        o.timestep = md_resolve_timestep(c.scenario, c.md, sample_interval(c));
        if (o.timestep > md_min_contact_time(c.scenario) / 40.0)
            out.warnings.push_back(fmt::format(
                "time step {:.3g} s exceeds t_c/40 = {:.3g} s (the paper's bound)", o.timestep,
                md_min_contact_time(c.scenario) / 40.0));
        MdEngine<2> engine(c.scenario, o, init);
        run_engine(engine, c, cb, out);
    } else {
#ifdef VIBROBED_HAVE_ED
        EdEngine<2> engine(c.scenario, c.ed, init);
        run_engine(engine, c, cb, out);
#else
        throw InputError("engine", "\"ed\"", "this build has no event-driven engine");
#endif
    }
    out.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    // Observables (docs/FORMATS.md).
    const Scenario& s = c.scenario;
    const auto& m = out.measurement;
    const double n = static_cast<double>(init.size());
    const double d0 = s.particles.diameter;
    const double nb = beads_per_layer_of(s);
    const double h0 = resting_com_height(n, nb, d0);
    const double tc = s.contact.contact_time;
    using nlohmann::json;
    json o;
    o["h_cm_phase0"] = m.com_height_phase0.mean;
    o["h_cm_phase0_error"] = m.com_height_phase0.error;
    o["h_cm_mean"] = m.com_height_mean.mean;
    o["h_cm_mean_error"] = m.com_height_mean.error;
    o["h_cm0"] = h0;
    o["delta_h"] = m.com_height_phase0.mean - h0;
    o["delta_h_error"] = m.com_height_phase0.error;
    o["delta_h_mean"] = m.com_height_mean.mean - h0;
    o["n_b"] = nb;
    o["X"] = dissipation_parameter(n, nb, s.contact.restitution);
    o["A0_omega"] = s.drive.max_speed();
    o["alpha"] = s.drive.dimensionless_accel(s.gravity);
    const double bead_collisions = static_cast<double>(m.collisions.bead_collisions());
    const double t_ev = bead_collisions > 0.0 ? n * m.measured_time / bead_collisions
                                              : std::numeric_limits<double>::infinity();
    o["t_ev"] = std::isfinite(t_ev) ? json(t_ev) : json(nullptr);
    o["sigma"] = (std::isfinite(t_ev) && tc > 0.0) ? json(t_ev / tc) : json(nullptr);
    // The paper's estimate t_ev ~ l / v_bar with l = (h_cm - h_cm0) L / (N d0) (after Eq. 12).
    const double vbar = std::sqrt(m.mean_square_speed);
    const double l = (m.com_height_phase0.mean - h0) * s.box.width / (n * d0);
    o["sigma_paper_estimate"] =
        (tc > 0.0 && vbar > 0.0 && l > 0.0) ? json(l / vbar / tc) : json(nullptr);
    o["max_overlap"] = out.stats.max_overlap;
    o["max_overlap_over_d"] = out.stats.max_overlap / d0;
    o["kinetic_energy"] = m.kinetic_energy;
    o["potential_energy"] = m.potential_energy;
    o["elastic_energy"] = m.elastic_energy;
    o["mean_square_speed"] = m.mean_square_speed;
    o["collisions"] = {{"pair", m.collisions.pair},
                       {"wall", m.collisions.wall},
                       {"plate", m.collisions.plate},
                       {"total", m.collisions.total()}};
    o["measured_time"] = m.measured_time;
    o["samples"] = m.samples;
    out.observables = o;

    if (out.stats.max_overlap > 0.05 * d0)
        out.warnings.push_back(fmt::format(
            "largest penetration {:.3g} d0 exceeds 5% of d0: the linear contact no longer "
            "models hard beads (paper section IV); use a shorter contact_time",
            out.stats.max_overlap / d0));
    if (o["sigma"].is_number() && o["sigma"].get<double>() < 2.0)
        out.warnings.push_back(fmt::format(
            "sigma = t_ev/t_c = {:.3g} < 2: beads often touch several others at once, so "
            "epsilon no longer describes the dissipation (the paper keeps sigma > 2)",
            o["sigma"].get<double>()));
    for (const auto& w : out.stats.warnings) out.warnings.push_back(w);
    return out;
}

nlohmann::json summary_json(const RunConfig& c, const RunResult& r) {
    nlohmann::json j = r.observables;
    j["engine"] = engine_name(c.engine);
    j["version"] = version;
    j["scenario"] = resolved_json(c);
    if (const auto inputs = input_digests(c); !inputs.empty()) j["inputs"] = inputs;
    j["derived"] = r.derived;
    nlohmann::json diag = nlohmann::json::object();
    for (const auto& [k, v] : r.stats.extra) diag[k] = v;
    diag["collisions_total_run"] = {{"pair", r.stats.collisions.pair},
                                    {"wall", r.stats.collisions.wall},
                                    {"plate", r.stats.collisions.plate}};
    diag["transient_max_overlap"] = r.measurement.transient_max_overlap;
    diag["profile_outside_fraction"] = r.measurement.profile.outside_fraction();
    j["diagnostics"] = diag;
    j["warnings"] = r.warnings;
    j["wall_seconds"] = r.wall_seconds;
    if (diag.contains("events_total") && r.wall_seconds > 0.0)
        j["events_per_wall_second"] = diag["events_total"].get<double>() / r.wall_seconds;
    return j;
}

} // namespace vibrobed

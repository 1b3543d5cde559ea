#include "vibrobed/runner/run.hpp"

#include "vibrobed/core/dimension.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/checkpoint.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/observe/resting_height.hpp"
#include "vibrobed/scenario/initial_state.hpp"
#ifdef VIBROBED_HAVE_ED
#include "vibrobed/ed/ed_engine.hpp"
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <optional>
#include <stdexcept>
#include <utility>

namespace vibrobed {
namespace {

// The dimension: Scenario::dim becomes the template argument D exactly once per entry point
// (preflight, derived_parameters, run_scenario), through in_dimension below; everything
// after that is the same code for 1, 2 and 3 dimensions. What differs between dimensions
// is the container's floor (observe/resting_height.hpp: n_b, h_cm0 and the floor measure),
// never an `if` on the dimension here.

/// Calls f(std::integral_constant<int, D>{}) for D = config.scenario.dim.
template <class F> decltype(auto) in_dimension(const RunConfig& c, F&& f) {
    return with_dimension(c.scenario.dim, std::forward<F>(f));
}

/// The initial state of a run (runner/preflight.hpp: the state CSV read with the scenario,
/// or the packing, the ED lattice with its play).
template <int D> ParticleState<D> initial_state_of(const RunConfig& c) {
    return initial_state<D>(c);
}

/// The bound of md_speed_bound, which only the Hertz time step needs (the linear law's
/// contact time does not depend on speed).
template <int D>
double initial_speed_bound_of(const RunConfig& c, const ParticleState<D>& init) {
    if (c.scenario.contact.model != NormalLaw::hertz || !soft_sphere(c.engine)) return 0.0;
    return initial_speed_bound(init, c.scenario.gravity);
}

/// The same, building the initial state in the scenario's dimension (only for Hertz).
double initial_speed_bound_of(const RunConfig& c) {
    if (c.scenario.contact.model != NormalLaw::hertz || !soft_sphere(c.engine)) return 0.0;
    return in_dimension(c, [&](auto d) {
        return initial_speed_bound(initial_state_of<decltype(d)::value>(c), c.scenario.gravity);
    });
}

Floor floor_of_scenario(const Scenario& s) { return floor_of(s.box, s.dim); }

/// n_b (dimensionless) of the container's floor: Eq. 14's L/d0 - 1/2 in 2D, 1 for the
/// column, the areal measure of docs/physics.md in 3D.
double beads_per_layer_of(const Scenario& s) {
    return beads_per_layer(floor_of_scenario(s), s.particles.diameter);
}

/// h_cm0 [m] of n beads on the container's floor (Eq. 14 in 2D, N d0/2 in 1D).
double resting_height_of(const Scenario& s, double n) {
    return resting_com_height(floor_of_scenario(s), n, s.particles.diameter);
}

/// The floor's measure A [m^(D-1)] (observe/resting_height.hpp).
double floor_measure(const Scenario& s) { return floor_measure(floor_of_scenario(s)); }

/// d0^(D-1) [m^(D-1)], the cross-section that goes with floor_measure.
double cross_section_scale(const Scenario& s) {
    double a = 1.0;
    for (int k = 1; k < s.dim; ++k) a *= s.particles.diameter;
    return a;
}

/// t_c [s] of sigma = t_ev/t_c and of the summary: contact.contact_time, or for Hertz beads
/// given by E and nu (no contact time) their d0-d0 contact time at contact.reference_speed,
/// the time ED's TC model uses too.
double reference_contact_time(const Scenario& s) {
    if (s.contact.contact_time > 0.0 || s.contact.model != NormalLaw::hertz ||
        !s.contact.youngs_modulus)
        return s.contact.contact_time;
    const MdContactModel m = make_md_contact_model(s);
    return md_contact_time(m, m.reference_reduced_mass, m.reference_effective_radius,
                           s.contact.reference_speed);
}

/// alpha = A0 omega^2 / g as the scenario gave it when it gave drive.acceleration (the value
/// recomputed from the derived amplitude can differ in the last digit: 4.999999999999999
/// for 5), else recomputed. A scenario edited after parsing keeps the recomputed value.
double reported_alpha(const RunConfig& c) {
    const Scenario& s = c.scenario;
    const double derived = s.drive.dimensionless_accel(s.gravity);
    if (c.drive_acceleration &&
        std::abs(derived - *c.drive_acceleration) <= 1e-12 * std::max(1.0, *c.drive_acceleration))
        return *c.drive_acceleration;
    return derived;
}

} // namespace

Observables observables_of(const RunConfig& c, const Measurement& m, const EngineStats& stats,
                           std::size_t beads) {
    const Scenario& s = c.scenario;
    const double n = static_cast<double>(beads);
    const double d0 = s.particles.diameter;
    const double nb = beads_per_layer_of(s);
    const double h0 = resting_height_of(s, n);
    const double tc = reference_contact_time(s);
    Observables o;
    o.h_cm_phase0 = m.com_height_phase0.mean;
    o.h_cm_phase0_error = m.com_height_phase0.error;
    o.h_cm_mean = m.com_height_mean.mean;
    o.h_cm_mean_error = m.com_height_mean.error;
    o.h_cm0 = h0;
    o.delta_h = m.com_height_phase0.mean - h0;
    o.delta_h_error = m.com_height_phase0.error;
    o.delta_h_mean = m.com_height_mean.mean - h0;
    o.n_b = nb;
    o.X = dissipation_parameter(n, nb, s.contact.restitution);
    o.A0_omega = s.drive.max_speed();
    o.alpha = reported_alpha(c);
    const double bead_collisions = static_cast<double>(m.collisions.bead_collisions());
    if (bead_collisions > 0.0) {
        const double t_ev = n * m.measured_time / bead_collisions;
        if (std::isfinite(t_ev)) {
            o.t_ev = t_ev;
            if (tc > 0.0) o.sigma = t_ev / tc;
        }
    }
    // The paper's estimate t_ev ~ l / v_bar with l = (h_cm - h_cm0) L / (N d0) (after Eq. 12),
    // in D dimensions l = (h_cm - h_cm0) A / (N d0^(D-1)): the volume of the raised bed per
    // bead over the bead's cross-section d0^(D-1), A the floor measure (L in 2D, the floor
    // area in 3D, 1 in 1D, where l is the mean gap (h_cm - h_cm0)/N).
    const double vbar = std::sqrt(m.mean_square_speed);
    const double l =
        (m.com_height_phase0.mean - h0) * floor_measure(s) / (n * cross_section_scale(s));
    if (tc > 0.0 && vbar > 0.0 && l > 0.0) o.sigma_paper_estimate = l / vbar / tc;
    if (m.samples > 0) { // nothing measured yet (a run stopped early): no peak yet
        o.max_overlap = stats.max_overlap;
        o.max_overlap_over_d = stats.max_overlap / d0;
    }
    o.kinetic_energy = m.kinetic_energy;
    o.potential_energy = m.potential_energy;
    o.elastic_energy = m.elastic_energy;
    o.mean_square_speed = m.mean_square_speed;
    o.rotational_energy = m.rotation.rotational_energy;
    o.translational_temperature = m.rotation.translational_temperature;
    o.rotational_temperature = m.rotation.rotational_temperature;
    if (m.rotation.translational_temperature > 0.0)
        o.temperature_ratio =
            m.rotation.rotational_temperature / m.rotation.translational_temperature;
    o.mean_spin = m.rotation.mean_spin;
    o.spin_rms = std::sqrt(m.rotation.mean_square_spin);
    o.collisions = m.collisions;
    o.measured_time = m.measured_time;
    o.samples = m.samples;
    return o;
}

SamplingPlan sampling_plan(const RunConfig& c) {
    SamplingPlan p;
    p.period = c.period();
    p.transient_cycles = c.run.transient_cycles;
    p.measure_cycles = c.run.measure_cycles;
    p.samples_per_cycle = c.run.samples_per_cycle;
    p.gravity = c.scenario.gravity;
    p.profile_bins = c.output.profile_bins;
    // Start the histogram at 8 dense heights (N over the beads a layer could hold without
    // wall losses, in bead diameters); it doubles as needed.
    const Scenario& s = c.scenario;
    const double layer = layer_capacity(floor_of_scenario(s), s.particles.diameter);
    p.profile_initial_height =
        8.0 * s.particles.diameter *
        std::max(1.0, static_cast<double>(s.particles.count) / std::max(1.0, layer));
    p.profile_all_phases = c.output.profile_all_phases;
    p.snapshot_interval = c.output.snapshot_interval;
    return p;
}

std::optional<std::string> md_timestep_warning(const RunConfig& c, double timestep,
                                               double speed_bound) {
    const double tcmin = md_min_contact_time(c.scenario, speed_bound);
    if (!(timestep > tcmin / 40.0)) return std::nullopt;
    return fmt::format("time step {:.3g} s exceeds t_c/40 = {:.3g} s (the paper's bound)",
                       timestep, tcmin / 40.0);
}

std::optional<std::string> one_dimensional_friction_warning(const RunConfig& c) {
    if (c.scenario.dim != 1) return std::nullopt;
    const ContactSpec& k = c.scenario.contact;
    std::vector<std::string> keys;
    if (k.friction > 0.0) keys.push_back(fmt::format("contact.friction = {:g}", k.friction));
    if (k.wall_friction && *k.wall_friction > 0.0)
        keys.push_back(fmt::format("contact.wall_friction = {:g}", *k.wall_friction));
    if (c.engine == EngineKind::ed) {
        if (c.ed.tangential_restitution > -1.0)
            keys.push_back(fmt::format("ed.tangential_restitution = {:g}", c.ed.tangential_restitution));
        if (c.ed.wall_tangential_restitution && *c.ed.wall_tangential_restitution > -1.0)
            keys.push_back(fmt::format("ed.wall_tangential_restitution = {:g}",
                                       *c.ed.wall_tangential_restitution));
    }
    if (keys.empty()) return std::nullopt;
    return fmt::format("{} {} no effect in 1D (the beads of a column neither slide sideways nor "
                       "spin): the column is frictionless",
                       fmt::join(keys, ", "), keys.size() == 1 ? "has" : "have");
}

std::optional<std::string> ed_hertz_warning(const RunConfig& c) {
    if (c.engine != EngineKind::ed || c.scenario.contact.model != NormalLaw::hertz)
        return std::nullopt;
    return std::string(
        "contact.model = \"hertz\" with engine = \"ed\": the event-driven beads are hard, so "
        "only the restitutions are used (Tsuji's Hertz contacts give the same epsilon at every "
        "impact speed, which the ED collision rule applies); the Hertz stiffness and moduli "
        "have no effect");
}

MdOptions resolved_md_options(const RunConfig& c) {
    MdOptions o = c.md;
    o.threads = c.run.threads.value_or(0);
    o.timestep = md_resolve_timestep(c.scenario, c.md, c.sample_interval(), initial_speed_bound_of(c));
    return o;
}

DerivedParameters derived_parameters(const RunConfig& c) {
    const Scenario& s = c.scenario;
    DerivedParameters d;
    const double m0 = s.mass_of(s.particles.diameter);
    const double mred = 0.5 * m0;
    const double tc = s.contact.contact_time;
    d.bead_mass = m0;
    d.restitution = s.contact.restitution;
    d.wall_restitution = s.contact.wall_restitution;
    d.contact_time = reference_contact_time(s);
    const bool hertz = s.contact.model == NormalLaw::hertz;
    const double v0 = initial_speed_bound_of(c);
    std::optional<double> tc_min;
    if (tc > 0.0 || (hertz && s.contact.youngs_modulus)) {
        const auto m = make_md_contact_model(s);
        const double r0 = m.reference_effective_radius;
        tc_min = md_min_contact_time(s, v0);
        if (!hertz) {
            d.spring = SpringParameters{.stiffness_per_mass = m.pair.stiffness / mred,
                                        .stiffness = m.pair.stiffness,
                                        .damping = m.pair.damping,
                                        .wall_stiffness_per_mass = m.wall_stiffness_per_mass,
                                        .wall_damping = m.wall_damping,
                                        .max_overlap_at_1mps = md_max_overlap(m, mred, r0, 1.0),
                                        .min_contact_time = *tc_min};
        } else {
            const double v = s.contact.reference_speed;
            d.hertz = HertzParameters{
                .stiffness = m.pair.stiffness * std::sqrt(r0),
                .effective_youngs_modulus = 0.75 * m.pair.stiffness,
                .damping = m.pair.damping,
                .wall_damping = m.wall_damping,
                .reference_speed = v,
                .contact_time_at_reference_speed = md_contact_time(m, mred, r0, v),
                .max_overlap_at_reference_speed = md_max_overlap(m, mred, r0, v),
                .speed_bound = md_speed_bound(s, v0),
                .min_contact_time = *tc_min};
        }
        if (m.frictional)
            d.friction = FrictionParameters{.friction = s.contact.friction,
                                            .wall_friction = s.contact.wall_friction_value(),
                                            .tangential_stiffness = m.pair.tangential_stiffness,
                                            .tangential_damping = m.tangential_damping,
                                            .inertia_factor = s.particles.inertia_factor};
    }
    d.period = c.period();
    d.angular_frequency = s.drive.angular_frequency();
    d.amplitude = s.drive.amplitude;
    d.frequency = s.drive.frequency;
    d.alpha = reported_alpha(c);
    d.A0_omega = s.drive.max_speed();
    const double nb = beads_per_layer_of(s);
    const double n = static_cast<double>(s.particles.count);
    d.n_b = nb;
    d.h_cm0 = resting_height_of(s, n);
    d.X = dissipation_parameter(n, nb, s.contact.restitution);
    d.sample_interval = c.sample_interval();
    if (soft_sphere(c.engine) && tc_min) {
        const double dt = md_resolve_timestep(s, c.md, c.sample_interval(), v0);
        d.md = MdStepping{.timestep = dt,
                          .timestep_over_contact_time = dt / *tc_min,
                          .steps_per_cycle = std::llround(c.period() / dt),
                          .skin = c.md.skin > 0.0 ? c.md.skin : md_automatic_skin(s.dim, s.particles.diameter)};
    }
    return d;
}

template <int D> ParticleState<D> run_initial_state(const RunConfig& c) {
    return initial_state_of<D>(c);
}
template ParticleState<1> run_initial_state<1>(const RunConfig&);
template ParticleState<2> run_initial_state<2>(const RunConfig&);
template ParticleState<3> run_initial_state<3>(const RunConfig&);

namespace {

/// Observables, diagnostics and warnings of a result whose measurement and stats are set.
void complete_result(const RunConfig& c, std::size_t beads, RunResult& out) {
    out.observables = observables_of(c, out.measurement, out.stats, beads);
    out.diagnostics.engine = c.engine;
    out.diagnostics.counters = out.stats.extra;
    out.diagnostics.collisions_total_run = out.stats.collisions;
    out.diagnostics.transient_max_overlap = out.measurement.transient_max_overlap;
    out.diagnostics.profile_outside_fraction = out.measurement.profile.outside_fraction();

    if (auto w = one_dimensional_friction_warning(c)) out.warnings.push_back(std::move(*w));
    if (auto w = ed_hertz_warning(c)) out.warnings.push_back(std::move(*w));
    const double d0 = c.scenario.particles.diameter;
    if (out.stats.max_overlap > 0.05 * d0)
        out.warnings.push_back(fmt::format(
            "largest penetration {:.3g} d0 exceeds 5% of d0: the {} contact no longer models "
            "hard beads (paper section IV); use {}",
            out.stats.max_overlap / d0,
            c.scenario.contact.model == NormalLaw::hertz ? "Hertz" : "linear",
            c.scenario.contact.contact_time > 0.0 ? "a shorter contact_time"
                                                  : "stiffer beads (a larger youngs_modulus)"));
    if (const auto sigma = out.observables.sigma; sigma && *sigma < 2.0)
        out.warnings.push_back(fmt::format(
            "sigma = t_ev/t_c = {:.3g} < 2: beads often touch several others at once, so "
            "epsilon no longer describes the dissipation (the paper keeps sigma > 2)",
            *sigma));
    if (const double f = out.diagnostics.profile_outside_fraction; f > 1e-3)
        out.warnings.push_back(fmt::format(
            "{:.2g}% of the bead heights sampled for the profile lie below h = 0 (the plate's "
            "mean position, which the plate passes at phases other than zero) and are left out "
            "of rho(h), which then sums to {:.4g} instead of 1",
            100.0 * f, 1.0 - f));
    for (const auto& w : out.stats.warnings) out.warnings.push_back(w);
}

using Clock = std::chrono::steady_clock;

/// The measurement's accumulators from a checkpoint, checked against the run's sampling
/// plan: the density profile needs bins and a finite positive range (it is indexed and
/// scaled by them) and velocity moments of its size, and the counts of samples, cycles and
/// series must be those the sampler leaves after next_sample samples (a damaged or foreign
/// file would otherwise give wrong averages silently). Sums must be finite.
void check_restored_sampler(const std::string& where, const SamplerState& st,
                            const SamplingPlan& plan) {
    const auto bad = [&](const std::string& what) {
        return InputError(fmt::format("{}: not a usable checkpoint (sampler: {})", where, what));
    };
    const auto& p = st.profile;
    if (p.bins() == 0 || !(p.max_height() > 0.0 && std::isfinite(p.max_height())))
        throw bad(fmt::format("the profile has {} bins up to {} m", p.bins(), p.max_height()));
    if (!p.consistent())
        throw bad(fmt::format("the profile's velocity moments do not fit its {} bins, or are "
                              "negative or not finite",
                              p.bins()));
    const std::uint64_t per = plan.samples_per_cycle;
    const std::uint64_t k = st.next_sample;
    if (!st.measuring && (k != 0 || st.samples != 0 || !st.cycles.empty() ||
                          !st.h0_series.empty() || !st.hmean_series.empty()))
        throw bad(fmt::format("next_sample {} and {} samples before the measurement began", k,
                              st.samples));
    if (per == 0 || k > plan.measure_cycles * per || (st.cycle_closed && k % per != 0))
        throw bad(fmt::format("next_sample {} does not fit {} cycles of {} samples", k,
                              plan.measure_cycles, per));
    if (st.samples != k) throw bad(fmt::format("samples {} after next_sample {}", st.samples, k));
    const std::uint64_t opened = (k + per - 1) / per;
    const std::uint64_t closed = st.cycle_closed ? k / per : (k > 0 ? (k - 1) / per : 0);
    if (st.h0_series.size() != opened)
        throw bad(fmt::format("h0_series has {} values for {} cycles begun", st.h0_series.size(),
                              opened));
    if (st.hmean_series.size() != closed || st.cycles.size() != closed)
        throw bad(fmt::format("hmean_series and cycles have {} and {} entries for {} cycles "
                              "closed",
                              st.hmean_series.size(), st.cycles.size(), closed));
    for (const double x : {st.sum_ek, st.sum_ep, st.sum_el, st.sum_v2, st.cycle_sum,
                           st.transient_max_overlap})
        if (!std::isfinite(x)) throw bad(fmt::format("a sum is {}", x));
}

/// An engine rebuilt from a checkpoint's state: a state the engine finds inconsistent (a
/// damaged or foreign file that passed the checksum) is bad input, not an internal error.
template <class Engine, class... Args>
Engine restored_engine(const std::string& where, Args&&... args) {
    try {
        return Engine(std::forward<Args>(args)...);
    } catch (const std::invalid_argument& e) {
        throw InputError(where + ": not a usable checkpoint (" + e.what() + ")");
    }
}

/// What run_scenario checks of the state it starts from (a new run's, or the one a
/// checkpoint holds) before running, as preflight does: the state against the box and the
/// engine's parameters against its speeds.
template <int D> void check_initial_state(const RunConfig& c, const ParticleState<D>& init) {
    validate_initial_state<D>(c, init);
    check_engine_parameters(c, initial_speed_bound(init, c.scenario.gravity));
}

/// Runs the protocol on an engine from sampler state st, saving checkpoints as cb says.
/// init and timestep go into every checkpoint; wall_before is the run time of earlier
/// invocations [s].
template <class E, int D>
void run_engine(E& engine, const RunConfig& c, const RunCallbacks& cb, const ParticleState<D>& init,
                double timestep, SamplerState& st, Clock::time_point start, double wall_before,
                RunResult& out) {
    // The trajectory's frames so far (checkpoint headers): a resume that continues the
    // frames of its checkpoint counts on from them; one that starts a new trajectory (frames
    // turned on in an extension), or has none, from zero. Counted as handed out, not
    // derived from the cycles, since an extension may turn frames on mid-run.
    std::uint64_t frames = 0;
    if (cb.resume && c.output.snapshot_interval > 0)
        frames = cb.resume->header["progress"].value("trajectory_frames", std::uint64_t{0});
    auto on_frame = [&](const auto& snap, std::size_t cycle) {
        ++frames;
        if (cb.frame) cb.frame(AnySnapshot{snap}, cycle);
    };
    auto on_progress = [&](double f) {
        if (cb.progress) cb.progress(f);
    };
    auto wall = [&] {
        return wall_before + std::chrono::duration<double>(Clock::now() - start).count();
    };
    // The engines check the token inside their loops too (whole steps or events).
    if constexpr (requires { engine.set_cancel_token(cb.cancel); }) engine.set_cancel_token(cb.cancel);
    SamplingPlan plan = sampling_plan(c);
    // A resume that starts a new trajectory (no frames continued) writes the frame of the
    // instant it reopens at too.
    plan.frame_on_reopen =
        cb.resume && cb.resume->header["progress"].value("trajectory_frames", std::uint64_t{0}) == 0;
    const CheckpointPolicy& policy = cb.checkpoint;
    auto last_save = Clock::now();
    std::size_t last_saved_cycles = static_cast<std::size_t>(-1);
    auto save = [&](const SamplerState& s) {
        if (policy.path.empty()) return;
        write_checkpoint_file(policy.path,
                              {run_checkpoint_header(c, s, engine.time(), c.output.snapshot_interval > 0 ? frames : 0),
                               encode_run_payload(init, timestep, engine.state(), s, wall())});
        last_save = Clock::now();
        last_saved_cycles = static_cast<std::size_t>(s.transient_done) + s.cycles.size();
    };
    // A periodic or final checkpoint that cannot be written (a full disk) does not cost the
    // run: it goes on, and its results are written (or rescued) with a warning. Only the
    // checkpoint of a stop must be written, or the stop loses the run's state.
    std::string checkpoint_failure;
    auto save_or_note = [&](const SamplerState& s) {
        try {
            save(s);
        } catch (const std::runtime_error& e) {
            if (checkpoint_failure.empty()) checkpoint_failure = e.what();
            last_save = Clock::now();
            last_saved_cycles = static_cast<std::size_t>(s.transient_done) + s.cycles.size();
        }
    };
    auto on_cycle = [&](const SamplerState& s) {
        if (policy.path.empty()) return;
        const std::size_t done = static_cast<std::size_t>(s.transient_done) + s.cycles.size();
        if (done == last_saved_cycles) return;
        const bool due = policy.interval_cycles > 0
                             ? done % policy.interval_cycles == 0
                             : std::chrono::duration<double>(Clock::now() - last_save).count() >=
                                   policy.wall_interval;
        if (due) save_or_note(s);
    };
    auto fill = [&](RunResult& r) {
        r.measurement = measurement_of(st, plan);
        r.stats = engine.stats();
        if (!st.measuring) {
            // Stopped in the transient: its peak penetration is the transient's, and the
            // measurement has none yet.
            r.measurement.transient_max_overlap = r.stats.max_overlap;
            r.stats.max_overlap = 0.0;
        }
        r.final_state = engine.snapshot();
        r.transient_cycles_done = static_cast<std::size_t>(st.transient_done);
        r.measure_cycles_done = st.cycles.size();
        r.complete = st.cycle_closed && st.next_sample == plan.measure_cycles * plan.samples_per_cycle;
        r.wall_seconds = wall();
        if constexpr (requires { engine.events(); })
            if (r.wall_seconds > 0.0)
                r.events_per_wall_second = static_cast<double>(engine.events()) / r.wall_seconds;
    };
    try {
        sample_from(engine, plan, st, on_frame, on_progress, on_cycle, cb.cancel);
    } catch (const Cancelled&) {
        // The engine stopped after a whole step or event and st holds every whole sample:
        // together they continue the run exactly.
        save(st);
        if (cb.interrupted) {
            RunResult partial = out;
            fill(partial);
            complete_result(c, init.size(), partial);
            cb.interrupted(partial);
        }
        throw;
    }
    save_or_note(st); // at the end: a finished run can be extended
    fill(out);
    if (!checkpoint_failure.empty())
        out.warnings.push_back(fmt::format("a checkpoint could not be written ({}): the run "
                                           "cannot be resumed or extended from its last state",
                                           checkpoint_failure));
}

/// run_scenario in D dimensions.
template <int D> RunResult run_in(const RunConfig& c, const RunCallbacks& cb) {
    const auto start = Clock::now();
    if (c.engine == EngineKind::lammps)
        throw InputError("engine", "\"lammps\"",
                         "LAMMPS runs go through vibrobed_lammps (run_lammps in "
                         "lammps/lammps_run.hpp; the CLI and sweeps call it), not run_scenario");
    RunResult out;
    out.derived = derived_parameters(c);
    const std::string where = cb.checkpoint.path.empty() ? "checkpoint" : cb.checkpoint.path;
    if (cb.resume && cb.resume->header.value("dimension", 0) != D)
        throw InputError(where + ": a checkpoint of another dimension");
    if (cb.resume && cb.resume->header.value("engine", std::string()) != engine_name(c.engine))
        throw InputError(where + ": a checkpoint of the other engine");
    if (c.engine == EngineKind::md) {
        std::optional<RunPayload<D, MdState<D>>> saved;
        if (cb.resume) {
            saved = decode_run_payload<D, MdState<D>>(cb.resume->payload, where);
            check_restored_sampler(where, saved->sampler, sampling_plan(c));
        }
        const ParticleState<D> init = saved ? saved->init : initial_state_of<D>(c);
        check_initial_state(c, init);
        MdOptions o = resolved_md_options(c);
        // The step of the run being continued (the same value on the same build).
        if (saved) {
            if (!(saved->timestep > 0.0 && std::isfinite(saved->timestep)))
                throw InputError(where + ": not a usable checkpoint (time step " +
                                 fmt::format("{}", saved->timestep) + " s)");
            o.timestep = saved->timestep;
        }
        if (auto w = md_timestep_warning(c, o.timestep, initial_speed_bound(init, c.scenario.gravity)))
            out.warnings.push_back(std::move(*w));
        SamplerState st = saved ? std::move(saved->sampler) : SamplerState{};
        const double wall_before = saved ? saved->wall_seconds : 0.0;
        MdEngine<D> engine = saved ? restored_engine<MdEngine<D>>(where, c.scenario, o, init,
                                                                  std::move(saved->engine))
                                   : MdEngine<D>(c.scenario, o, init);
        run_engine(engine, c, cb, init, o.timestep, st, start, wall_before, out);
        complete_result(c, init.size(), out);
    } else {
#ifdef VIBROBED_HAVE_ED
        std::optional<RunPayload<D, EdState<D>>> saved;
        if (cb.resume) {
            saved = decode_run_payload<D, EdState<D>>(cb.resume->payload, where);
            check_restored_sampler(where, saved->sampler, sampling_plan(c));
        }
        const ParticleState<D> init = saved ? saved->init : initial_state_of<D>(c);
        check_initial_state(c, init);
        SamplerState st = saved ? std::move(saved->sampler) : SamplerState{};
        const double wall_before = saved ? saved->wall_seconds : 0.0;
        EdEngine<D> engine = saved ? restored_engine<EdEngine<D>>(where, c.scenario, c.ed, init,
                                                                  std::move(saved->engine))
                                   : EdEngine<D>(c.scenario, c.ed, init);
        run_engine(engine, c, cb, init, 0.0, st, start, wall_before, out);
        complete_result(c, init.size(), out);
#else
        throw InputError("engine", "\"ed\"", "this build has no event-driven engine");
#endif
    }
    return out;
}

} // namespace

RunResult run_scenario(const RunConfig& c, const RunCallbacks& cb) {
    c.scenario.validate();
    return in_dimension(c, [&](auto d) { return run_in<decltype(d)::value>(c, cb); });
}

Summary make_summary(const RunConfig& c, const RunResult& r) {
    Summary s;
    s.observables = r.observables;
    s.engine = c.engine;
    s.version = version;
    s.scenario = resolved_json(c);
    s.inputs = input_digests(c);
    s.derived = r.derived;
    s.diagnostics = r.diagnostics;
    s.warnings = r.warnings;
    s.wall_seconds = r.wall_seconds;
    s.events_per_wall_second = r.events_per_wall_second;
    return s;
}

nlohmann::json summary_json(const RunConfig& c, const RunResult& r) {
    return summary_to_json(make_summary(c, r));
}

} // namespace vibrobed

#include "vibrobed/runner/preflight.hpp"

#include "vibrobed/contact/spring_dashpot.hpp"
#include "vibrobed/core/dimension.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/text_file.hpp"
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/runner/run.hpp"
#include "vibrobed/scenario/state_validation.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <numbers>
#include <sstream>

namespace vibrobed {
namespace {

std::string num(double v) { return number_text(v); }
/// A derived quantity in a message: four significant digits (the keys' values are shown as given).
std::string derived(double v) { return fmt::format("{:.4g}", v); }

/// The value of a scenario key as text, for messages.
std::string value_of(const RunConfig& c, const std::string& key) {
    const Scenario& s = c.scenario;
    if (key == "particles.count") return number_text(s.particles.count);
    if (key == "particles.diameter") return num(s.particles.diameter);
    if (key == "particles.initial_speed") return num(s.particles.initial_speed);
    if (key == "particles.random_height_factor") return num(s.particles.random_height_factor);
    if (key == "particles.initial") return "\"" + s.particles.initial_file + "\"";
    if (key == "box.width") return num(s.box.width);
    if (key == "box.height") return num(s.box.height);
    if (key == "gravity.g") return num(s.gravity);
    if (key == "drive.amplitude") return num(s.drive.amplitude);
    if (key == "drive.acceleration" && c.drive_acceleration) return num(*c.drive_acceleration);
    if (key == "drive.frequency") return num(s.drive.frequency);
    if (key == "contact.contact_time") return num(s.contact.contact_time);
    if (key == "md.timestep") return num(c.md.timestep);
    if (key == "md.skin") return num(c.md.skin);
    if (key == "ed.resting_speed") return num(c.ed.resting_speed);
    if (key == "run.transient_cycles") return number_text(c.run.transient_cycles);
    if (key == "run.measure_cycles") return number_text(c.run.measure_cycles);
    if (key == "run.samples_per_cycle") return number_text(c.run.samples_per_cycle);
    if (key == "run.cycle_period") return num(c.run.cycle_period);
    if (key == "output.profile_bins") return number_text(c.output.profile_bins);
    if (key == "output.snapshot_interval") return number_text(c.output.snapshot_interval);
    return "?";
}

/// Beads per unit cell of the densest packing in D dimensions (per d^D): 2D triangular
/// 2/sqrt(3), 3D fcc sqrt(2); 1D 1.
double packing_number_density(int dim) {
    return dim == 1 ? 1.0 : dim == 2 ? 2.0 / std::sqrt(3.0) : std::sqrt(2.0);
}
/// Volume of the unit ball in D dimensions (2, pi, 4 pi/3).
double ball_volume(int dim) {
    return dim == 1 ? 2.0 : dim == 2 ? std::numbers::pi : 4.0 * std::numbers::pi / 3.0;
}

/// The key (and its value) that sets the MD contact's stiffness: contact.youngs_modulus for
/// Hertz from the modulus, else contact.contact_time.
std::pair<std::string, std::string> stiffness_key(const Scenario& s) {
    if (s.contact.model == NormalLaw::hertz && s.contact.youngs_modulus)
        return {"contact.youngs_modulus", num(*s.contact.youngs_modulus)};
    return {"contact.contact_time", num(s.contact.contact_time)};
}

/// Overlap [m] of a bead of mass m and radius r pressed against a wall (or the plate) by a
/// force F, and against a d0 bead of the pair law (R* = d0/4): linear F = K delta, Hertz
/// F = k sqrt(R*) delta^(3/2).
double static_overlap(const MdContactModel& model, const ContactCoefficients& c, double radius,
                      double force) {
    if (model.normal == NormalLaw::linear) return force / c.stiffness;
    return std::pow(force / (c.stiffness * std::sqrt(radius)), 2.0 / 3.0);
}

/// Largest overlap [m] of a bead of mass m, radius r hitting a wall at speed v (Eq. 10 for
/// the linear law; Tsuji's for Hertz).
double wall_overlap(const MdContactModel& model, double m, double r, double v) {
    const ContactCoefficients w = model.wall(m, r);
    if (model.normal == NormalLaw::linear) return SpringDashpot{w.stiffness, w.damping}.max_overlap(v, m);
    return model.hertz_wall.max_overlap * hertz_length_scale(m, w.stiffness * std::sqrt(r), v);
}

/// The given key whose value is farthest from an ordinary one, for errors about a quantity
/// several keys set.
struct Candidate {
    std::string key;
    double value, typical;
};
const Candidate& farthest(const std::vector<Candidate>& v) {
    const Candidate* w = &v.front();
    auto far = [](const Candidate& c) {
        return c.value > 0.0 && c.typical > 0.0 ? std::abs(std::log10(c.value / c.typical)) : 0.0;
    };
    for (const auto& c : v)
        if (far(c) > far(*w)) w = &c;
    return *w;
}

/// The given key that a quantity growing with the plate's amplitude is named by:
/// drive.amplitude when the scenario gave it; otherwise (A0 = alpha g / omega^2 from the
/// acceleration and the frequency) whichever of drive.acceleration, gravity.g and
/// drive.frequency is farthest from an ordinary value.
std::string amplitude_key(const RunConfig& c) {
    if (!c.drive_acceleration || c.drive_given_amplitude) return "drive.amplitude";
    return farthest({{"drive.acceleration", *c.drive_acceleration, 5.0},
                     {"gravity.g", c.scenario.gravity, 9.81},
                     {"drive.frequency", c.scenario.drive.frequency, 50.0}})
        .key;
}
std::string listing(const std::vector<Candidate>& v) {
    std::string s;
    for (const auto& c : v)
        s +=
            fmt::format("{}{} = {}", s.empty() ? "" : ", ", c.key,
                        c.key == "particles.count" ? fmt::format("{:.0f}", c.value) : num(c.value));
    return s;
}

/// Number of layers of the resting bed, N/n_b (at least 1): n_b of Eq. 14 in 2D, the
/// floor area over that of a bead in a hexagonal layer (sqrt(3)/2 d0^2) in 3D, 1 in 1D.
double layers_of(const Scenario& s) {
    const double d0 = s.particles.diameter;
    const double nb =
        s.dim == 2   ? beads_per_layer(s.box.width, d0, s.box.periodic_sides())
        : s.dim == 3 ? s.box.floor_area() / (std::sqrt(3.0) / 2.0 * d0 * d0)
                     : 1.0;
    return std::max(1.0, static_cast<double>(s.particles.count) / std::max(1.0, nb));
}

/// The largest initial speed [m/s]: the file's, or the RMS speed of random velocities.
double initial_speed_scale(const RunConfig& c) {
    if (c.scenario.particles.initial_velocity == InitialVelocity::random)
        return c.scenario.particles.initial_speed;
    if (!c.initial_file) return 0.0;
    return std::visit(
        [](const auto& st) {
            double v = 0.0;
            for (const auto& u : st.velocity) v = std::max(v, norm(u));
            return v;
        },
        c.initial_file->state);
}

void check_md(const RunConfig& c, double speed_bound) {
    const Scenario& s = c.scenario;
    const double d0 = s.particles.diameter, m0 = s.mass_of(d0), r0 = 0.5 * d0;
    const double tc = s.contact.contact_time;
    const MdContactModel model = make_md_contact_model(s);
    const ContactCoefficients w = model.wall(m0, r0);
    const auto [kkey, kvalue] = stiffness_key(s);
    if (!std::isnormal(model.pair.stiffness) || !std::isfinite(model.pair.damping) ||
        !std::isnormal(w.stiffness) || !std::isfinite(w.damping))
        throw InputError(kkey, kvalue,
                         fmt::format("gives the contact stiffness {} and damping {} (a d0 bead on a "
                                     "wall: {}, {}): they must be finite, the stiffness a normal "
                                     "positive number",
                                     num(model.pair.stiffness), num(model.pair.damping),
                                     num(w.stiffness), num(w.damping)));
    // The time step and the steps per cycle.
    const double tc_min = md_min_contact_time(s, speed_bound);
    const double dt = md_resolve_timestep(s, c.md, c.sample_interval(), speed_bound);
    const bool given = c.md.timestep > 0.0;
    const std::string dt_key = given ? "md.timestep" : kkey;
    const std::string dt_value = given ? num(c.md.timestep) : kvalue;
    if (!(std::isnormal(tc_min) && std::isnormal(dt) && dt > 0.0))
        throw InputError(dt_key, dt_value,
                         fmt::format("gives the MD time step {} s (shortest contact time {} s): it "
                                     "must be a normal positive number",
                                     derived(dt), derived(tc_min)));
    const double steps = c.period() / dt;
    if (!std::isfinite(steps))
        throw InputError(dt_key, dt_value,
                         fmt::format("gives {} MD steps per cycle of {} s: not finite", num(steps),
                                     num(c.period())));
    // The tangential spring and dashpot of a frictional contact must be resolved by the step
    // as the normal contact is (omega0 dt <= pi/10 at the largest md.timestep): a sticking
    // contact oscillates at omega_t = sqrt(k_t/m_t), m_t = m_red q/(1 + q) its tangential
    // mass (one k_t for all pairs: fastest for the two smallest beads of a polydisperse
    // bed), and the dashpot relaxes g_t at 2 gamma_t (1 + q)/q. Beyond omega_t dt = 0.5
    // (12 steps per period) or a relaxation of the whole g_t within a step the explicit
    // steps are no longer converged: a sticking contact comes out nearly frictionless as the
    // Coulomb cap chatters from step to step.
    if (s.contact.frictional() && s.dim > 1) {
        const double q = s.particles.inertia_factor;
        const double mt = 0.5 * s.mass_of(s.min_diameter()) * q / (1.0 + q);
        if (s.contact.model == NormalLaw::linear) {
            const double wt = std::sqrt(model.pair.tangential_stiffness / mt);
            if (!(wt * dt <= 0.5))
                throw InputError("contact.tangential_stiffness_ratio", num(model.tangential_ratio),
                                 fmt::format("gives a sticking contact's tangential oscillation "
                                             "omega_t = {:.4g} 1/s, which the MD time step {:.4g} s "
                                             "resolves with omega_t dt = {:.3g} > 0.5 (at most {:.3g} "
                                             "with this step; 2/7 oscillates at the normal "
                                             "frequency)",
                                             wt, dt, wt * dt,
                                             model.tangential_ratio * 0.25 / (wt * dt * wt * dt)));
        }
        const double rate = 2.0 * model.tangential_damping * (1.0 + q) / q;
        if (!(rate * dt <= 1.0))
            throw InputError("contact.tangential_damping", num(model.tangential_damping),
                             fmt::format("relaxes the tangential motion at {:.4g} 1/s, faster than "
                                         "the MD time step {:.4g} s resolves (rate dt = {:.3g} > 1; at "
                                         "most {:.4g} 1/s with this step)",
                                         rate, dt, rate * dt, q / (2.0 * (1.0 + q) * dt)));
    }
    // Certain breakdowns: the MD engine stops when a penetration exceeds half the smallest
    // diameter (beads pass through each other). Refuse what reaches it by construction.
    const double half_d = 0.5 * s.min_diameter();
    // (1) At rest the bottom contacts carry the bed's weight, N/n_b layers of beads.
    const double weight = layers_of(s) * m0 * s.gravity;
    const double sag = std::max(static_overlap(model, model.pair, 0.25 * d0, weight),
                                s.box.has_plate() ? static_overlap(model, w, r0, weight) : 0.0);
    if (!(sag < half_d)) {
        std::vector<Candidate> keys = {{kkey, kkey == "contact.contact_time" ? tc : *s.contact.youngs_modulus,
                                        kkey == "contact.contact_time" ? 1e-4 : 1e11},
                                       {"gravity.g", s.gravity, 9.81},
                                       {"particles.count", static_cast<double>(s.particles.count), 100.0},
                                       {"particles.diameter", d0, 1e-3}};
        const auto& f = farthest(keys);
        throw InputError(f.key, f.key == "particles.count" ? number_text(s.particles.count) : num(f.value),
                         fmt::format("the contacts are too soft for the bed's weight: {} press the "
                                     "bottom beads {} m = {:.3g} d into each other or the plate at "
                                     "rest, beyond d/2 where beads pass through each other (stiffer "
                                     "contacts: a shorter contact_time)",
                                     listing(keys), derived(sag), sag / d0));
    }
    // (2) A bead moving at the largest initial speed hits one at rest, or a wall.
    const double v0 = initial_speed_scale(c);
    if (v0 > 0.0) {
        const double x = std::max(md_max_overlap(model, 0.5 * m0, 0.25 * d0, v0),
                                  wall_overlap(model, m0, r0, v0));
        if (!(x < half_d)) {
            const bool from_file = s.particles.initial_velocity != InitialVelocity::random;
            throw InputError(from_file ? "particles.initial" : "particles.initial_speed",
                             from_file ? "\"" + s.particles.initial_file + "\"" : num(v0),
                             fmt::format("an impact at the initial speed {} m/s penetrates {} m = "
                                         "{:.3g} d with {} = {}, beyond d/2 where beads pass "
                                         "through each other in MD",
                                         num(v0), derived(x), x / d0, kkey, kvalue));
        }
    }
    // (3) The plate at its peak speed A0 omega meets a bead at rest.
    if (s.box.has_plate() && s.drive.moving()) {
        const double v = s.drive.max_speed();
        const double x = wall_overlap(model, m0, r0, v);
        if (!(x < half_d)) {
            // The drive keys the scenario gave (amplitude and frequency unless it said).
            std::vector<Candidate> keys;
            const bool by_alpha = c.drive_acceleration.has_value();
            if (!by_alpha || c.drive_given_amplitude)
                keys.push_back({"drive.amplitude", s.drive.amplitude, 1e-3});
            if (!by_alpha || c.drive_given_frequency)
                keys.push_back({"drive.frequency", s.drive.frequency, 50.0});
            if (by_alpha)
                keys.push_back({"drive.acceleration", *c.drive_acceleration, 5.0});
            keys.push_back({kkey, kkey == "contact.contact_time" ? tc : *s.contact.youngs_modulus,
                            kkey == "contact.contact_time" ? 1e-4 : 1e11});
            const auto& f = farthest(keys);
            throw InputError(f.key, num(f.value),
                             fmt::format("{} give a plate speed A0 omega = {} m/s that presses a "
                                         "resting bead {} m = {:.3g} d into the plate, beyond d/2 "
                                         "where MD breaks down",
                                         listing(keys), derived(v), derived(x), x / d0));
        }
    }
    // (4) The damping must be resolved by the explicit integrator: with the linear law
    // epsilon = exp(-gamma t_c), so gamma t_MD = -ln(epsilon) t_MD/t_c; above 1 the damped
    // step overshoots and the contact explodes (at t_MD = t_c/50 only epsilon < e^-50 does).
    if (s.contact.model == NormalLaw::linear && tc > 0.0) {
        for (const auto& [key, eps] : {std::pair{"contact.restitution", s.contact.restitution},
                                       std::pair{"contact.wall_restitution",
                                                 s.contact.wall_restitution}}) {
            const double gdt = -std::log(eps) * dt / tc;
            if (!(gdt <= 1.0))
                throw InputError(key, num(eps),
                                 fmt::format("gives the damping gamma = -ln(epsilon)/t_c = {} 1/s, "
                                             "and gamma t_MD = {:.3g} > 1 with the time step {} s, "
                                             "where the explicit integrator is unstable; give "
                                             "epsilon >= exp(-t_c/t_MD) = {} or a shorter "
                                             "md.timestep",
                                             derived(-std::log(eps) / tc), gdt, derived(dt),
                                             derived(std::exp(-tc / dt))));
        }
    }
}

void check_ed(const RunConfig& c) {
    const Scenario& s = c.scenario;
    // The automatic resting speed (EdOptions::resting_speed) must be an ordinary number.
    const double g_ref = s.gravity > 0.0 ? s.gravity : s.drive.max_acceleration();
    const double v_rest = c.ed.resting_speed > 0.0
                              ? c.ed.resting_speed
                              : std::max(0.5 * g_ref * s.contact.contact_time,
                                         1e-5 * std::sqrt(g_ref * s.max_diameter()));
    if (!std::isfinite(v_rest))
        throw InputError(
            c.ed.resting_speed > 0.0 ? "ed.resting_speed" : "contact.contact_time",
            num(c.ed.resting_speed > 0.0 ? c.ed.resting_speed : s.contact.contact_time),
            fmt::format("gives the resting speed {} m/s: it must be finite", num(v_rest)));
    const double limit = max_box_extent_in_diameters * s.max_diameter();
    if (c.ed.grid_height > limit)
        throw InputError("ed.grid_height", num(c.ed.grid_height),
                         fmt::format("must be at most {:.0e} bead diameters ({} m)",
                                     max_box_extent_in_diameters, num(limit)));
}

std::string bytes(double b) { return byte_text(b); }

} // namespace

std::optional<double> available_memory_bytes() {
    std::ifstream in("/proc/meminfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("MemAvailable:", 0) != 0) continue;
        std::istringstream ss(line.substr(13));
        double kib = 0.0;
        if (ss >> kib) return kib * 1024.0;
    }
    return std::nullopt;
}

ResourceLimits default_limits(bool force) {
    ResourceLimits l;
    l.memory_bytes = available_memory_bytes();
    l.memory_source = l.memory_bytes ? "available on this machine (MemAvailable)" : "";
    l.force = force;
    return l;
}

void check_engine_parameters(const RunConfig& c, double speed_bound) {
    if (c.engine == EngineKind::md)
        check_md(c, speed_bound);
    else
        check_ed(c);
}

ResourceEstimate estimate_resources(const RunConfig& c, bool with_work, double speed_bound) {
    const Scenario& s = c.scenario;
    const int D = s.dim;
    const double N = static_cast<double>(s.particles.count);
    const double d0 = s.particles.diameter, a = s.max_diameter();
    const bool md = c.engine == EngineKind::md;
    const bool spin = c.initial_file && c.initial_file->has_spin;
    const double Dd = static_cast<double>(D);
    const double cycles =
        static_cast<double>(c.run.transient_cycles) + static_cast<double>(c.run.measure_cycles);
    const double measure = static_cast<double>(c.run.measure_cycles);
    const double S = static_cast<double>(c.run.samples_per_cycle);
    const double T = c.period();
    ResourceEstimate e;

    // Memory. Per bead: the initial state and the final snapshot ((2D + 2) doubles each), a
    // sample snapshot, the file's state, the validation's sort keys, and the engine (MD:
    // six Gear arrays and five more of D doubles, five per-bead doubles, cell arrays; ED:
    // the bead record, queue node, cell links).
    const double state = (2.0 * Dd + 2.0) * 8.0;
    double per_bead = 3.0 * state +
                      (c.initial_file ? (2.0 * Dd + 1.0 + (spin ? 3.0 : 0.0)) * 8.0 : 0.0) +
                      (3.0 * Dd * 8.0 + 16.0) + (md ? 72.0 * Dd + 200.0 : 48.0 * Dd + 200.0);
    e.memory.push_back({"beads", N * per_bead, "particles.count"});
    if (md) {
        // Neighbour pairs: the beads within d_max + skin, at close packing, counted once; two
        // lists live during a rebuild.
        const double skin = c.md.skin > 0.0 ? c.md.skin : md_automatic_skin(s.dim, d0);
        const double within =
            std::min(std::max(0.0, N - 1.0),
                     packing_number_density(D) * ball_volume(D) * std::pow((a + skin) / d0, Dd));
        const double pairs = 0.5 * N * within;
        e.memory.push_back({"neighbour pairs", pairs * (9.0 + 8.0 * Dd) * 2.0,
                            c.md.skin > 0.0 ? "md.skin" : "particles.count"});
        // Cell list: open axes are capped at max(1024, 8 N) cells; periodic axes have
        // period/(d_max + skin) cells each.
        double periodic_cells = 1.0;
        for (int k = 0; k < D; ++k) {
            const bool vertical = k == D - 1;
            if (vertical ? s.box.periodic_vertical() : s.box.periodic_sides())
                periodic_cells *=
                    std::max(1.0, std::floor((vertical ? s.box.height : s.box.extent(k)) / (a + skin)));
        }
        const double cells = std::max(std::max(1024.0, 8.0 * N), periodic_cells);
        e.memory.push_back(
            {"cell list", cells * 16.0, s.box.periodic_sides() ? "box.width" : "box.height"});
    } else {
        // ED cell grid of cells of d_max: every row between walls or periods; an open top is
        // capped at max(65536, 16 N) cells.
        double horizontal = 1.0;
        for (int k = 0; k < D - 1; ++k) horizontal *= std::max(1.0, std::floor(s.box.extent(k) / a));
        double cells = 0.0;
        if (s.box.open_top())
            cells = std::max(2.0 * horizontal, std::max(65536.0, 16.0 * N));
        else
            cells = horizontal * std::max(1.0, std::floor((s.box.height + s.drive.amplitude) / a));
        e.memory.push_back(
            {"event-driven cell grid", cells * 8.0, s.box.open_top() ? "box.width" : "box.height"});
        e.memory.push_back({"event queue", N * 64.0, "particles.count"});
    }
    if (s.particles.initial == InitialPlacement::random) {
        // Random sequential addition: a grid of cells of d_max over the placement region.
        double horizontal = 1.0;
        for (int k = 0; k < D - 1; ++k) horizontal *= std::max(1.0, std::floor(s.box.extent(k) / a));
        double height = s.box.height;
        std::string key = "box.height";
        if (s.box.open_top()) {
            const double per_row =
                std::max(1.0, 2.0 * horizontal - (s.box.periodic_sides() ? 0.0 : 1.0)) / 2.0;
            const double rows = std::ceil(N / per_row);
            height = s.particles.random_height_factor *
                     (a + std::max(0.0, rows - 1.0) * std::sqrt(3.0) / 2.0 * a);
            key = "particles.random_height_factor";
        }
        e.memory.push_back(
            {"random placement grid", horizontal * std::max(1.0, height / a) * 24.0, key});
    }
    e.memory.push_back({"density profile",
                        static_cast<double>(c.output.profile_bins) * (16.0 + 60.0),
                        "output.profile_bins"});
    e.memory.push_back({"time series",
                        measure * (112.0 + (c.output.timeseries ? 2.0 * 130.0 : 0.0)),
                        "run.measure_cycles"});
    e.memory.push_back(
        {"final state text", N * (2.0 * Dd + 1.0 + (spin ? 3.0 : 0.0)) * 25.0, "particles.count"});
    e.memory_bytes = 32.0 * 1024 * 1024; // program, libraries, the scenario
    for (const auto& p : e.memory) e.memory_bytes += p.amount;

    // Work.
    if (!with_work) {
    } else if (md) {
        const double dt = md_resolve_timestep(s, c.md, c.sample_interval(), speed_bound);
        const double steps_per_cycle = T / dt;
        e.work_unit = "particle-steps";
        const bool sample_bound = c.md.timestep <= 0.0
                                      ? S >= T / md_automatic_timestep(s, speed_bound)
                                      : S >= T / c.md.timestep;
        e.work_factors = {{"beads N", N, "particles.count"},
                          {"cycles", cycles,
                           c.run.transient_cycles > c.run.measure_cycles ? "run.transient_cycles"
                                                                         : "run.measure_cycles"},
                          {"steps per cycle", steps_per_cycle,
                           sample_bound          ? "run.samples_per_cycle"
                           : c.md.timestep > 0.0 ? "md.timestep"
                                                 : "contact.contact_time"}};
        e.work = N * cycles * steps_per_cycle;
    } else {
        // The stated estimate: a bead collides (or crosses a cell) about once per diameter
        // travelled, at the larger of the plate speed A0 omega, the initial speed, the
        // resting speed and sqrt(g d0): events per bead per cycle ~ 1 + 2 v T / d0 (the
        // paper's Fig. 5 bed: 20 estimated, 16.5 measured), plus one bead update per sample.
        const double g_ref = s.gravity > 0.0 ? s.gravity : s.drive.max_acceleration();
        const double v_rest =
            c.ed.resting_speed > 0.0
                ? c.ed.resting_speed
                : std::max(0.5 * g_ref * s.contact.contact_time, 1e-5 * std::sqrt(g_ref * a));
        // The plate speed A0 omega under the key the scenario gave its amplitude by.
        const std::string plate_key = amplitude_key(c);
        const std::vector<Candidate> speeds = {
            {plate_key, s.drive.max_speed(), 0.0},
            {"particles.initial_speed", initial_speed_scale(c), 0.0},
            // (automatic: 0.5 g t_c, so the contact time is what the user set)
            {c.ed.resting_speed > 0.0 ? "ed.resting_speed" : "contact.contact_time", v_rest, 0.0},
            {"gravity.g", std::sqrt(s.gravity * d0), 0.0}};
        const Candidate* fastest = &speeds.front();
        for (const auto& v : speeds)
            if (v.value > fastest->value) fastest = &v;
        const double per_cycle = 1.0 + 2.0 * fastest->value * T / d0;
        e.work_unit = "events";
        e.work_factors = {{"beads N", N, "particles.count"},
                          {"cycles", cycles,
                           c.run.transient_cycles > c.run.measure_cycles ? "run.transient_cycles"
                                                                         : "run.measure_cycles"},
                          {"events per bead per cycle", per_cycle + S,
                           S > per_cycle ? "run.samples_per_cycle"
                           : fastest->key == plate_key && !(s.drive.frequency > 0.0)
                               ? "run.cycle_period"
                               : fastest->key}};
        e.work = N * (cycles * per_cycle + measure * S);
    }

    // Output of `vibrobed run`.
    const double frames =
        c.output.snapshot_interval > 0
            ? std::floor(measure / static_cast<double>(c.output.snapshot_interval)) + 1.0
            : 0.0;
    e.output_bytes = 64.0 * 1024 + static_cast<double>(c.output.profile_bins) * 60.0 +
                     (c.output.timeseries ? measure * 130.0 : 0.0) +
                     N * (2.0 * Dd + 1.0 + (spin ? 3.0 : 0.0)) * 25.0 +
                     frames * (N * 120.0 + 4096.0);
    return e;
}

void check_memory(const ResourceEstimate& e, const ResourceLimits& l) {
    if (l.force) return;
    if (l.memory_bytes && !(e.memory_bytes <= *l.memory_bytes)) {
        const EstimatePart* big = &e.memory.front();
        std::string parts;
        auto sorted = e.memory;
        std::sort(sorted.begin(), sorted.end(),
                  [](const auto& x, const auto& y) { return x.amount > y.amount; });
        for (std::size_t k = 0; k < std::min<std::size_t>(3, sorted.size()); ++k)
            parts += fmt::format("{}{} {}", k ? ", " : "", sorted[k].what, bytes(sorted[k].amount));
        for (const auto& p : e.memory)
            if (p.amount > big->amount) big = &p;
        throw InputError(big->key, big->key,
                         fmt::format("the run needs about {} of memory ({}), more than the {} {}; "
                                     "give --force to run anyway",
                                     bytes(e.memory_bytes), parts, bytes(*l.memory_bytes),
                                     l.memory_source));
    }
}

void check_resources(const ResourceEstimate& e, const ResourceLimits& l) {
    if (l.force) return;
    check_memory(e, l);
    if (e.work_unit.empty()) return;
    const double bound = e.work_unit == "events" ? l.ed_events : l.md_particle_steps;
    if (!(e.work <= bound)) {
        // Name the factor farthest beyond an ordinary run (10^4 beads, 10^4 cycles, 10^5
        // steps or 10^3 events per cycle).
        const double typical[] = {1e4, 1e4, e.work_unit == "events" ? 1e3 : 1e5};
        std::size_t worst = 0;
        std::string parts;
        for (std::size_t k = 0; k < e.work_factors.size(); ++k) {
            const auto& f = e.work_factors[k];
            if (f.amount / typical[k] > e.work_factors[worst].amount / typical[worst]) worst = k;
            parts += fmt::format("{}{} {:.3g} ({})", k ? " x " : "", f.what, f.amount, f.key);
        }
        throw InputError(e.work_factors[worst].key, e.work_factors[worst].key,
                         fmt::format("the run would take about {:.3g} {} = {}, more than the "
                                     "bound of {:.0e} (docs/reliability.md); give --force to run "
                                     "anyway",
                                     e.work, e.work_unit, parts, bound));
    }
}

template <int Dim> ParticleState<Dim> initial_state(const RunConfig& c) {
    ParticleState<Dim> st;
    if (c.scenario.particles.initial == InitialPlacement::file) {
        if (!c.initial_file)
            throw InputError("particles.initial", "\"" + c.scenario.particles.initial_file + "\"",
                             "the state file was not read (parse the scenario with "
                             "parse_scenario or load_scenario_file)");
        st = state_of<Dim>(*c.initial_file);
        complete_initial_state(c.scenario, st);
    } else {
        // The ED lattice is built with its play (touching beads of a lattice collide
        // simultaneously at t = 0, scenario/packing.hpp), the MD lattice touching.
        st = build_initial_state<Dim>(
            c.scenario,
            PackingOptions{.play = c.engine == EngineKind::ed ? ed_lattice_play : 0.0});
    }
    return st;
}

template <int Dim> void validate_initial_state(const RunConfig& c, const ParticleState<Dim>& st) {
    const bool md = c.engine == EngineKind::md;
    const auto& p = c.scenario.particles;
    const bool file = p.initial == InitialPlacement::file;
    const StateCheck check{.overlap_tolerance = md ? md_overlap_tolerance : ed_overlap_tolerance,
                           .key = "particles.initial",
                           .value = file ? "\"" + p.initial_file + "\""
                                         : std::string(p.initial == InitialPlacement::lattice
                                                           ? "\"lattice\""
                                                           : "\"random\""),
                           .engine = std::string(md ? "MD" : "ED"),
                           .from_file = file};
    validate_initial_state<Dim>(c.scenario, st, check);
}

PreflightReport preflight(const RunConfig& c) { return preflight(c, default_limits()); }

PreflightReport preflight(const RunConfig& c, const ResourceLimits& limits) {
    c.scenario.validate();
    PreflightReport rep;
    // Memory first (a bead count of 10^9 is refused before anything else is computed from
    // it), then the engine's parameters, then the work, which needs the time step.
    auto with_value = [&](const auto& check) {
        try {
            check();
        } catch (const InputError& e) {
            // The estimate names the key; the value is the configuration's.
            throw InputError(*e.key(), value_of(c, *e.key()), e.rule());
        }
    };
    with_value([&] { check_memory(estimate_resources(c, false), limits); });
    // The state (its speeds bound the Hertz time step), then the engine's parameters and
    // the work.
    double speed_bound = 0.0;
    with_dimension(c.scenario.dim, [&](auto d) {
        constexpr int D = decltype(d)::value;
        const auto st = initial_state<D>(c);
        validate_initial_state<D>(c, st);
        rep.beads = st.size();
        speed_bound = initial_speed_bound(st, c.scenario.gravity);
    });
    check_engine_parameters(c, speed_bound);
    rep.estimate = estimate_resources(c, true, speed_bound);
    with_value([&] { check_resources(rep.estimate, limits); });
    if (c.engine == EngineKind::md)
        if (auto w = md_timestep_warning(c, resolved_md_options(c).timestep, speed_bound))
            rep.warnings.push_back(std::move(*w));
    if (auto w = one_dimensional_friction_warning(c)) rep.warnings.push_back(std::move(*w));
    if (auto w = ed_hertz_warning(c)) rep.warnings.push_back(std::move(*w));
    return rep;
}

template ParticleState<1> initial_state<1>(const RunConfig&);
template ParticleState<2> initial_state<2>(const RunConfig&);
template ParticleState<3> initial_state<3>(const RunConfig&);
template void validate_initial_state<1>(const RunConfig&, const ParticleState<1>&);
template void validate_initial_state<2>(const RunConfig&, const ParticleState<2>&);
template void validate_initial_state<3>(const RunConfig&, const ParticleState<3>&);

} // namespace vibrobed

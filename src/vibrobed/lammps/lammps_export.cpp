#include "vibrobed/lammps/lammps_export.hpp"

#include "vibrobed/contact/contact_model.hpp"
#include "vibrobed/core/dimension.hpp"
#include "vibrobed/core/hash.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/state_csv.hpp"
#include "vibrobed/io/summary.hpp"
#include "vibrobed/io/text_file.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/runner/run.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <numeric>
#include <set>

namespace vibrobed {
namespace {

/// A number as LAMMPS reads it back exactly (shortest round trip, at most 17 digits).
std::string num(double v) { return fmt::format("{}", v); }

/// The TOML spelling of a value, for error messages.
std::string value_text(double v) { return fmt::format("{}", v); }

/// Counts exactly representable in LAMMPS's %g output of fix ave/histo.
constexpr double exact_count_limit = 999999.0;

/// The vertical axis of LAMMPS for vibrobed's dimension: y in 2D (and 1D), z in 3D.
const char* vertical_axis(int dim) { return dim == 3 ? "z" : "y"; }

struct Beads {
    std::vector<std::array<double, 3>> position; ///< LAMMPS frame [m]
    std::vector<std::array<double, 3>> velocity; ///< [m/s]
    std::vector<std::array<double, 3>> spin;     ///< [1/s]
    std::vector<double> diameter;                ///< [m]
    std::vector<double> mass;                    ///< [kg]
    double top = 0.0;         ///< highest centre [m]
    double max_speed = 0.0;   ///< [m/s]
};

/// The initial state of vibrobed's MD engine (the packing, or the state CSV the scenario
/// names) in LAMMPS's frame: 2D (x, z) -> (x, y); 1D
/// z -> y at x = 0; 3D (x, y, z) with x, y shifted by -offset. 2D spin (counter-clockwise in
/// the x-z plane with x right, z up) is LAMMPS's omega_z (counter-clockwise in x-y).
Beads initial_beads(const RunConfig& c, double offset) {
    Beads b;
    with_dimension(c.scenario.dim, [&](auto dc) {
        constexpr int Dim = decltype(dc)::value;
        const ParticleState<Dim> st = run_initial_state<Dim>(c);
        const std::size_t n = st.size();
        for (std::size_t i = 0; i < n; ++i) {
            std::array<double, 3> r{}, v{}, w{};
            const auto& p = st.position[i];
            const auto& u = st.velocity[i];
            if constexpr (Dim == 1) {
                r = {0.0, p[0], 0.0};
                v = {0.0, u[0], 0.0};
            } else if constexpr (Dim == 2) {
                r = {p[0], p[1], 0.0};
                v = {u[0], u[1], 0.0};
                if (!st.spin.empty()) w = {0.0, 0.0, st.spin[i][0]};
            } else {
                r = {p[0] - offset, p[1] - offset, p[2]};
                v = {u[0], u[1], u[2]};
                if (!st.spin.empty()) w = {st.spin[i][0], st.spin[i][1], st.spin[i][2]};
            }
            b.position.push_back(r);
            b.velocity.push_back(v);
            b.spin.push_back(w);
            b.diameter.push_back(st.diameter[i]);
            b.mass.push_back(st.mass[i]);
            b.top = std::max(b.top, p.z());
            b.max_speed = std::max(b.max_speed, norm(u));
        }
    });
    return b;
}

bool has_walls(const Scenario& s) {
    const Box& b = s.box;
    return b.has_plate() || b.has_lid() || (s.dim >= 2 && !b.periodic_sides());
}

std::set<double> distinct(const std::vector<double>& v) { return {v.begin(), v.end()}; }

/// Walls in LAMMPS: the key that makes the bed polydisperse, for error messages.
const char* polydispersity_key(const Scenario& s) {
    return s.particles.initial == InitialPlacement::file ? "particles.initial"
                                                         : "particles.polydispersity";
}
std::string polydispersity_value(const Scenario& s) {
    return s.particles.initial == InitialPlacement::file ? "\"" + s.particles.initial_file + "\""
                                                         : value_text(s.particles.polydispersity);
}

/// Steps per sample interval for LAMMPS: vibrobed's, made a little larger (a shorter step)
/// when a quarter cycle would not be a whole number of steps and the plate moves.
std::int64_t lammps_steps_per_sample(const RunConfig& c, double vibrobed_dt) {
    const double interval = c.period() / static_cast<double>(c.run.samples_per_cycle);
    auto ns = static_cast<std::int64_t>(std::llround(interval / vibrobed_dt));
    ns = std::max<std::int64_t>(ns, 1);
    const auto S = static_cast<std::int64_t>(c.run.samples_per_cycle);
    if (c.scenario.drive.moving())
        while ((S * ns) % 4 != 0) ++ns;
    return ns;
}

/// Cycles per histogram output: the largest divisor of M whose counts stay exact and whose
/// period in steps fits LAMMPS's int.
std::int64_t profile_cycles_per_output(std::int64_t m, std::int64_t beads,
                                       std::int64_t samples_per_cycle_used,
                                       std::int64_t steps_per_cycle) {
    const double per_cycle = static_cast<double>(beads * samples_per_cycle_used);
    const auto max_steps = static_cast<double>(std::numeric_limits<int>::max());
    for (std::int64_t c = m; c > 1; --c) {
        if (m % c != 0) continue;
        if (per_cycle * static_cast<double>(c) > exact_count_limit) continue;
        if (static_cast<double>(c * steps_per_cycle) > max_steps) continue;
        return c;
    }
    return 1;
}

/// Doublings K of the profile range that LAMMPS's fixed histogram must cover: the box
/// height with a lid or periodic top; else a generous bound on the flight of a bead
/// (docs/lammps.md). The import fails, naming the height, if a bead rose higher.
int profile_doublings(const RunConfig& c, double h0, const Beads& b) {
    const Scenario& s = c.scenario;
    auto doublings_for = [&](double h) {
        int k = 0;
        for (double top = h0; top <= h && k < 40; top *= 2.0) ++k;
        return k;
    };
    if (!s.box.open_top() && s.dim != 1) return doublings_for(s.box.height);
    if (!(s.gravity > 0.0)) return 12;
    const double plate = 2.0 * (1.0 + s.contact.wall_restitution) * s.drive.max_speed();
    const double v = plate + b.max_speed + std::sqrt(2.0 * s.gravity * std::max(b.top, 0.0));
    const double bound = b.top + s.drive.amplitude + 8.0 * v * v / (2.0 * s.gravity) +
                         8.0 * s.max_diameter();
    return std::clamp(doublings_for(bound), 2, 12);
}

/// LAMMPS's normal and tangential coefficients of one contact kind.
struct LammpsContact {
    std::string pair_style;                 ///< the pair_style line (gran/hooke styles)
    std::string pair_coeff;                 ///< the pair_coeff line
    std::string wall_model;                 ///< fix wall/gran arguments before the wall style
};

std::string wall_model(const MdContactModel& m, const ContactCoefficients& w) {
    const bool linear = m.normal == NormalLaw::linear;
    if (linear) {
        if (!m.frictional)
            return fmt::format("hooke {} 0.0 {} 0.0 0.0 0", num(w.stiffness), num(2.0 * w.damping));
        return fmt::format("hooke/history {} {} {} {} {} {}", num(w.stiffness),
                           num(w.tangential_stiffness), num(2.0 * w.damping),
                           num(2.0 * w.tangential_damping), num(w.friction),
                           w.tangential_damping > 0.0 ? 1 : 0);
    }
    const std::string normal =
        w.damping > 0.0
            ? fmt::format("hertz {} {} damping tsuji", num(w.stiffness),
                          num(lammps_tsuji_coefficient(w.damping)))
            : fmt::format("hertz {} 0.0 damping velocity", num(w.stiffness));
    const std::string tangential =
        w.friction > 0.0 ? fmt::format("tangential mindlin {} 0.0 {}", num(w.tangential_stiffness),
                                       num(w.friction))
                         : std::string("tangential linear_nohistory 0.0 0.0");
    return "granular " + normal + " " + tangential;
}

LammpsContact lammps_contact(const MdContactModel& m, double wall_mass, double wall_radius) {
    LammpsContact out;
    const ContactCoefficients& p = m.pair;
    if (m.normal == NormalLaw::linear) {
        if (!m.frictional) {
            out.pair_style = fmt::format("pair_style      gran/hooke {} 0.0 {} 0.0 0.0 0",
                                         num(p.stiffness), num(2.0 * p.damping));
        } else {
            out.pair_style = fmt::format("pair_style      gran/hooke/history {} {} {} {} {} {}",
                                         num(p.stiffness), num(p.tangential_stiffness),
                                         num(2.0 * p.damping), num(2.0 * p.tangential_damping),
                                         num(p.friction), p.tangential_damping > 0.0 ? 1 : 0);
        }
        out.pair_coeff = "pair_coeff      * *";
    } else {
        out.pair_style = "pair_style      granular";
        const std::string normal =
            p.damping > 0.0 ? fmt::format("hertz {} {} damping tsuji", num(p.stiffness),
                                          num(lammps_tsuji_coefficient(p.damping)))
                            : fmt::format("hertz {} 0.0 damping velocity", num(p.stiffness));
        const std::string tangential =
            p.friction > 0.0 ? fmt::format("tangential mindlin {} 0.0 {}",
                                           num(p.tangential_stiffness), num(p.friction))
                             : std::string("tangential linear_nohistory 0.0 0.0");
        out.pair_coeff = "pair_coeff      * * " + normal + " " + tangential;
    }
    out.wall_model = wall_model(m, m.wall(wall_mass, wall_radius));
    return out;
}

/// The resolved configuration exported (engine "lammps").
RunConfig as_lammps(const RunConfig& config) {
    RunConfig c = config;
    c.engine = EngineKind::lammps;
    return c;
}

/// The deck's time steps: per sample and per cycle (vibrobed's MD step, samples on steps)
/// and the quarter cycle held before the plate moves (a plate in motion only).
struct DeckSteps {
    std::int64_t per_sample = 0;
    std::int64_t per_cycle = 0;
    std::int64_t hold = 0;
};
DeckSteps deck_steps(const RunConfig& lammps_config) {
    const RunConfig& c = lammps_config;
    DeckSteps d;
    d.per_sample = lammps_steps_per_sample(c, resolved_md_options(c).timestep);
    d.per_cycle = static_cast<std::int64_t>(c.run.samples_per_cycle) * d.per_sample;
    d.hold = c.scenario.drive.moving() && c.scenario.box.has_plate() ? d.per_cycle / 4 : 0;
    return d;
}

std::string data_file(const RunConfig& c, const Beads& b, const std::array<double, 6>& box) {
    const Scenario& s = c.scenario;
    std::string out = fmt::format("LAMMPS data file: initial state of a vibrobed {} scenario "
                                  "(seed {}, N = {}), written by vibrobed {}\n\n",
                                  s.dim == 3 ? "3D" : s.dim == 1 ? "1D" : "2D", s.seed,
                                  b.position.size(), version);
    out += fmt::format("{} atoms\n1 atom types\n\n", b.position.size());
    out += fmt::format("{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n\n", num(box[0]),
                       num(box[1]), num(box[2]), num(box[3]), num(box[4]), num(box[5]));
    out += "Atoms # sphere\n\n";
    for (std::size_t i = 0; i < b.position.size(); ++i) {
        const auto& r = b.position[i];
        out += fmt::format("{} 1 {} {} {} {} {}\n", i + 1, num(b.diameter[i]),
                           num(s.particles.density), num(r[0]), num(r[1]), num(r[2]));
    }
    out += "\nVelocities\n\n";
    for (std::size_t i = 0; i < b.position.size(); ++i) {
        const auto& v = b.velocity[i];
        const auto& w = b.spin[i];
        out += fmt::format("{} {} {} {} {} {} {}\n", i + 1, num(v[0]), num(v[1]), num(v[2]),
                           num(w[0]), num(w[1]), num(w[2]));
    }
    return out;
}

} // namespace

void to_json(nlohmann::json& j, const LammpsPlan& p) {
    j = {{"dim", p.dim},
         {"lammps_dimension", p.lammps_dimension},
         {"timestep", p.timestep},
         {"period", p.period},
         {"samples_per_cycle", p.samples_per_cycle},
         {"steps_per_sample", p.steps_per_sample},
         {"steps_per_cycle", p.steps_per_cycle},
         {"start_step", p.start_step},
         {"hold_steps", p.hold_steps},
         {"transient_cycles", p.transient_cycles},
         {"measure_cycles", p.measure_cycles},
         {"zero_step", p.zero_step},
         {"first_sample_step", p.first_sample_step},
         {"profile_bins", p.profile_bins},
         {"profile_initial_height", p.profile_initial_height},
         {"profile_doublings", p.profile_doublings},
         {"profile_all_phases", p.profile_all_phases},
         {"profile_cycles_per_output", p.profile_cycles_per_output},
         {"profile_moments", p.profile_moments},
         {"beads", p.beads},
         {"gravity", p.gravity},
         {"inertia_factor", p.inertia_factor},
         {"horizontal_offset", p.horizontal_offset},
         {"frame_interval", p.frame_interval},
         {"timestep_over_contact_time", p.timestep_over_contact_time}};
}

void from_json(const nlohmann::json& j, LammpsPlan& p) {
    auto get = [&](const char* k, auto& v) {
        const auto it = j.find(k);
        if (it == j.end() || (!it->is_number() && !it->is_boolean()))
            throw InputError(fmt::format("{}: plan.{}: missing or not a number",
                                         lammps_manifest_file, k));
        v = it->get<std::remove_reference_t<decltype(v)>>();
    };
    get("dim", p.dim);
    get("lammps_dimension", p.lammps_dimension);
    get("timestep", p.timestep);
    get("period", p.period);
    get("samples_per_cycle", p.samples_per_cycle);
    get("steps_per_sample", p.steps_per_sample);
    get("steps_per_cycle", p.steps_per_cycle);
    get("start_step", p.start_step);
    get("hold_steps", p.hold_steps);
    get("transient_cycles", p.transient_cycles);
    get("measure_cycles", p.measure_cycles);
    get("zero_step", p.zero_step);
    get("first_sample_step", p.first_sample_step);
    get("profile_bins", p.profile_bins);
    get("profile_initial_height", p.profile_initial_height);
    get("profile_doublings", p.profile_doublings);
    get("profile_all_phases", p.profile_all_phases);
    get("profile_cycles_per_output", p.profile_cycles_per_output);
    // Manifests of decks written before the moments have no such key: no temperatures.
    p.profile_moments = j.contains("profile_moments");
    if (p.profile_moments) get("profile_moments", p.profile_moments);
    get("beads", p.beads);
    get("gravity", p.gravity);
    get("inertia_factor", p.inertia_factor);
    get("horizontal_offset", p.horizontal_offset);
    get("frame_interval", p.frame_interval);
    get("timestep_over_contact_time", p.timestep_over_contact_time);
}

namespace {
/// LAMMPS's velocity components of vibrobed's axes 0 .. dim - 1.
std::vector<std::string> lammps_velocity_components(int dim) {
    if (dim == 1) return {"vy"};
    if (dim == 2) return {"vx", "vy"};
    return {"vx", "vy", "vz"};
}
} // namespace

std::vector<std::string> lammps_moment_files(int dim) {
    std::vector<std::string> out{"profile_m.histo"};
    for (const auto& v : lammps_velocity_components(dim)) {
        out.push_back(fmt::format("profile_m_{}.histo", v));
        out.push_back(fmt::format("profile_m_{}2.histo", v));
    }
    return out;
}

double lammps_tsuji_alpha(double e) {
    return 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * e * e * e + 27.467 * std::pow(e, 4) -
           18.022 * std::pow(e, 5) + 4.8218 * std::pow(e, 6);
}

double lammps_tsuji_coefficient(double alpha) {
    if (!(alpha > 0.0 && std::isfinite(alpha)))
        throw std::invalid_argument("lammps_tsuji_coefficient: alpha must be > 0");
    // alpha(e) decreases from +infinity (e -> -infinity) to its first root just above e = 1
    // (alpha(1) = 3e-4); bracket and bisect.
    double hi = 1.0;
    while (lammps_tsuji_alpha(hi) > 0.0) hi += 1e-4;
    double lo = 0.0;
    while (lammps_tsuji_alpha(lo) < alpha) lo = 2.0 * lo - 1.0;
    for (int it = 0; it < 200 && hi - lo > 1e-16 * (1.0 + std::abs(lo)); ++it) {
        const double mid = 0.5 * (lo + hi);
        (lammps_tsuji_alpha(mid) > alpha ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

std::vector<InputError> lammps_problems(const RunConfig& config) {
    std::vector<InputError> out;
    const Scenario& s = config.scenario;
    const ContactSpec& cs = s.contact;
    if (config.engine == EngineKind::ed) {
        out.emplace_back("engine", "\"ed\"",
                         "the LAMMPS deck is the soft-sphere (MD) model; use engine = \"md\" or "
                         "\"lammps\" (--set engine=md)");
        return out;
    }
    const bool hertz = cs.model == NormalLaw::hertz;
    // One wall stiffness per fix wall/gran: vibrobed's linear wall spring (and Hertz's from
    // contact_time) is proportional to the bead's mass.
    const bool per_bead_walls = !hertz || !cs.youngs_modulus;
    if (per_bead_walls && has_walls(s)) {
        const Beads b = initial_beads(config, 0.0);
        if (distinct(b.mass).size() > 1)
            out.emplace_back(polydispersity_key(s), polydispersity_value(s),
                             hertz ? "LAMMPS's fix wall/gran has one stiffness, and vibrobed's "
                                     "Hertz wall stiffness from contact.contact_time is "
                                     "proportional to each bead's mass (give youngs_modulus and "
                                     "poisson_ratio, or equal beads)"
                                   : "LAMMPS's fix wall/gran has one stiffness, and vibrobed's "
                                     "linear wall spring K_w,i = m_i (omega^2 + gamma_w^2) "
                                     "differs from bead to bead (equal beads only, or periodic "
                                     "sides without a plate)");
    }
    if (cs.frictional() && s.dim >= 2) {
        const double q = s.particles.inertia_factor;
        const bool ok = q == 0.4 || (s.dim == 2 && q == 0.5);
        if (!ok)
            out.emplace_back("particles.inertia_factor", value_text(q),
                             s.dim == 2 ? "LAMMPS's fix nve/sphere integrates spheres "
                                          "(I = 2/5 m r^2) or, with its disc option, discs "
                                          "(1/2 m r^2): 0.4 or 0.5 with friction"
                                        : "LAMMPS's fix nve/sphere integrates spheres "
                                          "(I = 2/5 m r^2): 0.4 with friction");
    }
    if (hertz && cs.frictional() && cs.tangential_damping_value() > 0.0)
        out.emplace_back("contact.tangential_damping", value_text(cs.tangential_damping_value()),
                         "LAMMPS's pair granular scales the tangential damping with the normal "
                         "(Tsuji) damping, not -gamma_t m_ij g_t; 0 with model = \"hertz\"");
    // The deck is one `run` (a second would convert the Tsuji coefficients again, see
    // lammps.md), and LAMMPS reads its step count as an int.
    {
        const DeckSteps d = deck_steps(as_lammps(config));
        const double cycles = static_cast<double>(config.run.transient_cycles) +
                              static_cast<double>(config.run.measure_cycles);
        const double steps = static_cast<double>(d.hold) + cycles * static_cast<double>(d.per_cycle);
        constexpr double kMaxRunSteps = 2147483647.0;
        if (steps > kMaxRunSteps)
            out.emplace_back(
                "run.measure_cycles", value_text(static_cast<double>(config.run.measure_cycles)),
                fmt::format("with run.transient_cycles = {} the LAMMPS deck is one run of {:.4g} "
                            "steps ({} per cycle), beyond LAMMPS's limit of 2147483647 steps per "
                            "run command: at most {} cycles in all",
                            config.run.transient_cycles, steps, d.per_cycle,
                            static_cast<std::int64_t>((kMaxRunSteps - static_cast<double>(d.hold)) /
                                                      static_cast<double>(d.per_cycle))));
    }
    return out;
}

void check_lammps_export(const RunConfig& config) {
    const auto problems = lammps_problems(config);
    if (!problems.empty()) throw problems.front();
}

LammpsDeck make_lammps_deck(const RunConfig& original) {
    original.scenario.validate();
    check_lammps_export(original);
    const RunConfig c = as_lammps(original);
    const Scenario& s = c.scenario;
    const Box& box = s.box;
    const int dim = s.dim;
    const char* up = vertical_axis(dim);
    const MdContactModel model = make_md_contact_model(s);

    LammpsDeck deck;
    LammpsPlan& p = deck.plan;
    p.dim = dim;
    p.lammps_dimension = dim == 3 ? 3 : 2;
    p.horizontal_offset = dim == 3 && box.cylinder() ? box.axis() : 0.0;
    const Beads beads = initial_beads(c, p.horizontal_offset);
    p.beads = static_cast<std::int64_t>(beads.position.size());
    p.gravity = s.gravity;
    p.inertia_factor = s.particles.inertia_factor;

    // Time stepping: vibrobed's MD step, samples on steps, a quarter cycle on a step.
    DerivedParameters derived = derived_parameters(c);
    const MdOptions md = resolved_md_options(c);
    const DeckSteps steps = deck_steps(c);
    p.period = c.period();
    p.samples_per_cycle = static_cast<std::int64_t>(c.run.samples_per_cycle);
    p.steps_per_sample = steps.per_sample;
    p.steps_per_cycle = steps.per_cycle;
    p.timestep = p.period / static_cast<double>(p.steps_per_cycle);
    const bool moving = s.drive.moving() && box.has_plate();
    p.hold_steps = steps.hold;
    p.transient_cycles = static_cast<std::int64_t>(c.run.transient_cycles);
    p.measure_cycles = static_cast<std::int64_t>(c.run.measure_cycles);
    if (derived.md) {
        const double tc_min = derived.md->timestep / derived.md->timestep_over_contact_time;
        derived.md->timestep = p.timestep;
        derived.md->timestep_over_contact_time = p.timestep / tc_min;
        derived.md->steps_per_cycle = p.steps_per_cycle;
        p.timestep_over_contact_time = p.timestep / tc_min;
    }

    // The profile: vibrobed's bins and initial range (sampler), K doublings in LAMMPS.
    const SamplingPlan sp = sampling_plan(c);
    p.profile_bins = static_cast<std::int64_t>(sp.profile_bins + sp.profile_bins % 2);
    p.profile_initial_height = sp.profile_initial_height;
    p.profile_all_phases = sp.profile_all_phases;
    p.profile_doublings = profile_doublings(c, p.profile_initial_height, beads);
    const std::int64_t per_cycle = p.profile_all_phases ? p.samples_per_cycle : 1;
    p.profile_cycles_per_output =
        profile_cycles_per_output(p.measure_cycles, p.beads, per_cycle, p.steps_per_cycle);
    p.profile_moments = true;
    p.frame_interval = static_cast<std::int64_t>(c.output.snapshot_interval);

    // Step numbers: the first sample s0 = start + hold + transient cycles must satisfy
    // s0 = r (mod C cycles), r = one cycle (phase-zero profile) or one sample interval (all
    // phases), so that fix ave/histo's windows are exactly the profile's samples; s0 is then
    // a multiple of the sample interval, as fix ave/time needs.
    const std::int64_t window = p.profile_cycles_per_output * p.steps_per_cycle;
    const std::int64_t r = p.profile_all_phases ? p.steps_per_sample : p.steps_per_cycle;
    const std::int64_t before = p.hold_steps + p.transient_cycles * p.steps_per_cycle;
    p.start_step = ((r - before) % window + window) % window;
    p.zero_step = p.start_step + p.hold_steps;
    p.first_sample_step = p.start_step + before;

    // The box: horizontal extent of the container, the plate's lowest point below.
    const double dmax = *std::max_element(beads.diameter.begin(), beads.diameter.end());
    const double skin = md.skin > 0.0 ? md.skin : 0.5 * s.particles.diameter;
    std::array<double, 6> b{};
    std::string bx = "f", by = "f", bz = "p";
    if (dim == 1) {
        const double half = 2.0 * dmax + skin;
        b[0] = -half;
        b[1] = half;
    } else if (box.cylinder()) {
        b[0] = -box.radius;
        b[1] = box.radius;
        b[2] = -box.radius;
        b[3] = box.radius;
    } else {
        b[0] = 0.0;
        b[1] = box.extent(0);
        if (box.periodic_sides()) bx = "p";
        if (dim == 3) {
            b[2] = 0.0;
            b[3] = box.extent(1);
            by = bx;
        }
    }
    const int v0 = dim == 3 ? 4 : 2; // index of the vertical lower bound in b
    std::string bv;
    if (box.periodic_vertical()) {
        b[v0] = 0.0;
        b[v0 + 1] = box.height;
        bv = "p";
    } else {
        b[v0] = (box.has_plate() ? -s.drive.amplitude : 0.0) - 2.0 * dmax;
        if (box.has_lid()) {
            b[v0 + 1] = box.height + dmax;
            bv = "f";
        } else {
            b[v0 + 1] = std::max(beads.top + dmax, b[v0] + 4.0 * dmax);
            bv = "fm";
        }
    }
    if (dim != 3) {
        b[4] = -0.5 * dmax;
        b[5] = 0.5 * dmax;
        by = bv;
    } else {
        bz = bv;
    }
    deck.data = data_file(c, beads, b);

    // Contact coefficients; the walls' from the (single) bead mass.
    const LammpsContact lc = lammps_contact(model, beads.mass.front(), 0.5 * beads.diameter.front());
    const double total_mass = [&] {
        double m = 0.0;
        for (double mi : beads.mass) m += mi;
        return m;
    }();

    // ---- in.lammps ----
    std::string in;
    auto line = [&](const std::string& text) { in += text + "\n"; };
    line(fmt::format("# LAMMPS input deck written by vibrobed {} (vibrobed export lammps).", version));
    line("# It runs the scenario's soft-sphere model as vibrobed's MD engine would: run it from");
    line("# this directory (lmp -in in.lammps, or mpirun -np N lmp -in in.lammps), then");
    line("# `vibrobed import lammps DIR` turns samples.txt, profile.histo and final.dump into");
    line("# vibrobed's summary.json, profile.csv and timeseries.csv. docs/lammps.md explains");
    line("# every mapping. Units SI.");
    if (dim == 2) line("# vibrobed's (x, z) plane is LAMMPS's (x, y); its 2D spin is omega_z.");
    if (dim == 1) line("# vibrobed's 1D column is LAMMPS's 2D y axis at x = 0.");
    if (p.horizontal_offset != 0.0)
        line(fmt::format("# LAMMPS's x, y are vibrobed's minus R = {} m (the cylinder's axis "
                         "at the origin).",
                         num(p.horizontal_offset)));
    line("");
    line("units           si");
    line(fmt::format("dimension       {}", p.lammps_dimension));
    line("atom_style      sphere");
    line("atom_modify     map array");
    line(fmt::format("boundary        {} {} {}", bx, by, bz));
    line("newton          off");
    line("comm_modify     vel yes");
    line(fmt::format("read_data       {}", lammps_data_file));
    line("");
    line("# LAMMPS makes the masses rho_s (4/3) pi r^3 from the data file's density, also in 2D,");
    line("# as vibrobed (spheres moving in a plane); checked in total.");
    line(fmt::format("variable        vb_mass_error equal abs(mass(all)/{}-1.0)", num(total_mass)));
    line("if \"${vb_mass_error} > 1e-9\" then \"print 'vibrobed: ERROR: bead masses differ "
         "from vibrobed (total ${vb_mass_error})'\" \"quit 3\"");
    line("");
    if (model.normal == NormalLaw::linear) {
        line("# Linear spring-dashpot (Eqs. 1-2): LAMMPS F = Kn delta - m_eff gamma_n v_n with");
        line("# m_eff = m_red, so Kn = K and gamma_n = 2 gamma (vibrobed: -gamma m_ij v_n, "
             "m_ij = 2 m_red).");
        if (model.frictional)
            line("# Tangential: Kt = k_t, gamma_t(LAMMPS) = 2 gamma_t (vibrobed: -gamma_t m_ij "
                 "g_t), xmu = mu.");
    } else {
        line("# Hertz with Tsuji's damping: F = kn sqrt(R* delta) delta - alpha sqrt(m_eff kn");
        line("# sqrt(R* delta)) v_n with kn = (4/3) E*; the Tsuji coefficient is the e whose");
        line(fmt::format("# LAMMPS alpha(e) is vibrobed's alpha = {} (docs/lammps.md).",
                         num(model.pair.damping)));
        if (model.frictional)
            line("# Mindlin's tangential spring kt sqrt(R* delta) with kt = 8 G*.");
    }
    line(lc.pair_style);
    line(lc.pair_coeff);
    line(fmt::format("neighbor        {} bin", num(skin)));
    line("neigh_modify    delay 0 every 1 check yes");
    line(fmt::format("timestep        {}", num(p.timestep)));
    line(fmt::format("reset_timestep  {}", p.start_step));
    line("");
    line("# Walls and the plate: infinite-mass partners with their own coefficients, the same "
         "law.");
    if (model.normal == NormalLaw::linear)
        line(fmt::format("# K_w = m (omega^2 + gamma_w^2) = {} N/m, gamma_n = 2 gamma_w = {} 1/s.",
                         num(model.wall(beads.mass.front(), 0.5 * beads.diameter.front()).stiffness),
                         num(2.0 * model.wall_damping)));
    if (box.has_plate()) {
        if (moving) {
            line("# wiggle moves the plate as lo + A (1 - cos(omega t')), t' from this step: with");
            line("# lo = -A0 that is A0 sin(omega t), t = t' - T/4. The beads wait a quarter cycle,");
            line(fmt::format("# so that vibrobed's t = 0 is LAMMPS step {}.", p.zero_step));
            line(fmt::format("fix             vb_plate all wall/gran {} {}plane {} NULL wiggle {} {} {}",
                             lc.wall_model, up, num(-s.drive.amplitude), up,
                             num(s.drive.amplitude), num(p.period)));
        } else {
            line(fmt::format("fix             vb_plate all wall/gran {} {}plane 0.0 NULL",
                             lc.wall_model, up));
        }
    }
    if (dim >= 2 && box.cylinder()) {
        line(fmt::format("fix             vb_wall all wall/gran {} zcylinder {}", lc.wall_model,
                         num(box.radius)));
    } else if (dim >= 2 && !box.periodic_sides()) {
        line(fmt::format("fix             vb_wall_x all wall/gran {} xplane 0.0 {}", lc.wall_model,
                         num(box.extent(0))));
        if (dim == 3)
            line(fmt::format("fix             vb_wall_y all wall/gran {} yplane 0.0 {}",
                             lc.wall_model, num(box.extent(1))));
    }
    if (box.has_lid())
        line(fmt::format("fix             vb_lid all wall/gran {} {}plane NULL {}", lc.wall_model,
                         up, num(box.height)));
    line("");
    line("# What vibrobed's observables need, per sample (fix ave/time below).");
    // Heights as vibrobed measures them. Along a periodic vertical axis LAMMPS moves an atom
    // back into the box only when it rebuilds its neighbour lists, so in between an atom
    // may sit up to half the skin outside [0, H); vibrobed's observables see every bead in
    // the primary cell, so the deck wraps the height itself.
    std::string height = up;
    if (box.periodic_vertical()) {
        line(fmt::format("variable        vb_up atom {0}-{1}*floor({0}/{1})", up, num(box.height)));
        height = "v_vb_up";
    }
    line(fmt::format("compute         vb_h all reduce ave {}", height));
    line(fmt::format("compute         vb_hmax all reduce max {}", height));
    line("compute         vb_ke all ke");
    line(fmt::format("variable        vb_pe atom mass*{}*{}", num(s.gravity), height));
    line("compute         vb_pe all reduce sum v_vb_pe");
    line("variable        vb_v2 atom vx*vx+vy*vy+vz*vz");
    line("compute         vb_v2 all reduce ave v_vb_v2");
    line("variable        vb_vcmx equal vcm(all,x)");
    line("variable        vb_vcmy equal vcm(all,y)");
    line("variable        vb_vcmz equal vcm(all,z)");
    line("variable        vb_tr atom mass*((vx-v_vb_vcmx)^2+(vy-v_vb_vcmy)^2+(vz-v_vb_vcmz)^2)");
    line("compute         vb_tr all reduce ave v_vb_tr");
    line("compute         vb_w all property/atom omegax omegay omegaz radius");
    line("variable        vb_w2 atom c_vb_w[1]^2+c_vb_w[2]^2+c_vb_w[3]^2");
    line(fmt::format("variable        vb_iw2 atom {}*mass*c_vb_w[4]^2*v_vb_w2", num(p.inertia_factor)));
    line("compute         vb_rot all reduce ave v_vb_iw2 c_vb_w[3] v_vb_w2");
    line("thermo_style    custom step time c_vb_h c_vb_ke");
    line("thermo_modify   norm no lost error flush yes");
    line(fmt::format("thermo          {}", std::max<std::int64_t>(1, 10 * p.steps_per_cycle)));
    line("");
    // One `run` from the first step to the last. Between runs LAMMPS initialises every fix
    // again, and the LAMMPS that Debian 12 ships (29 Sep 2021, update 2) then converts a
    // `fix wall/gran granular ... damping tsuji` coefficient e into Tsuji's alpha(e) once
    // more each time (a wall restitution of 0.96 becomes 0.15, then 1.04, then 0.08 in
    // successive runs), so a deck of several runs gave Hertz beds walls of the wrong
    // restitution. The quarter cycle
    // the beads wait and the transient are therefore part of the same run: the integrator
    // acts on the group of beads released at vibrobed's t = 0, and the outputs start with
    // the measurement (the import skips what the fixes write before it).
    line("# vibrobed's t = 0: integrate (velocity Verlet), gravity along -z.");
    const bool disc = model.frictional && dim == 2 && s.particles.inertia_factor == 0.5;
    if (p.hold_steps > 0) {
        line("# The plate rises from -A0 to 0 while the beads wait: they are integrated from");
        line(fmt::format("# step {} on (LAMMPS updates a dynamic group between the two half steps of "
                         "velocity Verlet,", p.zero_step));
        line("# so the beads start half a step, 1/2 t_MD, before vibrobed's t = 0).");
        // The group is re-evaluated every `release` steps, a divisor of the release step so
        // that one update falls on it (updated every step, the group doubled the time of a
        // one-bead run).
        const std::int64_t release = std::gcd(p.zero_step, p.steps_per_sample);
        line(fmt::format("variable        vb_released atom step>={}", p.zero_step));
        line(fmt::format("group           vb_moving dynamic all var vb_released every {}", release));
        line(fmt::format("fix             vb_nve vb_moving nve/sphere{}", disc ? " disc" : ""));
    } else {
        line(fmt::format("fix             vb_nve all nve/sphere{}", disc ? " disc" : ""));
    }
    if (s.gravity > 0.0)
        line(fmt::format("fix             vb_gravity all gravity {} vector {}", num(s.gravity),
                         dim == 3 ? "0 0 -1" : "0 -1 0"));
    if (dim != 3) line("fix             vb_2d all enforce2d");
    line("");
    line(fmt::format("# Transient: {} cycles; measurement: {} cycles, {} samples per cycle (every "
                     "{} steps from step {}).",
                     p.transient_cycles, p.measure_cycles, p.samples_per_cycle, p.steps_per_sample,
                     p.first_sample_step));
    line("# samples.txt columns: step, h_cm [m], E_kin [J], E_pot [J], <v^2> [m^2/s^2],");
    line("# <m |v - v_cm|^2> [J], <I w^2> [J], <w_z> [1/s], <|w|^2> [1/s^2], max height [m].");
    line(fmt::format("# (Rows before step {} belong to the transient; the import skips them.)",
                     p.first_sample_step));
    line(fmt::format("fix             vb_samples all ave/time {} 1 {} c_vb_h c_vb_ke c_vb_pe "
                     "c_vb_v2 c_vb_tr c_vb_rot[1] c_vb_rot[2] c_vb_rot[3] c_vb_hmax file {} "
                     "format \" %.17g\"",
                     p.steps_per_sample, p.steps_per_sample, lammps_samples_file));
    const std::int64_t hbins = p.profile_bins << p.profile_doublings;
    const double hhi = std::ldexp(p.profile_initial_height, p.profile_doublings);
    const std::int64_t every = p.profile_all_phases ? p.steps_per_sample : p.steps_per_cycle;
    const std::int64_t repeat = p.profile_cycles_per_output * (p.profile_all_phases ? p.samples_per_cycle : 1);
    line(fmt::format("# The height profile at {} as a histogram of {} bins over [0, {}) m,",
                     p.profile_all_phases ? "every sample" : "phase zero", hbins, num(hhi)));
    line(fmt::format("# summed over {} cycle(s) per output (outputs before step {} are the "
                     "transient's).",
                     p.profile_cycles_per_output, p.first_sample_step));
    line(fmt::format("fix             vb_profile all ave/histo {} {} {} 0.0 {} {} {} mode vector "
                     "ave one beyond ignore file {}",
                     every, repeat, window, num(hhi), hbins, height, lammps_profile_file));
    // The temperature profile: the same histogram weighted by m, m v_a and m v_a^2.
    line("# The same bins weighted by m, m v and m v^2 per velocity component (the temperature");
    line("# profile; LAMMPS prints these sums to 6 significant digits).");
    {
        const auto files = lammps_moment_files(p.dim);
        std::vector<std::string> weights{"mass"};
        for (const auto& v : lammps_velocity_components(p.dim)) {
            weights.push_back(fmt::format("mass*{}", v));
            weights.push_back(fmt::format("mass*{0}*{0}", v));
        }
        for (std::size_t k = 0; k < files.size(); ++k) {
            line(fmt::format("variable        vb_moment{} atom {}", k, weights[k]));
            line(fmt::format("fix             vb_moment{} all ave/histo/weight {} {} {} 0.0 {} {} "
                             "{} v_vb_moment{} mode vector ave one beyond ignore file {}",
                             k, every, repeat, window, num(hhi), hbins, height, k, files[k]));
        }
    }
    if (p.frame_interval > 0) {
        const std::int64_t f = p.frame_interval * p.steps_per_cycle;
        line(fmt::format("# Frames at phase zero every {} measured cycles (LAMMPS dump format).",
                         p.frame_interval));
        const bool now = p.first_sample_step == p.start_step;
        // The first frame is the first sample's (k <= 0 in the transient).
        line(fmt::format("variable        vb_frame_k equal floor((step-{})/{})+1", p.first_sample_step, f));
        line(fmt::format("variable        vb_next_frame equal {}+{}*v_vb_frame_k*(v_vb_frame_k>0)",
                         p.first_sample_step, f));
        line(fmt::format("dump            vb_frames all custom 1 {} id x y z vx vy vz omegax "
                         "omegay omegaz radius",
                         lammps_frames_file));
        line(fmt::format("dump_modify     vb_frames every v_vb_next_frame first {} sort id format "
                         "float %.17g",
                         now ? "yes" : "no"));
    }
    line(fmt::format("run             {}",
                     p.hold_steps + (p.transient_cycles + p.measure_cycles) * p.steps_per_cycle));
    line("");
    line(fmt::format("write_dump      all custom {} id x y z vx vy vz omegax omegay omegaz radius "
                     "mass modify sort id format float %.17g",
                     lammps_final_file));
    line("print           \"vibrobed: run complete\"");
    deck.input = std::move(in);

    deck.manifest = {{"format", 1},
                     {"vibrobed_version", version},
                     {"engine", "lammps"},
                     {"scenario", resolved_json(c)},
                     {"derived", derived},
                     {"plan", p}};
    if (c.initial_file) {
        deck.initial_state_path = s.particles.initial_file;
        deck.initial_state_digest = c.initial_file->digest;
        deck.manifest["initial_state"] = lammps_state_file;
    }
    return deck;
}

void write_lammps_deck(const LammpsDeck& deck, const std::string& dir) {
    create_directories_durably(dir);
    const std::filesystem::path d(dir);
    if (!deck.initial_state_path.empty()) {
        // The state CSV as it was read (its digest is part of the run's identity): copied
        // byte for byte, and checked, so that the file may change or go once exported.
        const std::string text =
            read_text_file(deck.initial_state_path, "particles.initial", max_state_csv_bytes);
        if (fmt::format("{:016x}", fnv1a64(text)) != deck.initial_state_digest)
            throw InputError("particles.initial", "\"" + deck.initial_state_path + "\"",
                             "the file changed after it was read; export again");
        write_file_atomic((d / lammps_state_file).string(), text);
    }
    write_file_atomic((d / lammps_data_file).string(), deck.data);
    write_file_atomic((d / lammps_manifest_file).string(), deck.manifest.dump(2) + "\n");
    write_file_atomic((d / lammps_input_file).string(), deck.input);
}

} // namespace vibrobed

#include "vibrobed/io/summary.hpp"

#include "vibrobed/core/error.hpp"

#include <cmath>
#include <fmt/format.h>

namespace vibrobed {
namespace {

using nlohmann::json;

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

/// Reads fields of one JSON object, naming the object's path in errors.
class Fields {
  public:
    Fields(const json& j, std::string where) : j_(j), where_(std::move(where)) {
        if (!j_.is_object()) throw InputError(fmt::format("{}: must be a JSON object", where_));
    }
    [[nodiscard]] bool has(const char* k) const { return j_.contains(k); }
    [[nodiscard]] double number(const char* k) const {
        const auto it = j_.find(k);
        if (it == j_.end() || !it->is_number())
            throw InputError(fmt::format("{}.{}: missing or not a number", where_, k));
        return it->get<double>();
    }
    /// null or absent: unknown.
    [[nodiscard]] std::optional<double> optional(const char* k) const {
        const auto it = j_.find(k);
        if (it == j_.end() || it->is_null()) return std::nullopt;
        if (!it->is_number())
            throw InputError(fmt::format("{}.{}: must be a number or null", where_, k));
        return it->get<double>();
    }
    template <class Int> [[nodiscard]] Int integer(const char* k) const {
        const auto it = j_.find(k);
        if (it == j_.end() || !it->is_number_integer())
            throw InputError(fmt::format("{}.{}: missing or not an integer", where_, k));
        return it->get<Int>();
    }
    [[nodiscard]] const json& object(const char* k) const {
        const auto it = j_.find(k);
        if (it == j_.end() || !it->is_object())
            throw InputError(fmt::format("{}.{}: missing or not an object", where_, k));
        return *it;
    }
    [[nodiscard]] std::string string(const char* k) const {
        const auto it = j_.find(k);
        if (it == j_.end() || !it->is_string())
            throw InputError(fmt::format("{}.{}: missing or not a string", where_, k));
        return it->get<std::string>();
    }
    [[nodiscard]] std::string path(const char* k) const { return where_ + "." + k; }

  private:
    const json& j_;
    std::string where_;
};

/// The counts as an object, or null when unknown (LAMMPS).
json collisions_json(const std::optional<CollisionCounts>& c, bool with_total) {
    if (!c) return nullptr;
    json j = {{"pair", c->pair}, {"wall", c->wall}, {"plate", c->plate}};
    if (with_total) j["total"] = c->total();
    return j;
}

/// The counts of field k of f: an object, or null (unknown).
std::optional<CollisionCounts> collisions_of(const Fields& f, const json& j, const char* k) {
    const auto it = j.find(k);
    if (it != j.end() && it->is_null()) return std::nullopt;
    const Fields c(f.object(k), f.path(k));
    return CollisionCounts{c.integer<std::uint64_t>("pair"), c.integer<std::uint64_t>("wall"),
                           c.integer<std::uint64_t>("plate")};
}

constexpr const char* diagnostics_fixed_fields[] = {"collisions_total_run", "transient_max_overlap",
                                                    "profile_outside_fraction"};

} // namespace

void to_json(json& j, const Observables& o) {
    j = json::object();
    j["h_cm_phase0"] = o.h_cm_phase0;
    j["h_cm_phase0_error"] = optional_number(o.h_cm_phase0_error);
    j["h_cm_mean"] = o.h_cm_mean;
    j["h_cm_mean_error"] = optional_number(o.h_cm_mean_error);
    j["h_cm0"] = o.h_cm0;
    j["delta_h"] = o.delta_h;
    j["delta_h_error"] = optional_number(o.delta_h_error);
    j["delta_h_mean"] = o.delta_h_mean;
    j["n_b"] = o.n_b;
    j["X"] = o.X;
    j["A0_omega"] = o.A0_omega;
    j["alpha"] = o.alpha;
    j["t_ev"] = optional_number(o.t_ev);
    j["sigma"] = optional_number(o.sigma);
    j["sigma_paper_estimate"] = optional_number(o.sigma_paper_estimate);
    j["max_overlap"] = optional_number(o.max_overlap);
    j["max_overlap_over_d"] = optional_number(o.max_overlap_over_d);
    j["kinetic_energy"] = o.kinetic_energy;
    j["potential_energy"] = o.potential_energy;
    j["elastic_energy"] = optional_number(o.elastic_energy);
    j["mean_square_speed"] = o.mean_square_speed;
    j["rotational_energy"] = o.rotational_energy;
    j["translational_temperature"] = o.translational_temperature;
    j["rotational_temperature"] = o.rotational_temperature;
    j["temperature_ratio"] = optional_number(o.temperature_ratio);
    j["mean_spin"] = o.mean_spin;
    j["spin_rms"] = o.spin_rms;
    j["collisions"] = collisions_json(o.collisions, true);
    j["measured_time"] = o.measured_time;
    j["samples"] = o.samples;
}

void from_json(const json& j, Observables& o) {
    const Fields f(j, "summary");
    o.h_cm_phase0 = f.number("h_cm_phase0");
    o.h_cm_phase0_error = f.optional("h_cm_phase0_error");
    o.h_cm_mean = f.number("h_cm_mean");
    o.h_cm_mean_error = f.optional("h_cm_mean_error");
    o.h_cm0 = f.number("h_cm0");
    o.delta_h = f.number("delta_h");
    o.delta_h_error = f.optional("delta_h_error");
    o.delta_h_mean = f.number("delta_h_mean");
    o.n_b = f.number("n_b");
    o.X = f.number("X");
    o.A0_omega = f.number("A0_omega");
    o.alpha = f.number("alpha");
    o.t_ev = f.optional("t_ev");
    o.sigma = f.optional("sigma");
    o.sigma_paper_estimate = f.optional("sigma_paper_estimate");
    o.max_overlap = f.optional("max_overlap");
    o.max_overlap_over_d = f.optional("max_overlap_over_d");
    o.kinetic_energy = f.number("kinetic_energy");
    o.potential_energy = f.number("potential_energy");
    o.elastic_energy = f.optional("elastic_energy");
    o.mean_square_speed = f.number("mean_square_speed");
    // Absent from the summaries of versions before rotation was tracked: zero, unknown ratio.
    auto number_or_zero = [&](const char* k) { return f.has(k) ? f.number(k) : 0.0; };
    o.rotational_energy = number_or_zero("rotational_energy");
    o.translational_temperature = number_or_zero("translational_temperature");
    o.rotational_temperature = number_or_zero("rotational_temperature");
    o.temperature_ratio = f.has("temperature_ratio") ? f.optional("temperature_ratio") : std::nullopt;
    o.mean_spin = number_or_zero("mean_spin");
    o.spin_rms = number_or_zero("spin_rms");
    o.collisions = collisions_of(f, j, "collisions");
    o.measured_time = f.number("measured_time");
    o.samples = f.integer<std::uint64_t>("samples");
}

void to_json(json& j, const DerivedParameters& d) {
    j = json::object();
    j["bead_mass"] = d.bead_mass;
    j["restitution"] = d.restitution;
    j["wall_restitution"] = d.wall_restitution;
    j["contact_time"] = d.contact_time;
    if (const auto& s = d.spring) {
        j["stiffness_per_mass"] = s->stiffness_per_mass;
        j["stiffness"] = s->stiffness;
        j["damping"] = s->damping;
        j["wall_stiffness_per_mass"] = s->wall_stiffness_per_mass;
        j["wall_damping"] = s->wall_damping;
        j["max_overlap_at_1mps"] = s->max_overlap_at_1mps;
        j["min_contact_time"] = s->min_contact_time;
    }
    if (const auto& h = d.hertz) {
        j["contact_model"] = "hertz";
        j["hertz_stiffness"] = h->stiffness;
        j["effective_youngs_modulus"] = h->effective_youngs_modulus;
        j["tsuji_damping"] = h->damping;
        j["wall_tsuji_damping"] = h->wall_damping;
        j["reference_speed"] = h->reference_speed;
        j["contact_time_at_reference_speed"] = h->contact_time_at_reference_speed;
        j["max_overlap_at_reference_speed"] = h->max_overlap_at_reference_speed;
        j["speed_bound"] = h->speed_bound;
        j["min_contact_time"] = h->min_contact_time;
    }
    if (const auto& fr = d.friction) {
        j["friction"] = fr->friction;
        j["wall_friction"] = fr->wall_friction;
        j["tangential_stiffness"] = fr->tangential_stiffness;
        j["tangential_damping"] = fr->tangential_damping;
        j["inertia_factor"] = fr->inertia_factor;
    }
    j["period"] = d.period;
    j["angular_frequency"] = d.angular_frequency;
    j["amplitude"] = d.amplitude;
    j["frequency"] = d.frequency;
    j["alpha"] = d.alpha;
    j["A0_omega"] = d.A0_omega;
    j["n_b"] = d.n_b;
    j["h_cm0"] = d.h_cm0;
    j["X"] = d.X;
    j["sample_interval"] = d.sample_interval;
    if (const auto& m = d.md) {
        j["timestep"] = m->timestep;
        j["timestep_over_contact_time"] = m->timestep_over_contact_time;
        j["steps_per_cycle"] = m->steps_per_cycle;
        j["skin"] = m->skin;
    }
}

void from_json(const json& j, DerivedParameters& d) {
    const Fields f(j, "summary.derived");
    d.bead_mass = f.number("bead_mass");
    d.restitution = f.number("restitution");
    d.wall_restitution = f.number("wall_restitution");
    d.contact_time = f.number("contact_time");
    d.spring.reset();
    if (f.has("stiffness_per_mass"))
        d.spring = SpringParameters{f.number("stiffness_per_mass"),      f.number("stiffness"),
                                    f.number("damping"),                 f.number("wall_stiffness_per_mass"),
                                    f.number("wall_damping"),            f.number("max_overlap_at_1mps"),
                                    f.number("min_contact_time")};
    d.hertz.reset();
    if (f.has("hertz_stiffness"))
        d.hertz = HertzParameters{f.number("hertz_stiffness"),
                                  f.number("effective_youngs_modulus"),
                                  f.number("tsuji_damping"),
                                  f.number("wall_tsuji_damping"),
                                  f.number("reference_speed"),
                                  f.number("contact_time_at_reference_speed"),
                                  f.number("max_overlap_at_reference_speed"),
                                  f.number("speed_bound"),
                                  f.number("min_contact_time")};
    d.friction.reset();
    if (f.has("friction"))
        d.friction = FrictionParameters{f.number("friction"), f.number("wall_friction"),
                                        f.number("tangential_stiffness"),
                                        f.number("tangential_damping"), f.number("inertia_factor")};
    d.period = f.number("period");
    d.angular_frequency = f.number("angular_frequency");
    d.amplitude = f.number("amplitude");
    d.frequency = f.number("frequency");
    d.alpha = f.number("alpha");
    d.A0_omega = f.number("A0_omega");
    d.n_b = f.number("n_b");
    d.h_cm0 = f.number("h_cm0");
    d.X = f.number("X");
    d.sample_interval = f.number("sample_interval");
    d.md.reset();
    if (f.has("timestep"))
        d.md = MdStepping{f.number("timestep"), f.number("timestep_over_contact_time"),
                          f.integer<std::int64_t>("steps_per_cycle"), f.number("skin")};
}

void to_json(json& j, const Diagnostics& d) {
    j = json::object();
    for (const auto& [k, v] : d.counters) j[k] = v;
    j["collisions_total_run"] = collisions_json(d.collisions_total_run, false);
    j["transient_max_overlap"] = optional_number(d.transient_max_overlap);
    j["profile_outside_fraction"] = d.profile_outside_fraction;
}

void from_json(const json& j, Diagnostics& d) {
    const Fields f(j, "summary.diagnostics");
    d.collisions_total_run = collisions_of(f, j, "collisions_total_run");
    d.transient_max_overlap = f.optional("transient_max_overlap");
    d.profile_outside_fraction = f.number("profile_outside_fraction");
    // Every other field is one of the engine's counters.
    d.counters.clear();
    for (const auto& [k, v] : j.items()) {
        bool fixed = false;
        for (const char* name : diagnostics_fixed_fields) fixed = fixed || k == name;
        if (fixed) continue;
        if (!v.is_number())
            throw InputError(fmt::format("summary.diagnostics.{}: must be a number", k));
        d.counters.emplace_back(k, v.get<double>());
    }
}

void to_json(json& j, const Summary& s) {
    j = s.observables;
    j["engine"] = engine_name(s.engine);
    j["version"] = s.version;
    j["scenario"] = s.scenario;
    if (!s.inputs.empty()) j["inputs"] = s.inputs;
    j["derived"] = s.derived;
    j["diagnostics"] = s.diagnostics;
    j["warnings"] = s.warnings;
    j["wall_seconds"] = s.wall_seconds;
    if (s.events_per_wall_second) j["events_per_wall_second"] = *s.events_per_wall_second;
}

void from_json(const json& j, Summary& s) {
    const Fields f(j, "summary");
    s.observables = j.get<Observables>();
    const auto engine = engine_from_name(f.string("engine"));
    if (!engine) throw InputError("summary.engine: must be \"md\", \"ed\" or \"lammps\"");
    s.engine = *engine;
    s.version = f.string("version");
    s.scenario = f.object("scenario");
    const auto in = j.find("inputs");
    s.inputs = in != j.end() && in->is_object() ? *in : json::object();
    s.derived = f.object("derived").get<DerivedParameters>();
    s.diagnostics = f.object("diagnostics").get<Diagnostics>();
    s.diagnostics.engine = s.engine;
    s.warnings.clear();
    const auto w = j.find("warnings");
    if (w == j.end() || !w->is_array()) throw InputError("summary.warnings: missing or not a list");
    for (const auto& x : *w) {
        if (!x.is_string()) throw InputError("summary.warnings: must be a list of strings");
        s.warnings.push_back(x.get<std::string>());
    }
    s.wall_seconds = f.number("wall_seconds");
    s.events_per_wall_second = f.optional("events_per_wall_second");
}

json summary_to_json(const Summary& s) { return s; }

Summary summary_from_json(const json& j) { return j.get<Summary>(); }

std::vector<ParameterRow> derived_rows(const DerivedParameters& d) {
    std::vector<ParameterRow> rows = {
        {"amplitude", "A0", "m", "plate amplitude", d.amplitude},
        {"frequency", "f", "1/s", "drive frequency", d.frequency},
        {"angular_frequency", "omega", "1/s", "2 pi f", d.angular_frequency},
        {"alpha", "alpha", "1", "A0 omega^2 / g", d.alpha},
        {"A0_omega", "A0 omega", "m/s", "largest plate speed", d.A0_omega},
        {"period", "T", "s", "sampling cycle", d.period},
        {"bead_mass", "m0", "kg", "mass of a bead of diameter d0", d.bead_mass},
        {"restitution", "epsilon", "1", "bead-bead restitution", d.restitution},
        {"wall_restitution", "epsilon_w", "1", "bead-wall/plate restitution", d.wall_restitution},
        {"contact_time", "t_c", "s", "contact duration", d.contact_time},
    };
    if (const auto& s = d.spring) {
        const std::vector<ParameterRow> spring = {
            {"stiffness_per_mass", "K/m_red", "1/s^2", "omega0^2 (Eq. 5)", s->stiffness_per_mass},
            {"stiffness", "K", "N/m", "pair spring (Eq. 1)", s->stiffness},
            {"damping", "gamma", "1/s", "pair damping rate (Eq. 2)", s->damping},
            {"wall_stiffness_per_mass", "K_w/m", "1/s^2", "wall and plate spring per mass",
             s->wall_stiffness_per_mass},
            {"wall_damping", "gamma_w", "1/s", "wall and plate damping rate", s->wall_damping},
            {"max_overlap_at_1mps", "x_max", "m", "pair penetration at 1 m/s (Eq. 10)",
             s->max_overlap_at_1mps},
            {"min_contact_time", "t_c,min", "s", "shortest pair contact time", s->min_contact_time},
        };
        rows.insert(rows.end(), spring.begin(), spring.end());
    }
    if (const auto& h = d.hertz) {
        const std::vector<ParameterRow> hz = {
            {"hertz_stiffness", "k", "N/m^1.5", "(4/3) E* sqrt(R*) of two d0 beads", h->stiffness},
            {"effective_youngs_modulus", "E*", "Pa", "effective modulus of two beads",
             h->effective_youngs_modulus},
            {"tsuji_damping", "alpha_T", "1", "Tsuji damping of bead-bead contacts", h->damping},
            {"wall_tsuji_damping", "alpha_T,w", "1", "Tsuji damping of wall contacts", h->wall_damping},
            {"reference_speed", "v_ref", "m/s", "contact.reference_speed", h->reference_speed},
            {"contact_time_at_reference_speed", "t_c(v_ref)", "s",
             "d0-d0 contact time at the reference speed",
             h->contact_time_at_reference_speed},
            {"max_overlap_at_reference_speed", "x_max(v_ref)", "m",
             "d0-d0 penetration at the reference speed",
             h->max_overlap_at_reference_speed},
            {"speed_bound", "v_max", "m/s", "largest impact speed allowed for in the time step",
             h->speed_bound},
            {"min_contact_time", "t_c,min", "s", "shortest contact time at v_max",
             h->min_contact_time},
        };
        rows.insert(rows.end(), hz.begin(), hz.end());
    }
    if (const auto& fr = d.friction) {
        const std::vector<ParameterRow> fx = {
            {"friction", "mu", "1", "bead-bead Coulomb coefficient", fr->friction},
            {"wall_friction", "mu_w", "1", "bead-wall/plate Coulomb coefficient", fr->wall_friction},
            {"tangential_stiffness", "k_t", d.hertz ? "Pa" : "N/m",
             d.hertz ? "8 G* (Mindlin: k_t = 8 G* sqrt(R* delta))" : "tangential spring",
             fr->tangential_stiffness},
            {"tangential_damping", "gamma_t", "1/s", "tangential damping rate",
             fr->tangential_damping},
            {"inertia_factor", "q", "1", "I = q m r^2", fr->inertia_factor},
        };
        rows.insert(rows.end(), fx.begin(), fx.end());
    }
    const std::vector<ParameterRow> bed = {
        {"n_b", "n_b", "1", "beads per layer", d.n_b},
        {"h_cm0", "h_cm0", "m", "resting centre of mass (2D Eq. 14, 1D N d0/2, 3D layers)",
         d.h_cm0},
        {"X", "X", "1", "(N/n_b)(1 - epsilon)", d.X},
        {"sample_interval", "T/S", "s", "time between samples", d.sample_interval},
    };
    rows.insert(rows.end(), bed.begin(), bed.end());
    if (const auto& m = d.md) {
        const std::vector<ParameterRow> md = {
            {"timestep", "t_MD", "s", "MD time step", m->timestep},
            {"timestep_over_contact_time", "t_MD/t_c", "1", "paper: below 1/40",
             m->timestep_over_contact_time},
            {"steps_per_cycle", "T/t_MD", "1", "time steps per cycle",
             static_cast<double>(m->steps_per_cycle), true},
            {"skin", "skin", "m", "Verlet-list skin", m->skin},
        };
        rows.insert(rows.end(), md.begin(), md.end());
    }
    return rows;
}

std::string format_quantity(double v, bool integer) {
    if (integer && std::isfinite(v)) return fmt::format("{}", static_cast<long long>(v));
    return fmt::format("{:.4g}", v);
}

} // namespace vibrobed

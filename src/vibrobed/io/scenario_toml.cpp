#include "vibrobed/io/scenario_toml.hpp"

#include "vibrobed/contact/spring_dashpot.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/text_file.hpp"
#include "vibrobed/io/toml_render.hpp"
#include "vibrobed/io/trajectory.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace vibrobed {
namespace {

std::string render(const toml::node& n) { return render_toml_value(n); }

/// Reads one table, remembering which keys were used, so that unknown keys are errors.
class Reader {
  public:
    Reader(const toml::table* t, std::string prefix) : t_(t), prefix_(std::move(prefix)) {}

    [[nodiscard]] bool has(const std::string& k) const { return t_ && t_->contains(k); }
    [[nodiscard]] std::string key(const std::string& k) const { return prefix_ + k; }

    std::optional<double> number(const std::string& k) {
        const toml::node* n = get(k);
        if (!n) return std::nullopt;
        // A negative zero is read as zero (it would print as "-0" in messages).
        if (auto i = n->as_integer()) return static_cast<double>(i->get());
        if (auto f = n->as_floating_point()) return f->get() == 0.0 ? 0.0 : f->get();
        throw InputError(key(k), render(*n), "must be a number");
    }
    double number(const std::string& k, double dflt) { return number(k).value_or(dflt); }

    std::optional<std::int64_t> integer(const std::string& k) {
        const toml::node* n = get(k);
        if (!n) return std::nullopt;
        if (auto i = n->as_integer()) return i->get();
        // 1e6 and 1000000.0 are floating-point numbers (TOML, Python): a whole value is told
        // the spelling it needs.
        if (auto f = n->as_floating_point();
            f && std::isfinite(f->get()) && std::trunc(f->get()) == f->get() &&
            std::fabs(f->get()) < 9.2e18)
            throw InputError(key(k), render(*n),
                             fmt::format("must be an integer: write {} (1e6 and 1000000.0 are "
                                         "floating-point numbers, in TOML as in Python)",
                                         static_cast<std::int64_t>(f->get())));
        throw InputError(key(k), render(*n), "must be an integer");
    }
    std::size_t count(const std::string& k, std::size_t dflt, std::int64_t min = 0) {
        const auto v = integer(k);
        if (!v) return dflt;
        if (*v < min)
            throw InputError(key(k), number_text(*v), fmt::format("must be an integer >= {}", min));
        return static_cast<std::size_t>(*v);
    }
    std::optional<bool> boolean(const std::string& k) {
        const toml::node* n = get(k);
        if (!n) return std::nullopt;
        if (auto b = n->as_boolean()) return b->get();
        throw InputError(key(k), render(*n), "must be true or false");
    }
    std::optional<std::string> string(const std::string& k) {
        const toml::node* n = get(k);
        if (!n) return std::nullopt;
        if (auto s = n->as_string()) return s->get();
        throw InputError(key(k), render(*n), "must be a string");
    }
    /// A string from a closed set.
    template <class E>
    E choice(const std::string& k, E dflt, const std::vector<std::pair<std::string, E>>& options) {
        const auto s = string(k);
        if (!s) return dflt;
        for (const auto& [name, value] : options)
            if (*s == name) return value;
        std::string allowed;
        for (const auto& [name, value] : options)
            allowed += (allowed.empty() ? "\"" : ", \"") + name + "\"";
        throw InputError(key(k), "\"" + *s + "\"", "must be one of " + allowed);
    }
    Reader sub(const std::string& k) {
        const toml::node* n = get(k);
        if (!n) return Reader(nullptr, key(k) + ".");
        if (!n->is_table())
            throw InputError(key(k), render(*n), fmt::format("must be a table [{}]", key(k)));
        return Reader(n->as_table(), key(k) + ".");
    }
    /// Throws for the first key never read.
    void finish(const std::vector<std::string>& allowed) const {
        if (!t_) return;
        for (const auto& [k, v] : *t_) {
            const std::string name(k.str());
            if (!used_.count(name)) {
                std::string list;
                for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
                throw InputError(key(name), render(v), "unknown key (allowed here: " + list + ")");
            }
        }
    }

  private:
    const toml::node* get(const std::string& k) {
        used_.insert(k);
        return t_ ? t_->get(k) : nullptr;
    }
    const toml::table* t_;
    std::string prefix_;
    std::set<std::string> used_;
};

void apply_override(toml::table& root, const std::string& item) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError(fmt::format("--set {}: must be key.path=value", item));
    std::string path = item.substr(0, eq);
    std::string value = item.substr(eq + 1);
    while (!path.empty() && path.back() == ' ') path.pop_back();
    toml::table* t = &root;
    std::size_t start = 0;
    while (true) {
        const auto dot = path.find('.', start);
        const std::string part = path.substr(start, dot == std::string::npos ? dot : dot - start);
        if (part.empty()) throw InputError(fmt::format("--set {}: empty key in the path", item));
        if (dot == std::string::npos) {
            toml::table parsed;
            try {
                parsed = toml::parse("v = " + value);
            } catch (const toml::parse_error&) {
                parsed = toml::table{};
                parsed.insert("v", value); // a bare word is a string
            }
            t->insert_or_assign(part, *parsed.get("v"));
            return;
        }
        auto* child = t->get(part);
        if (!child) {
            t->insert(part, toml::table{});
            child = t->get(part);
        }
        if (!child->is_table())
            throw InputError(path, value, fmt::format("{} is not a table", path.substr(0, dot)));
        t = child->as_table();
        start = dot + 1;
    }
}

/// A number that must be finite and > 0.
void require_positive(const std::string& key, double v, const char* unit) {
    if (!(v > 0.0 && std::isfinite(v)))
        throw InputError(key, number_text(v), fmt::format("must be finite and > 0 [{}]", unit));
}

/// The state CSV at path, read once while any configuration holds it: the points of a
/// sweep share one copy (keyed by path, dimension, size and modification time, so an
/// edited file is read again).
std::shared_ptr<const StateFile> shared_state_file(const std::string& path, int dim) {
    namespace fs = std::filesystem;
    static std::mutex mutex;
    static std::map<std::string, std::weak_ptr<const StateFile>> cache;
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    const auto mtime = ec ? fs::file_time_type{} : fs::last_write_time(path, ec);
    const std::string key =
        fmt::format("{}\n{}\n{}\n{}", path, dim, ec ? 0 : size, mtime.time_since_epoch().count());
    if (!ec) {
        const std::lock_guard lock(mutex);
        if (auto hit = cache[key].lock()) return hit;
    }
    auto file = std::make_shared<const StateFile>(read_state_csv(path, dim, "particles.initial"));
    if (!ec) {
        const std::lock_guard lock(mutex);
        cache[key] = file;
    }
    return file;
}

} // namespace

RunConfig parse_scenario(std::string_view text, const std::string& base_dir,
                         const std::vector<std::string>& overrides,
                         std::shared_ptr<const StateFile> initial_file) {
    toml::table root;
    try {
        root = toml::parse(text);
    } catch (const toml::parse_error& e) {
        const auto& src = e.source();
        throw InputError(fmt::format("scenario line {} column {}: {}", src.begin.line,
                                     src.begin.column, e.description()));
    }
    for (const auto& o : overrides) apply_override(root, o);

    RunConfig c;
    Scenario& s = c.scenario;
    Reader top(&root, "");
    c.engine = top.choice<EngineKind>(
        "engine", EngineKind::md,
        {{"md", EngineKind::md}, {"ed", EngineKind::ed}, {"lammps", EngineKind::lammps}});
    if (auto seed = top.integer("seed")) {
        if (*seed < 0) throw InputError("seed", number_text(*seed), "must be >= 0");
        s.seed = static_cast<std::uint64_t>(*seed);
    }
    if (auto dim = top.integer("dimension")) {
        // Range first: the value is stored as an int.
        if (*dim < 1 || *dim > 3)
            throw InputError("dimension", number_text(*dim), "must be 1, 2 or 3");
        s.dim = static_cast<int>(*dim);
    }

    // [particles]
    {
        Reader r = top.sub("particles");
        auto& p = s.particles;
        p.count = r.count("count", 0, 1);
        p.diameter = r.number("diameter", p.diameter);
        p.polydispersity = r.number("polydispersity", 0.0);
        p.density = r.number("density", p.density);
        p.random_height_factor = r.number("random_height_factor", p.random_height_factor);
        const auto init = r.string("initial").value_or("lattice");
        if (init == "lattice") p.initial = InitialPlacement::lattice;
        else if (init == "random") p.initial = InitialPlacement::random;
        else if (init.size() > 4 && init.substr(init.size() - 4) == ".csv") {
            p.initial = InitialPlacement::file;
            std::filesystem::path fp(init);
            if (fp.is_relative()) fp = std::filesystem::path(base_dir) / fp;
            p.initial_file = fp.lexically_normal().string();
        } else
            throw InputError("particles.initial", "\"" + init + "\"",
                             "must be \"lattice\", \"random\" or the path of a .csv file");
        p.initial_velocity = r.choice<InitialVelocity>(
            "initial_velocity", InitialVelocity::zero,
            {{"zero", InitialVelocity::zero}, {"random", InitialVelocity::random}});
        p.initial_speed = r.number("initial_speed", 0.0);
        if (r.has("stacking") && s.dim != 3)
            throw InputError("particles.stacking",
                             fmt::format("\"{}\"", r.string("stacking").value_or("")),
                             "only with dimension = 3 (the stacking of hexagonal layers)");
        p.stacking = r.choice<Stacking>("stacking", Stacking::hcp,
                                        {{"hcp", Stacking::hcp}, {"fcc", Stacking::fcc}});
        p.inertia_factor = r.number("inertia_factor", p.inertia_factor);
        r.finish({"count", "diameter", "polydispersity", "density", "initial", "initial_velocity",
                  "initial_speed", "random_height_factor", "stacking", "inertia_factor"});
        if (p.initial != InitialPlacement::file && !r.has("count"))
            throw InputError::missing("particles.count", "required (number of beads N)");
        if (p.initial == InitialPlacement::file) {
            // N comes from the file; a count, if given, must agree with it.
            c.initial_file = initial_file ? std::move(initial_file)
                                          : shared_state_file(p.initial_file, s.dim);
            if (r.has("count") && p.count != c.initial_file->beads)
                throw InputError("particles.count", number_text(p.count),
                                 fmt::format("the file particles.initial = \"{}\" holds {} beads "
                                             "(leave count out with a CSV file)",
                                             init, c.initial_file->beads));
            p.count = c.initial_file->beads;
        }
    }
    // [box] (none in 1D: the column stands on the plate)
    if (s.dim == 1) {
        if (root.contains("box"))
            throw InputError::missing("box", "not allowed with dimension = 1 (the column stands "
                                             "on the plate and has no [box] table)");
    } else {
        Reader r = top.sub("box");
        auto& b = s.box;
        const bool d3 = s.dim == 3;
        b.shape = r.choice<BoxShape>("shape", BoxShape::box,
                                     {{"box", BoxShape::box}, {"cylinder", BoxShape::cylinder}});
        if (r.has("shape") && !d3)
            throw InputError("box.shape", b.cylinder() ? "\"cylinder\"" : "\"box\"",
                             "only with dimension = 3 (2D has a box of width L)");
        if (b.cylinder()) {
            for (const char* k : {"width", "depth"})
                if (r.has(k))
                    throw InputError(r.key(k), number_text(r.number(k, 0.0)),
                                     "not allowed with shape = \"cylinder\" (radius replaces "
                                     "width and depth)");
            if (r.has("sides"))
                throw InputError("box.sides", fmt::format("\"{}\"", r.string("sides").value_or("")),
                                 "not allowed with shape = \"cylinder\" (its side is a curved "
                                 "wall)");
            if (!r.has("radius"))
                throw InputError::missing("box.radius", "required with shape = \"cylinder\" "
                                                        "(cylinder radius R [m])");
            b.radius = r.number("radius", 0.0);
        } else {
            if (r.has("radius"))
                throw InputError("box.radius", number_text(r.number("radius", 0.0)),
                                 d3 ? "only with shape = \"cylinder\""
                                    : "not allowed in 2D (a cylinder needs dimension = 3)");
            if (!r.has("width"))
                throw InputError::missing("box.width", "required (box width L [m])");
            b.width = r.number("width", 0.0);
            if (r.has("depth")) {
                const double depth = r.number("depth", 0.0);
                if (!d3)
                    throw InputError("box.depth", number_text(depth),
                                     "not allowed in 2D (depth needs dimension = 3)");
                if (!(depth > 0.0 && std::isfinite(depth)))
                    throw InputError("box.depth", number_text(depth), "must be > 0 [m]");
                b.depth = depth;
            } else if (d3) {
                b.depth = b.width; // square floor
            }
            b.sides = r.choice<SideBoundary>("sides", SideBoundary::walls,
                                             {{"walls", SideBoundary::walls},
                                              {"periodic", SideBoundary::periodic}});
        }
        b.bottom = r.choice<BottomBoundary>("bottom", BottomBoundary::plate,
                                            {{"plate", BottomBoundary::plate},
                                             {"periodic", BottomBoundary::periodic}});
        b.top = r.choice<TopBoundary>("top", TopBoundary::open,
                                      {{"open", TopBoundary::open},
                                       {"wall", TopBoundary::wall},
                                       {"periodic", TopBoundary::periodic}});
        if (r.has("height") && b.open_top())
            throw InputError("box.height", number_text(r.number("height", 0.0)),
                             "not allowed with an open top (top = \"open\"); give top = \"wall\" "
                             "for a lid");
        b.height = r.number("height", 0.0);
        if (d3)
            r.finish({"shape", "width", "depth", "radius", "sides", "bottom", "top", "height"});
        else
            r.finish({"width", "sides", "bottom", "top", "height"});
    }
    // [gravity]
    {
        Reader r = top.sub("gravity");
        s.gravity = r.number("g", 9.81);
        r.finish({"g"});
    }
    // [drive]: any two of amplitude, frequency, acceleration (Eq. 3; alpha = A0 omega^2/g).
    {
        Reader r = top.sub("drive");
        const auto A = r.number("amplitude");
        const auto f = r.number("frequency");
        const auto alpha = r.number("acceleration");
        r.finish({"amplitude", "frequency", "acceleration"});
        const int given = (A ? 1 : 0) + (f ? 1 : 0) + (alpha ? 1 : 0);
        if (given == 3)
            throw InputError(
                "drive.acceleration", number_text(*alpha),
                "give any two of amplitude, frequency and acceleration, not all three");
        if (A && !(*A >= 0.0 && std::isfinite(*A)))
            throw InputError("drive.amplitude", number_text(*A), "must be finite and >= 0 [m]");
        if (f && !(*f > 0.0 && std::isfinite(*f)))
            throw InputError("drive.frequency", number_text(*f), "must be finite and > 0 [1/s]");
        if (alpha && !(*alpha >= 0.0 && std::isfinite(*alpha)))
            throw InputError("drive.acceleration", number_text(*alpha),
                             "must be finite and >= 0 (alpha = A0 omega^2/g)");
        if (given == 1 && !(A && *A == 0.0)) {
            const std::string k = A ? "amplitude" : f ? "frequency" : "acceleration";
            throw InputError::missing("drive." + k,
                                      "give a second of amplitude, frequency and "
                                      "acceleration (or amplitude = 0 for a resting plate)");
        }
        // A negative or non-finite g is gravity.g's own error (Scenario::validate's rule),
        // not the acceleration's.
        if (alpha && !(s.gravity >= 0.0 && std::isfinite(s.gravity)))
            throw InputError("gravity.g", number_text(s.gravity),
                             "must be finite and >= 0 [m/s^2] (it acts along -z)");
        if (alpha && !(s.gravity > 0.0))
            throw InputError("drive.acceleration", number_text(*alpha), "needs gravity.g > 0");
        c.drive_given_amplitude = A.has_value();
        c.drive_given_frequency = f.has_value();
        c.drive_acceleration = alpha;
        if (A && f) s.drive = {*A, *f};
        else if (f && alpha) {
            const double w = 2.0 * std::numbers::pi * *f;
            s.drive = {*alpha * s.gravity / (w * w), *f};
        } else if (A && alpha) {
            if (!(*A > 0.0) || !(*alpha > 0.0))
                throw InputError("drive.amplitude", number_text(*A),
                                 "with drive.acceleration both must be > 0 to fix the frequency");
            const double w = std::sqrt(*alpha * s.gravity / *A);
            s.drive = {*A, w / (2.0 * std::numbers::pi)};
        } else if (A) {
            s.drive = {0.0, 0.0};
        }
        // The derived drive must be ordinary numbers: A0 and f normal and positive (or A0 = 0
        // as given, directly or as acceleration = 0 with a frequency), the plate's peak speed A0 omega and acceleration A0 omega^2 finite. The
        // error names the given key farthest from an ordinary value (A0 ~ 1 mm, f ~ 50 Hz,
        // alpha ~ 5, g ~ 9.81 m/s^2), and the message all of them.
        if (s.drive.frequency > 0.0) {
            const auto& d = s.drive;
            const bool amp_ok =
                std::isnormal(d.amplitude) || (A && *A == 0.0) || (alpha && *alpha == 0.0);
            const bool ok = amp_ok && std::isnormal(d.frequency) && std::isfinite(d.max_speed()) &&
                            std::isfinite(d.max_acceleration()) &&
                            (d.amplitude == 0.0 || std::isnormal(d.max_acceleration()));
            if (!ok) {
                struct Given {
                    const char* key;
                    double value, typical;
                };
                std::vector<Given> keys;
                if (A) keys.push_back({"drive.amplitude", *A, 1e-3});
                if (f) keys.push_back({"drive.frequency", *f, 50.0});
                if (alpha) keys.push_back({"drive.acceleration", *alpha, 5.0});
                if (alpha) keys.push_back({"gravity.g", s.gravity, 9.81});
                auto farness = [](const Given& g) {
                    return g.value > 0.0 ? std::abs(std::log10(g.value / g.typical)) : 0.0;
                };
                const Given* worst = &keys.front();
                std::string all;
                for (const auto& g : keys) {
                    if (farness(g) > farness(*worst)) worst = &g;
                    all += fmt::format("{}{} = {}", all.empty() ? "" : ", ", g.key,
                                       number_text(g.value));
                }
                throw InputError(worst->key, number_text(worst->value),
                                 fmt::format("{} give A0 = {} m, f = {} 1/s, A0 omega = {} m/s, "
                                             "A0 omega^2 = {} m/s^2: they must be finite, "
                                             "and A0 and f normal positive numbers",
                                             all, number_text(d.amplitude),
                                             number_text(d.frequency), number_text(d.max_speed()),
                                             number_text(d.max_acceleration())));
            }
        }
    }
    // [contact]: (restitution, contact_time) or (stiffness_per_mass, damping) (Eqs. 5-9).
    {
        Reader r = top.sub("contact");
        const auto eps = r.number("restitution");
        const auto tc = r.number("contact_time");
        const auto k = r.number("stiffness_per_mass");
        const auto gam = r.number("damping");
        const auto epsw = r.number("wall_restitution");
        auto& cs = s.contact;
        cs.model = r.choice<NormalLaw>("model", NormalLaw::linear,
                                       {{"linear", NormalLaw::linear}, {"hertz", NormalLaw::hertz}});
        cs.youngs_modulus = r.number("youngs_modulus");
        cs.poisson_ratio = r.number("poisson_ratio");
        cs.wall_youngs_modulus = r.number("wall_youngs_modulus");
        cs.wall_poisson_ratio = r.number("wall_poisson_ratio");
        if (const auto v = r.number("reference_speed")) {
            if (cs.model != NormalLaw::hertz)
                throw InputError("contact.reference_speed", number_text(*v),
                                 "only with contact.model = \"hertz\" (the linear law's contact "
                                 "time does not depend on the impact speed)");
            cs.reference_speed = *v;
        }
        cs.friction = r.number("friction", 0.0);
        cs.wall_friction = r.number("wall_friction");
        cs.tangential_stiffness_ratio = r.number("tangential_stiffness_ratio");
        cs.tangential_damping = r.number("tangential_damping");
        r.finish({"restitution", "wall_restitution", "contact_time", "stiffness_per_mass", "damping",
                  "model", "youngs_modulus", "poisson_ratio", "wall_youngs_modulus",
                  "wall_poisson_ratio", "reference_speed", "friction", "wall_friction",
                  "tangential_stiffness_ratio", "tangential_damping"});
        if ((k || gam) && cs.model == NormalLaw::hertz)
            throw InputError(fmt::format("contact.{}", k ? "stiffness_per_mass" : "damping"),
                             number_text(k ? *k : *gam),
                             "only with the linear law (Hertz: give contact_time or "
                             "youngs_modulus and poisson_ratio)");
        if ((k || gam) && (eps || tc)) {
            const std::string key = k ? "stiffness_per_mass" : "damping";
            throw InputError("contact." + key, number_text(k ? *k : *gam),
                             "give either restitution and contact_time, or stiffness_per_mass and "
                             "damping, not a mix");
        }
        if (k || gam) {
            if (!k)
                throw InputError::missing("contact.stiffness_per_mass",
                                          "required with contact.damping (K/m_red [1/s^2])");
            if (!gam)
                throw InputError::missing("contact.damping",
                                          "required with contact.stiffness_per_mass (gamma [1/s])");
            if (!(*gam >= 0.0 && std::isfinite(*gam)))
                throw InputError("contact.damping", number_text(*gam),
                                 "must be finite and >= 0 [1/s]");
            if (!(*k > (*gam) * (*gam) && std::isfinite(*k)))
                throw InputError("contact.stiffness_per_mass", number_text(*k),
                                 fmt::format("must be finite and exceed damping^2 = {} [1/s^2] "
                                             "(underdamped contact)",
                                             number_text((*gam) * (*gam))));
            const auto sd = SpringDashpot::from_stiffness_per_mass(*k, *gam, 1.0);
            s.contact.restitution = sd.restitution(1.0);
            s.contact.contact_time = sd.contact_time(1.0);
            // Eqs. 8, 9 lose every digit when gamma^2 is within rounding of K/m_red.
            if (!(s.contact.restitution > 0.0 && s.contact.restitution <= 1.0) ||
                !(s.contact.contact_time > 0.0 && std::isfinite(s.contact.contact_time)))
                throw InputError("contact.stiffness_per_mass", number_text(*k),
                                 fmt::format("with damping = {} gives restitution {} and contact "
                                             "time {} s: outside (0, 1] and (0, inf)",
                                             number_text(*gam), number_text(s.contact.restitution),
                                             number_text(s.contact.contact_time)));
            c.contact_form = ContactForm::stiffness_and_damping;
            c.stiffness_per_mass = *k;
            c.damping = *gam;
        } else {
            if (!eps)
                throw InputError::missing("contact.restitution", "required (epsilon, in (0, 1])");
            s.contact.restitution = *eps;
            if (tc) {
                // 0 is "not given" (the resolved scenario of a run without one says 0).
                if (!(*tc >= 0.0 && std::isfinite(*tc)))
                    throw InputError("contact.contact_time", number_text(*tc),
                                     "must be finite and > 0 [s] (or 0: not given)");
                s.contact.contact_time = *tc;
            }
        }
        if (!(s.contact.restitution > 0.0 && s.contact.restitution <= 1.0))
            throw InputError("contact.restitution", number_text(s.contact.restitution),
                             "must be in (0, 1]");
        // Default: 1 - eps_w = (1 - eps)/2, the relation of every ED run in the paper.
        s.contact.wall_restitution = epsw.value_or(0.5 * (1.0 + s.contact.restitution));
    }
    // [md]
    {
        Reader r = top.sub("md");
        c.md.timestep = r.number("timestep", 0.0);
        c.md.integrator = r.choice<Integrator>("integrator", Integrator::gear5,
                                               {{"gear5", Integrator::gear5},
                                                {"verlet", Integrator::verlet}});
        c.md.skin = r.number("skin", 0.0);
        r.finish({"timestep", "integrator", "skin"});
        if (!(c.md.timestep >= 0.0 && std::isfinite(c.md.timestep)))
            throw InputError("md.timestep", number_text(c.md.timestep),
                             "must be finite and >= 0 [s] (0 = automatic)");
        if (!(c.md.skin >= 0.0 && std::isfinite(c.md.skin)))
            throw InputError("md.skin", number_text(c.md.skin),
                             "must be finite and >= 0 [m] (0 = automatic)");
    }
    // [ed] (ranges: EdOptions::problems)
    {
        Reader r = top.sub("ed");
        c.ed.tc_model = r.boolean("tc_model").value_or(c.ed.tc_model);
        c.ed.tc_min_interval = r.number("tc_min_interval", c.ed.tc_min_interval);
        c.ed.max_events_per_bead_per_cycle =
            r.number("max_events_per_bead_per_cycle", c.ed.max_events_per_bead_per_cycle);
        c.ed.resting_speed = r.number("resting_speed", c.ed.resting_speed);
        c.ed.grid_height = r.number("grid_height", c.ed.grid_height);
        c.ed.tc_warning_fraction = r.number("tc_warning_fraction", c.ed.tc_warning_fraction);
        c.ed.tangential_restitution = r.number("tangential_restitution", c.ed.tangential_restitution);
        c.ed.wall_tangential_restitution = r.number("wall_tangential_restitution");
        r.finish({"tc_model", "tc_min_interval", "max_events_per_bead_per_cycle", "resting_speed",
                  "grid_height", "tc_warning_fraction", "tangential_restitution",
                  "wall_tangential_restitution"});
        // Checked after the contact table is read: ranges for every run, the friction rule
        // only for ED runs (an MD run ignores the ed keys).
    }
    // [run]
    {
        Reader r = top.sub("run");
        c.run.transient_cycles = r.count("transient_cycles", c.run.transient_cycles, 0);
        c.run.measure_cycles = r.count("measure_cycles", c.run.measure_cycles, 1);
        c.run.samples_per_cycle = r.count("samples_per_cycle", c.run.samples_per_cycle, 1);
        const auto cp = r.number("cycle_period");
        if (r.has("threads")) c.run.threads = r.count("threads", 0, 0);
        r.finish({"transient_cycles", "measure_cycles", "samples_per_cycle", "cycle_period",
                  "threads"});
        if (cp) {
            if (s.drive.frequency > 0.0)
                throw InputError("run.cycle_period", number_text(*cp),
                                 "not allowed with a drive frequency (the cycle is 1/f)");
            require_positive("run.cycle_period", *cp, "s");
            c.run.cycle_period = *cp;
        } else if (!(s.drive.frequency > 0.0)) {
            throw InputError::missing(
                "run.cycle_period",
                "required without a drive frequency (the sampling cycle T [s])");
        }
    }
    // [output]
    {
        Reader r = top.sub("output");
        c.output.profile_bins = r.count("profile_bins", c.output.profile_bins, 1);
        c.output.profile_all_phases =
            r.choice<bool>("profile_phases", false, {{"zero", false}, {"all", true}});
        c.output.snapshot_interval = r.count("snapshot_interval", 0, 0);
        std::vector<std::pair<std::string, std::string>> formats;
        for (const auto& name : trajectory_format_names()) formats.emplace_back(name, name);
        c.output.trajectory = r.choice<std::string>("trajectory", formats.front().second, formats);
        c.output.timeseries = r.boolean("timeseries").value_or(true);
        c.output.checkpoint_interval = r.count("checkpoint_interval", 0, 0);
        r.finish({"profile_bins", "profile_phases", "snapshot_interval", "trajectory", "timeseries",
                  "checkpoint_interval"});
    }
    // [lammps]: how engine = "lammps" launches LAMMPS (docs/lammps.md); other engines ignore it.
    {
        Reader r = top.sub("lammps");
        if (const auto ranks = r.integer("ranks")) {
            if (*ranks < 1)
                throw InputError("lammps.ranks", std::to_string(*ranks),
                                 "must be an integer >= 1 (1 = serial, N = mpirun -np N)");
            c.lammps.ranks = static_cast<std::size_t>(*ranks);
        }
        auto command = [&](const char* k, std::string& out) {
            if (const auto v = r.string(k)) {
                if (v->find_first_not_of(" \t") == std::string::npos)
                    throw InputError(std::string("lammps.") + k, "\"" + *v + "\"",
                                     "must name a program");
                out = *v;
            }
        };
        command("executable", c.lammps.executable);
        command("mpirun", c.lammps.mpirun);
        r.finish({"ranks", "executable", "mpirun"});
    }
    top.finish({"engine", "seed", "dimension", "particles", "box", "gravity", "drive", "contact",
                "md", "ed", "lammps", "run", "output"});

    s.validate();
    for (const auto& e : c.ed.problems(s.contact, c.engine == EngineKind::ed)) throw e;
    // Engine-specific requirements.
    const double tc = s.contact.contact_time;
    // Hertz with E and nu has a contact time of its own (at contact.reference_speed).
    const bool hertz_moduli =
        s.contact.model == NormalLaw::hertz && s.contact.youngs_modulus.has_value();
    if (soft_sphere(c.engine)) {
        if (!(tc > 0.0) && !hertz_moduli)
            throw InputError::missing("contact.contact_time",
                                      "required by the MD engine (t_c [s]; or stiffness_per_mass "
                                      "and damping; or model = \"hertz\" with youngs_modulus and "
                                      "poisson_ratio)");
        if (c.md.timestep > 0.0 && tc > 0.0 && c.md.timestep >= tc / 10.0)
            throw InputError("md.timestep", number_text(c.md.timestep),
                             fmt::format("must be < t_c/10 = {} [s] (contact.contact_time = {} "
                                         "s; the paper uses t_MD < t_c/40)",
                                         number_text(tc / 10.0), number_text(tc)));
    } else if (c.ed.tc_model && !(tc > 0.0) && !hertz_moduli) {
        throw InputError::missing("contact.contact_time",
                                  "required by the ED TC model (ed.tc_model = true); give t_c [s] "
                                  "or set ed.tc_model = false");
    }
    return c;
}

RunConfig load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
    const std::string text = read_text_file(path, "scenario file");
    const auto dir = std::filesystem::path(path).parent_path();
    return parse_scenario(text, dir.empty() ? "." : dir.string(), overrides);
}

nlohmann::json input_digests(const RunConfig& c) {
    nlohmann::json j = nlohmann::json::object();
    if (c.initial_file) j["particles.initial"] = "fnv1a64:" + c.initial_file->digest;
    return j;
}

nlohmann::json resolved_json(const RunConfig& c) {
    const auto& s = c.scenario;
    using nlohmann::json;
    json j;
    j["engine"] = engine_name(c.engine);
    j["seed"] = s.seed;
    j["dimension"] = s.dim;
    const auto& p = s.particles;
    j["particles"] = {
        {"count", p.count},
        {"diameter", p.diameter},
        {"polydispersity", p.polydispersity},
        {"density", p.density},
        {"initial", p.initial == InitialPlacement::lattice  ? std::string("lattice")
                    : p.initial == InitialPlacement::random ? std::string("random")
                                                            : p.initial_file},
        {"initial_velocity", p.initial_velocity == InitialVelocity::zero ? "zero" : "random"},
        {"initial_speed", p.initial_speed},
        {"random_height_factor", p.random_height_factor}};
    if (s.dim == 3) j["particles"]["stacking"] = p.stacking == Stacking::fcc ? "fcc" : "hcp";
    // [box]: 2D exactly as before 3D existed (run ids depend on it); 3D adds the shape and
    // the resolved depth, or the radius instead of width, depth and sides; 1D has none.
    const auto& b = s.box;
    if (s.dim != 1) {
        json box = {{"bottom", b.has_plate() ? "plate" : "periodic"},
                    {"top", b.open_top() ? "open" : b.has_lid() ? "wall" : "periodic"}};
        // An open top has no height (box.height is refused there); run ids add the 0 back.
        if (!b.open_top()) box["height"] = b.height;
        if (b.cylinder()) {
            box["radius"] = b.radius;
        } else {
            box["width"] = b.width;
            box["sides"] = b.periodic_sides() ? "periodic" : "walls";
            if (s.dim == 3) box["depth"] = b.depth_or_width();
        }
        if (s.dim == 3) box["shape"] = b.cylinder() ? "cylinder" : "box";
        j["box"] = box;
    }
    j["gravity"] = {{"g", s.gravity}};
    if (s.drive.frequency > 0.0)
        j["drive"] = {{"amplitude", s.drive.amplitude}, {"frequency", s.drive.frequency}};
    else
        j["drive"] = {{"amplitude", 0.0}};
    if (c.contact_form == ContactForm::stiffness_and_damping)
        j["contact"] = {{"stiffness_per_mass", c.stiffness_per_mass},
                        {"damping", c.damping},
                        {"wall_restitution", s.contact.wall_restitution}};
    else
        j["contact"] = {{"restitution", s.contact.restitution},
                        {"contact_time", s.contact.contact_time},
                        {"wall_restitution", s.contact.wall_restitution}};
    // Keys beyond the paper's model appear only when they are in use, so that the resolved
    // scenario (and the run id hashed from it) of a paper scenario stays what it was.
    const auto& cs = s.contact;
    auto& jc = j["contact"];
    if (cs.model == NormalLaw::hertz) {
        jc["model"] = "hertz";
        if (cs.contact_time == 0.0) jc.erase("contact_time");
        if (cs.youngs_modulus) jc["youngs_modulus"] = *cs.youngs_modulus;
        if (cs.poisson_ratio) jc["poisson_ratio"] = *cs.poisson_ratio;
        if (cs.wall_youngs_modulus) jc["wall_youngs_modulus"] = *cs.wall_youngs_modulus;
        if (cs.wall_poisson_ratio) jc["wall_poisson_ratio"] = *cs.wall_poisson_ratio;
        jc["reference_speed"] = cs.reference_speed;
    }
    if (cs.frictional()) {
        jc["friction"] = cs.friction;
        jc["wall_friction"] = cs.wall_friction_value();
        if (cs.model == NormalLaw::linear)
            jc["tangential_stiffness_ratio"] = cs.tangential_stiffness_ratio_value();
        jc["tangential_damping"] = cs.tangential_damping_value();
    }
    const bool rough_ed = c.ed.tangential_restitution != -1.0 || c.ed.wall_tangential_restitution;
    if (cs.frictional() || rough_ed || p.inertia_factor != 0.4)
        j["particles"]["inertia_factor"] = p.inertia_factor;
    j["md"] = {{"timestep", c.md.timestep},
               {"integrator", c.md.integrator == Integrator::gear5 ? "gear5" : "verlet"},
               {"skin", c.md.skin}};
    j["ed"] = {{"tc_model", c.ed.tc_model},
               {"tc_min_interval", c.ed.tc_min_interval},
               {"max_events_per_bead_per_cycle", c.ed.max_events_per_bead_per_cycle},
               {"resting_speed", c.ed.resting_speed},
               {"grid_height", c.ed.grid_height},
               {"tc_warning_fraction", c.ed.tc_warning_fraction}};
    if (rough_ed) {
        j["ed"]["tangential_restitution"] = c.ed.tangential_restitution;
        j["ed"]["wall_tangential_restitution"] = c.ed.wall_tangential_restitution_value();
    }
    // How LAMMPS is launched: only for LAMMPS runs (so the resolved scenario of the other
    // engines is what it was), and left out of run ids (analysis/run_id.hpp).
    if (c.engine == EngineKind::lammps)
        j["lammps"] = {{"ranks", c.lammps.ranks},
                       {"executable", c.lammps.executable},
                       {"mpirun", c.lammps.mpirun}};
    j["run"] = {{"transient_cycles", c.run.transient_cycles},
                {"measure_cycles", c.run.measure_cycles},
                {"samples_per_cycle", c.run.samples_per_cycle}};
    if (!(s.drive.frequency > 0.0)) j["run"]["cycle_period"] = c.run.cycle_period;
    // run.threads is not part of the resolved scenario: it changes no result (MD's sums have
    // a fixed order), so the files of a run (their scenario header lines, summary.json) are
    // the same bytes with any thread count, as run ids are.
    j["output"] = {{"profile_bins", c.output.profile_bins},
                   {"profile_phases", c.output.profile_all_phases ? "all" : "zero"},
                   {"snapshot_interval", c.output.snapshot_interval},
                   {"trajectory", c.output.trajectory},
                   {"timeseries", c.output.timeseries},
                   {"checkpoint_interval", c.output.checkpoint_interval}};
    return j;
}

} // namespace vibrobed

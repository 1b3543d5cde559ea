#include "vibrobed/analysis/sweep_spec.hpp"

#include "vibrobed/analysis/run_id.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/lammps/lammps_export.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/text_file.hpp"
#include "vibrobed/io/toml_render.hpp"
#include "vibrobed/runner/run.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace vibrobed {
namespace {

std::size_t line_of(const toml::node& n) { return n.source().begin.line; }
std::size_t column_of(const toml::node& n) { return n.source().begin.column; }

std::string render(const toml::node& n) { return render_toml_value(n); }

class Context {
  public:
    explicit Context(std::string path) : path_(std::move(path)) {}
    [[noreturn]] void fail(std::size_t line, const std::string& what) const {
        throw InputError(fmt::format("{} line {}: {}", path_, line, what));
    }

  private:
    std::string path_;
};

ParameterValue from_double(double v) { return parameter_value(v); }
ParameterValue from_integer(std::int64_t v) { return parameter_value(v); }

enum class Kind { number, string, boolean };
const char* kind_name(Kind k) {
    return k == Kind::number ? "a number" : k == Kind::string ? "a string" : "a boolean";
}

/// A scalar node as a parameter value; what names it in messages.
ParameterValue scalar_value(const Context& ctx, const toml::node& n, const std::string& what,
                            Kind* kind = nullptr) {
    if (auto i = n.as_integer()) {
        if (kind) *kind = Kind::number;
        return from_integer(i->get());
    }
    if (auto f = n.as_floating_point()) {
        if (!std::isfinite(f->get())) ctx.fail(line_of(n), what + ": must be finite");
        if (kind) *kind = Kind::number;
        return from_double(f->get());
    }
    if (auto b = n.as_boolean()) {
        if (kind) *kind = Kind::boolean;
        return {b->get() ? "true" : "false", nlohmann::json(b->get())};
    }
    if (auto s = n.as_string()) {
        if (kind) *kind = Kind::string;
        // JSON string escapes are valid TOML basic-string escapes.
        return {nlohmann::json(s->get()).dump(), nlohmann::json(s->get())};
    }
    ctx.fail(line_of(n), what + ": must be a number, string or boolean");
}

/// {range = [a, b], count = n} or {log = [a, b], count = n}.
std::vector<ParameterValue> range_values(const Context& ctx, const toml::table& t,
                                         const std::string& what) {
    for (const auto& [k, v] : t)
        if (k.str() != "range" && k.str() != "log" && k.str() != "count")
            ctx.fail(line_of(v), fmt::format("{}: unknown key \"{}\" in a range (allowed: range, "
                                             "log, count)",
                                             what, k.str()));
    const bool is_log = t.contains("log");
    if (is_log && t.contains("range"))
        ctx.fail(line_of(t), what + ": give either range = [a, b] or log = [a, b], not both");
    const char* name = is_log ? "log" : "range";
    const toml::node* ends = t.get(name);
    const auto* arr = ends ? ends->as_array() : nullptr;
    if (!arr) ctx.fail(line_of(t), fmt::format("{}: {} must be a list [first, last]", what, name));
    if (arr->size() != 2)
        ctx.fail(line_of(*ends), fmt::format("{}: {} = {} has {} elements: must be [first, last]",
                                             what, name, render(*ends), arr->size()));
    double e[2];
    bool integral = true;
    for (std::size_t k = 0; k < 2; ++k) {
        const toml::node& n = *arr->get(k);
        if (auto i = n.as_integer()) e[k] = static_cast<double>(i->get());
        else if (auto f = n.as_floating_point()) {
            e[k] = f->get();
            integral = false;
        } else
            ctx.fail(line_of(n), fmt::format("{}: {} end {} is {}: must be a number", what, name,
                                             k + 1, render(n)));
        if (!std::isfinite(e[k])) ctx.fail(line_of(n), what + ": range ends must be finite");
    }
    if (is_log && !(e[0] > 0.0 && e[1] > 0.0))
        ctx.fail(line_of(*ends), fmt::format("{}: log = [{}, {}]: both ends must be > 0", what,
                                             e[0], e[1]));
    const toml::node* cn = t.get("count");
    if (!cn) ctx.fail(line_of(t), what + ": a range needs count = n (n >= 1)");
    const auto c = cn->as_integer();
    if (!c) ctx.fail(line_of(*cn), fmt::format("{}: count = {}: must be an integer >= 1", what,
                                               render(*cn)));
    if (c->get() < 1)
        ctx.fail(line_of(*cn), fmt::format("{}: count = {}: must be >= 1 (an empty range)", what,
                                           c->get()));
    if (c->get() > static_cast<std::int64_t>(max_range_count))
        ctx.fail(line_of(*cn), fmt::format("{}: count = {}: at most {} values per range", what,
                                           c->get(), max_range_count));
    try {
        return vibrobed::range_values(what, e[0], e[1], static_cast<std::size_t>(c->get()),
                                      is_log, integral);
    } catch (const InputError& err) {
        ctx.fail(line_of(*cn), err.what());
    }
}

std::vector<ParameterValue> list_values(const Context& ctx, const toml::array& arr,
                                        const toml::node& node, const std::string& what) {
    if (arr.empty()) ctx.fail(line_of(node), what + " = []: the list is empty");
    std::vector<ParameterValue> out;
    Kind first = Kind::number;
    for (std::size_t k = 0; k < arr.size(); ++k) {
        const toml::node& n = *arr.get(k);
        Kind kind;
        out.push_back(scalar_value(ctx, n, fmt::format("{} element {}", what, k + 1), &kind));
        if (k == 0) first = kind;
        else if (kind != first)
            ctx.fail(line_of(n), fmt::format("{}: element {} ({}) is {} but element 1 is {}: "
                                             "mixed types in one list",
                                             what, k + 1, render(n), kind_name(kind),
                                             kind_name(first)));
    }
    return out;
}

bool is_range_table(const toml::table& t) {
    return t.contains("range") || t.contains("log") || t.contains("count");
}

void check_key(const Context& ctx, const std::string& section, const std::string& key,
               std::size_t line, std::set<std::string>& seen) {
    if (key == "engine")
        ctx.fail(line, fmt::format("[{}] engine: choose engines with the top-level "
                                   "engines = [\"md\", \"ed\", \"lammps\"]",
                                   section));
    if (!seen.insert(key).second)
        ctx.fail(line, fmt::format("[{}] {}: the key is given twice (in [set] and [vary], or "
                                   "both dotted and quoted)",
                                   section, key));
}

void flatten_set(const Context& ctx, const toml::table& t, const std::string& prefix,
                 SweepSpec& spec, std::set<std::string>& seen) {
    for (const auto& [k, v] : t) {
        const std::string key = prefix + std::string(k.str());
        if (auto sub = v.as_table()) {
            flatten_set(ctx, *sub, key + ".", spec, seen);
            continue;
        }
        check_key(ctx, "set", key, line_of(v), seen);
        if (v.is_array())
            ctx.fail(line_of(v), fmt::format("[set] {} = {}: must be a single value (lists "
                                             "belong in [vary])",
                                             key, render(v)));
        spec.set.push_back({key, scalar_value(ctx, v, "[set] " + key), line_of(v), column_of(v)});
    }
}

void flatten_vary(const Context& ctx, const toml::table& t, const std::string& prefix,
                  SweepSpec& spec, std::set<std::string>& seen) {
    for (const auto& [k, v] : t) {
        const std::string key = prefix + std::string(k.str());
        const std::string what = "[vary] " + key;
        if (auto sub = v.as_table()) {
            if (!is_range_table(*sub)) {
                flatten_vary(ctx, *sub, key + ".", spec, seen);
                continue;
            }
            check_key(ctx, "vary", key, line_of(v), seen);
            spec.vary.push_back({key, range_values(ctx, *sub, what), line_of(v), column_of(v)});
        } else if (auto arr = v.as_array()) {
            check_key(ctx, "vary", key, line_of(v), seen);
            spec.vary.push_back({key, list_values(ctx, *arr, v, what), line_of(v), column_of(v)});
        } else
            ctx.fail(line_of(v), fmt::format("{} = {}: must be a list [v1, v2, ...] or "
                                             "{{ range = [a, b], count = n }} or "
                                             "{{ log = [a, b], count = n }} (fixed values go in [set])",
                                             what, render(v)));
    }
}

std::string describe_point(const SweepPoint& p) {
    std::string s;
    for (const auto& [k, v] : p.params.items()) s += fmt::format("{}{}={}", s.empty() ? "" : ", ", k, v.dump());
    s += fmt::format("{}engine={}", s.empty() ? "" : ", ", engine_name(p.engine));
    return s;
}

} // namespace

ParameterValue parameter_value(double v) { return {toml_float(v), nlohmann::json(v)}; }
ParameterValue parameter_value(std::int64_t v) { return {fmt::format("{}", v), nlohmann::json(v)}; }
ParameterValue parameter_value(const std::string& v) {
    // JSON string escapes are valid TOML basic-string escapes.
    return {nlohmann::json(v).dump(), nlohmann::json(v)};
}
ParameterValue parameter_bool(bool v) { return {v ? "true" : "false", nlohmann::json(v)}; }

std::vector<ParameterValue> range_values(const std::string& what, double first, double last,
                                         std::size_t count, bool is_log, bool integral) {
    if (count < 1)
        throw InputError(what + ".count", "0", "must be >= 1 (an empty range)");
    if (count > max_range_count)
        throw InputError(what + ".count", number_text(count),
                         fmt::format("at most {} values per range", max_range_count));
    if (!std::isfinite(first) || !std::isfinite(last))
        throw InputError(what, fmt::format("[{}, {}]", number_text(first), number_text(last)),
                         "range ends must be finite");
    if (is_log && !(first > 0.0 && last > 0.0))
        throw InputError(what, fmt::format("log = [{}, {}]", number_text(first), number_text(last)),
                         "both ends must be > 0");
    std::vector<ParameterValue> out;
    std::set<std::int64_t> seen;
    for (std::size_t k = 0; k < count; ++k) {
        double v = first;
        if (count > 1) {
            const double u = static_cast<double>(k) / static_cast<double>(count - 1);
            // The ends are exact (exp(log a) need not give a back).
            if (k == 0) v = first;
            else if (k == count - 1) v = last;
            else if (is_log) v = std::exp(std::log(first) + u * (std::log(last) - std::log(first)));
            else v = first + u * (last - first);
        }
        if (integral) {
            const auto r = static_cast<std::int64_t>(std::llround(v));
            if (!seen.insert(r).second)
                throw InputError(what + ".count", number_text(count),
                                 fmt::format("integer ends give the repeated value {}; use "
                                             "fewer points",
                                             r));
            out.push_back(parameter_value(r));
        } else
            out.push_back(parameter_value(v));
    }
    return out;
}

std::string sweep_to_toml(const SweepSpec& spec, const std::string& base_path) {
    std::string t = fmt::format("base = {}\n", nlohmann::json(base_path).dump());
    if (!spec.engines.empty()) {
        std::string e;
        for (const auto k : spec.engines) e += fmt::format("{}\"{}\"", e.empty() ? "" : ", ", engine_name(k));
        t += "engines = [" + e + "]\n";
    }
    t += fmt::format("combine = \"{}\"\n", spec.zip ? "zip" : "product");
    if (!spec.set.empty()) {
        t += "\n[set]\n";
        for (const auto& s : spec.set) t += fmt::format("{} = {}\n", nlohmann::json(s.key).dump(), s.value.toml);
    }
    if (!spec.vary.empty()) {
        t += "\n[vary]\n";
        for (const auto& a : spec.vary) {
            std::string values;
            for (const auto& v : a.values) values += (values.empty() ? "" : ", ") + v.toml;
            t += fmt::format("{} = [{}]\n", nlohmann::json(a.key).dump(), values);
        }
    }
    return t;
}

SweepSpec parse_sweep(const std::string& text, const std::string& path) {
    const Context ctx(path);
    toml::table root;
    try {
        root = toml::parse(text, path);
    } catch (const toml::parse_error& e) {
        throw InputError(fmt::format("{} line {} column {}: {}", path, e.source().begin.line,
                                     e.source().begin.column, e.description()));
    }
    SweepSpec spec;
    spec.path = path;
    static constexpr const char* allowed = "base, engines, combine, set, vary";
    for (const auto& [k, v] : root) {
        const std::string key(k.str());
        if (key != "base" && key != "engines" && key != "combine" && key != "set" && key != "vary")
            ctx.fail(line_of(v), fmt::format("{}: unknown top-level key (allowed: {})", key, allowed));
    }
    const toml::node* base = root.get("base");
    if (!base) throw InputError(fmt::format("{}: base = \"scenario.toml\" is required", path));
    if (!base->is_string())
        ctx.fail(line_of(*base), fmt::format("base = {}: must be a string (path of the base "
                                             "scenario, relative to the sweep file)",
                                             render(*base)));
    std::filesystem::path bp(base->as_string()->get());
    if (bp.is_relative()) bp = std::filesystem::path(path).parent_path() / bp;
    spec.base = bp.lexically_normal().string();

    if (const toml::node* e = root.get("engines")) {
        const auto* arr = e->as_array();
        if (!arr) ctx.fail(line_of(*e), fmt::format("engines = {}: must be a list such as "
                                                    "[\"md\", \"ed\"]",
                                                    render(*e)));
        if (arr->empty()) ctx.fail(line_of(*e), "engines = []: the list is empty");
        for (const auto& n : *arr) {
            const auto* s = n.as_string();
            const auto named = s ? engine_from_name(s->get()) : std::nullopt;
            if (!named)
                ctx.fail(line_of(n), fmt::format("engines: {}: must be \"md\", \"ed\" or "
                                                 "\"lammps\"",
                                                 render(n)));
            const EngineKind kind = *named;
            if (std::find(spec.engines.begin(), spec.engines.end(), kind) != spec.engines.end())
                ctx.fail(line_of(n), fmt::format("engines: \"{}\" is listed twice", s->get()));
            spec.engines.push_back(kind);
        }
    }
    if (const toml::node* c = root.get("combine")) {
        const auto* s = c->as_string();
        if (!s || (s->get() != "product" && s->get() != "zip"))
            ctx.fail(line_of(*c), fmt::format("combine = {}: must be \"product\" or \"zip\"", render(*c)));
        spec.zip = s->get() == "zip";
    }
    std::set<std::string> seen;
    if (const toml::node* s = root.get("set")) {
        if (!s->is_table()) ctx.fail(line_of(*s), fmt::format("set = {}: must be a table [set]", render(*s)));
        flatten_set(ctx, *s->as_table(), "", spec, seen);
    }
    if (const toml::node* v = root.get("vary")) {
        if (!v->is_table()) ctx.fail(line_of(*v), fmt::format("vary = {}: must be a table [vary]", render(*v)));
        flatten_vary(ctx, *v->as_table(), "", spec, seen);
    }
    // File order (by line, then by column within an inline table, which toml++ keeps in
    // key order): the last axis varies fastest in a product.
    const auto in_file_order = [](const auto& a, const auto& b) {
        return std::pair(a.line, a.column) < std::pair(b.line, b.column);
    };
    std::stable_sort(spec.vary.begin(), spec.vary.end(), in_file_order);
    std::stable_sort(spec.set.begin(), spec.set.end(), in_file_order);
    if (spec.zip && spec.vary.size() > 1) {
        const auto& first = spec.vary.front();
        for (const auto& a : spec.vary)
            if (a.values.size() != first.values.size())
                ctx.fail(a.line, fmt::format("combine = \"zip\" needs axes of equal length: [vary] "
                                             "{} has {} values but {} (line {}) has {}",
                                             a.key, a.values.size(), first.key, first.line,
                                             first.values.size()));
    }
    return spec;
}

SweepSpec load_sweep_file(const std::string& path) {
    return parse_sweep(read_text_file(path, "sweep file"), path);
}

std::vector<SweepPoint> expand_sweep(const SweepSpec& spec, EngineKind base_engine) {
    std::vector<EngineKind> engines = spec.engines;
    if (engines.empty()) engines.push_back(base_engine);
    // Index tuples of the combined axes.
    std::vector<std::vector<std::size_t>> combos;
    if (spec.vary.empty()) combos.emplace_back();
    else if (spec.zip) {
        for (std::size_t k = 0; k < spec.vary.front().values.size(); ++k)
            combos.emplace_back(spec.vary.size(), k);
    } else {
        // Odometer over the axes, the last fastest.
        std::vector<std::size_t> idx(spec.vary.size(), 0);
        bool more = true;
        while (more) {
            combos.push_back(idx);
            more = false;
            for (std::size_t a = spec.vary.size(); a-- > 0;) {
                if (++idx[a] < spec.vary[a].values.size()) {
                    more = true;
                    break;
                }
                idx[a] = 0;
            }
        }
    }
    std::vector<SweepPoint> points;
    for (const EngineKind e : engines)
        for (const auto& combo : combos) {
            SweepPoint p;
            p.index = points.size();
            p.engine = e;
            for (const auto& s : spec.set) p.overrides.push_back(s.key + "=" + s.value.toml);
            for (std::size_t a = 0; a < spec.vary.size(); ++a) {
                const auto& v = spec.vary[a].values[combo[a]];
                p.overrides.push_back(spec.vary[a].key + "=" + v.toml);
                p.params[spec.vary[a].key] = v.json;
            }
            p.overrides.push_back(fmt::format("engine=\"{}\"", engine_name(e)));
            points.push_back(std::move(p));
        }
    return points;
}

double sweep_point_count(const SweepSpec& spec) {
    double combos = 1.0;
    if (spec.zip && !spec.vary.empty())
        combos = static_cast<double>(spec.vary.front().values.size());
    else
        for (const auto& a : spec.vary) combos *= static_cast<double>(a.values.size());
    return static_cast<double>(std::max<std::size_t>(1, spec.engines.size())) * combos;
}

std::vector<PlannedRun> plan_sweep(const SweepSpec& spec) {
    return plan_sweep(spec, default_limits());
}

std::vector<PlannedRun> plan_sweep(const SweepSpec& spec, const ResourceLimits& limits,
                                   const CancelToken* cancel) {
    // The size of the plan, before it is expanded: a product of long axes must not fill the
    // memory.
    const double points = sweep_point_count(spec);
    if (!limits.force && limits.memory_bytes &&
        points * planned_point_bytes > *limits.memory_bytes) {
        std::string axes;
        for (const auto& a : spec.vary)
            axes += fmt::format("{}[vary] {} ({} values, line {})", axes.empty() ? "" : " x ",
                                a.key, a.values.size(), a.line);
        throw InputError(fmt::format("{}: {:.3g} points ({}{}) need about {} of memory to plan, "
                                     "more than the {} {}; split the sweep, or give --force",
                                     spec.path, points, axes,
                                     spec.engines.size() > 1 ? " x engines" : "",
                                     byte_text(points * planned_point_bytes),
                                     byte_text(*limits.memory_bytes), limits.memory_source));
    }
    // Which sweep-file line a scenario error belongs to: its message starts with the key.
    std::map<std::string, std::pair<std::string, std::size_t>> lines;
    for (const auto& s : spec.set) lines[s.key] = {"set", s.line};
    for (const auto& a : spec.vary) lines[a.key] = {"vary", a.line};
    auto attribute = [&](const InputError& e, const std::string& where) -> InputError {
        // The scenario key the error names; a --set syntax error names none.
        const std::string head = e.key().value_or("");
        // The longest sweep key that is the error's key or a prefix table of it.
        const std::pair<std::string, std::size_t>* best = nullptr;
        std::string best_key;
        for (const auto& [k, v] : lines)
            if (!head.empty() &&
                (head == k || head.rfind(k + ".", 0) == 0 || k.rfind(head + ".", 0) == 0) &&
                k.size() > best_key.size()) {
                best = &v;
                best_key = k;
            }
        // Else a sweep key of the same table: the base's drive.acceleration clashes with a
        // [set] drive.amplitude (any two of the three), which is the key to blame.
        const auto table = [](const std::string& k) { return k.substr(0, k.find('.')); };
        if (!best && head.find('.') != std::string::npos)
            for (const auto& [k, v] : lines)
                if (table(k) == table(head) && k.find('.') != std::string::npos) {
                    best = &v;
                    best_key = k;
                    break;
                }
        if (best)
            return e.at(
                fmt::format("{} line {}: [{}] {}", spec.path, best->second, best->first, best_key));
        return e.at(fmt::format("{}: {}", spec.path, where));
    };

    std::vector<std::string> set_overrides;
    for (const auto& s : spec.set) set_overrides.push_back(s.key + "=" + s.value.toml);
    auto load_base = [&spec](const std::vector<std::string>& overrides) {
        return spec.base_document ? spec.base_document->config(overrides)
                                  : load_scenario_file(spec.base, overrides);
    };
    EngineKind base_engine = EngineKind::md;
    try {
        base_engine = load_base(set_overrides).engine;
    } catch (const InputError& e) {
        throw attribute(e, "base scenario \"" + spec.base + "\" with [set]");
    }
    std::vector<PlannedRun> plan;
    std::set<std::string> ids;
    for (auto& p : expand_sweep(spec, base_engine)) {
        if (cancel && cancel->requested()) throw Cancelled(cancel->reason());
        PlannedRun r;
        try {
            r.config = load_base(p.overrides);
            r.estimate = preflight(r.config, limits).estimate;
            if (r.config.engine == EngineKind::lammps) check_lammps_export(r.config);
        } catch (const InputError& e) {
            throw attribute(e, fmt::format("point {} ({})", p.index, describe_point(p)));
        }
        r.scenario = resolved_json(r.config);
        r.inputs = input_digests(r.config);
        r.run_id = make_run_id(r.scenario, engine_name(p.engine), version, r.inputs);
        r.point = std::move(p);
        if (ids.insert(r.run_id).second) plan.push_back(std::move(r));
    }
    return plan;
}

std::pair<std::size_t, std::size_t> parse_shard(const std::string& text) {
    const auto slash = text.find('/');
    std::size_t i = 0, n = 0;
    bool ok = slash != std::string::npos;
    if (ok) {
        const char* b = text.data();
        auto r1 = std::from_chars(b, b + slash, i);
        auto r2 = std::from_chars(b + slash + 1, b + text.size(), n);
        ok = r1.ec == std::errc{} && r1.ptr == b + slash && r2.ec == std::errc{} &&
             r2.ptr == b + text.size() && n >= 1 && i < n;
    }
    if (!ok)
        throw InputError(fmt::format("--shard {}: must be i/n with integers 0 <= i < n", text));
    return {i, n};
}

std::vector<PlannedRun> select_shard(const std::vector<PlannedRun>& plan, std::size_t i,
                                     std::size_t n) {
    std::vector<PlannedRun> out;
    for (std::size_t k = i; k < plan.size(); k += n) out.push_back(plan[k]);
    return out;
}

} // namespace vibrobed

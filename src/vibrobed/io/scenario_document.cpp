#include "vibrobed/io/scenario_document.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

namespace vibrobed {
namespace {

using nlohmann::json;

json node_to_json(const toml::node& n, const std::string& key) {
    if (const auto* t = n.as_table()) {
        json o = json::object();
        for (const auto& [k, v] : *t)
            o[std::string(k.str())] = node_to_json(v, key.empty() ? std::string(k.str())
                                                                  : key + "." + std::string(k.str()));
        return o;
    }
    if (const auto* a = n.as_array()) {
        json arr = json::array();
        for (const auto& v : *a) arr.push_back(node_to_json(v, key));
        return arr;
    }
    if (const auto* i = n.as_integer()) return i->get();
    if (const auto* f = n.as_floating_point()) return f->get();
    if (const auto* b = n.as_boolean()) return b->get();
    if (const auto* s = n.as_string()) return s->get();
    throw InputError(key, "(a date or time)", "dates and times are not scenario values");
}

bool bare_key(const std::string& k) {
    if (k.empty()) return false;
    for (const char c : k)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
    return true;
}

std::string toml_key(const std::string& k) { return bare_key(k) ? k : json(k).dump(); }

std::string toml_value(const json& v, const std::string& key) {
    switch (v.type()) {
    case json::value_t::boolean: return v.get<bool>() ? "true" : "false";
    case json::value_t::number_integer: return fmt::format("{}", v.get<std::int64_t>());
    case json::value_t::number_unsigned: return fmt::format("{}", v.get<std::uint64_t>());
    case json::value_t::number_float: return toml_float(v.get<double>());
    case json::value_t::string: return v.dump(); // JSON escapes are TOML basic-string escapes
    case json::value_t::array: {
        std::string s = "[";
        for (std::size_t k = 0; k < v.size(); ++k)
            s += (k ? ", " : "") + toml_value(v[k], key);
        return s + "]";
    }
    case json::value_t::object: {
        std::string s = "{";
        bool first = true;
        for (const auto& [k, x] : v.items()) {
            s += fmt::format("{}{} = {}", first ? " " : ", ", toml_key(k), toml_value(x, key + "." + k));
            first = false;
        }
        return s + (first ? "}" : " }");
    }
    default: break;
    }
    throw InputError(key, "null", "a list or inline table cannot hold null");
}

/// Appends the table's values, then its sub-tables as [prefix.key] sections.
void emit_table(const json& t, const std::string& prefix, std::string& out) {
    for (const auto& [k, v] : t.items())
        if (!v.is_object() && !v.is_null())
            out += fmt::format("{} = {}\n", toml_key(k), toml_value(v, prefix + k));
    for (const auto& [k, v] : t.items())
        if (v.is_object()) {
            const std::string name = prefix + toml_key(k);
            if (!out.empty()) out += "\n";
            out += "[" + name + "]\n";
            emit_table(v, name + ".", out);
        }
}

std::vector<std::string> split_key(std::string_view key) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true) {
        const auto dot = key.find('.', start);
        parts.emplace_back(key.substr(start, dot == std::string_view::npos ? dot : dot - start));
        if (parts.back().empty())
            throw InputError::missing(std::string(key), "empty key in the path");
        if (dot == std::string_view::npos) return parts;
        start = dot + 1;
    }
}

void check_storable(const json& v, const std::string& key) {
    if (v.is_object())
        for (const auto& [k, x] : v.items()) {
            if (x.is_null()) continue; // removed on emission
            check_storable(x, key + "." + k);
        }
    else if (v.is_array())
        for (const auto& x : v) {
            if (x.is_null()) throw InputError(key, "[... null ...]", "a list cannot hold null");
            check_storable(x, key);
        }
}

} // namespace

std::string toml_float(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::string s = fmt::format("{}", v);
    if (s.find_first_of(".eE") == std::string::npos) s += ".0";
    return s;
}

ScenarioDocument ScenarioDocument::from_toml(std::string_view text, std::string base_dir) {
    toml::table root;
    try {
        root = toml::parse(text);
    } catch (const toml::parse_error& e) {
        const auto& src = e.source();
        throw InputError(fmt::format("scenario line {} column {}: {}", src.begin.line,
                                     src.begin.column, e.description()));
    }
    ScenarioDocument d;
    d.root_ = node_to_json(root, "");
    d.base_dir_ = std::move(base_dir);
    return d;
}

ScenarioDocument ScenarioDocument::from_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(fmt::format("scenario file \"{}\": cannot be read", path));
    std::ostringstream ss;
    ss << in.rdbuf();
    const auto dir = std::filesystem::path(path).parent_path();
    return from_toml(ss.str(), dir.empty() ? "." : dir.string());
}

ScenarioDocument ScenarioDocument::from_json(const json& j, std::string base_dir) {
    if (!j.is_object())
        throw InputError("scenario: must be a table of keys and values (a dict), not " +
                         std::string(j.type_name()));
    ScenarioDocument d;
    d.base_dir_ = std::move(base_dir);
    for (const auto& [k, v] : j.items()) d.set(k, v);
    return d;
}

void ScenarioDocument::set(std::string_view key, const json& value) {
    const auto parts = split_key(key);
    if (value.is_null()) {
        (void)unset(key);
        return;
    }
    check_storable(value, std::string(key));
    json* t = &root_;
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        json& child = (*t)[parts[k]];
        if (child.is_null()) child = json::object();
        if (!child.is_object()) {
            std::string prefix;
            for (std::size_t m = 0; m <= k; ++m) prefix += (m ? "." : "") + parts[m];
            throw InputError(std::string(key), value.dump(),
                             fmt::format("{} is a value, not a table", prefix));
        }
        t = &child;
    }
    if (value.is_object()) {
        // A table replaces the old one (set("drive", {...}) leaves no stale drive key).
        (*t)[parts.back()] = json::object();
        for (const auto& [k, v] : value.items())
            set(std::string(key) + "." + k, v);
        return;
    }
    (*t)[parts.back()] = value;
}

bool ScenarioDocument::unset(std::string_view key) {
    const auto parts = split_key(key);
    std::vector<json*> path = {&root_};
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        json* t = path.back();
        const auto it = t->find(parts[k]);
        if (it == t->end() || !it->is_object()) return false;
        path.push_back(&*it);
    }
    if (path.back()->erase(parts.back()) == 0) return false;
    // Drop tables emptied by the removal.
    for (std::size_t k = path.size() - 1; k > 0; --k) {
        if (!path[k]->empty()) break;
        path[k - 1]->erase(parts[k - 1]);
    }
    return true;
}

json ScenarioDocument::get(std::string_view key) const {
    const json* t = &root_;
    for (const auto& p : split_key(key)) {
        if (!t->is_object()) return nullptr;
        const auto it = t->find(p);
        if (it == t->end()) return nullptr;
        t = &*it;
    }
    return *t;
}

std::string ScenarioDocument::to_toml() const {
    std::string out;
    emit_table(root_, "", out);
    return out;
}

RunConfig ScenarioDocument::config(const std::vector<std::string>& overrides,
                                   std::shared_ptr<const StateFile> initial_file) const {
    return parse_scenario(to_toml(), base_dir_, overrides, std::move(initial_file));
}

} // namespace vibrobed

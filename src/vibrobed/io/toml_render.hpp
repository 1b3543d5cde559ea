#pragma once
// A TOML node rendered for error messages: strings quoted, tables and arrays named.
#include <fmt/format.h>
#include <sstream>
#include <string>
#include <toml++/toml.h>

namespace vibrobed {

inline std::string render_toml_value(const toml::node& n) {
    std::ostringstream os;
    if (auto s = n.as_string()) os << '"' << s->get() << '"';
    else if (auto f = n.as_floating_point()) {
        // The shortest text that reads back as the same number (0.3, not toml++'s
        // 0.29999999999999999), and a whole number still looks like a float (2.0).
        std::string t = fmt::format("{}", f->get());
        if (t.find_first_not_of("-0123456789") == std::string::npos) t += ".0";
        os << t;
    }
    else if (n.is_table()) os << "{table}";
    else if (n.is_array()) os << "[array]";
    else n.visit([&](const auto& v) { os << v; });
    return os.str();
}

} // namespace vibrobed

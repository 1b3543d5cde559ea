#pragma once
// Validators for command-line options, with one-line messages in the style of the scenario
// errors (CLI11's own range check prints the limits of a double).
#include <CLI/CLI.hpp>
#include <charconv>
#include <cstddef>
#include <string>

namespace vibrobed {

/// An integer >= 1 (worker threads, array tasks, runs per task).
inline CLI::Validator positive_count() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            std::size_t v = 0;
            const char* end = s.data() + s.size();
            const auto r = std::from_chars(s.data(), end, v);
            if (r.ec != std::errc{} || r.ptr != end || v < 1)
                return "\"" + s + "\": must be an integer >= 1";
            return {};
        },
        "INTEGER>=1");
}

/// A path or name that must not be empty (`--out ""` would otherwise mean the default).
inline CLI::Validator non_empty() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            return s.empty() ? std::string("\"\": must not be empty") : std::string();
        },
        "");
}

} // namespace vibrobed

#pragma once
// Shared by the fuzz harnesses (fuzz/README.md): what counts as a finding. Bad input must
// raise InputError (exit 2 in the CLI); any other exception, a crash or a sanitizer report is
// a finding, and so is a broken round trip.
#include "vibrobed/core/error.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

namespace vibrobed::fuzz {

/// Aborts (a finding) with a message on stderr.
[[noreturn]] inline void finding(const std::string& what) {
    std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
    std::abort();
}

/// Runs f; InputError is the expected answer to bad input, anything else is a finding.
template <class F> void expect_input_errors_only(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        // The one-line message promised for bad input.
        const std::string_view m = e.what();
        if (m.empty()) finding("InputError with an empty message");
    } catch (const std::exception& e) {
        finding(std::string("exception other than InputError: ") + e.what());
    } catch (...) {
        finding("non-standard exception");
    }
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

} // namespace vibrobed::fuzz

#pragma once
// Exception types. The CLI maps InputError -> exit 2, SimulationError -> 3, anything else
// -> 1 (a bug). The library never exits or prints; it throws these.
#include <charconv>
#include <cmath>
#include <concepts>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace vibrobed {

/// Bad user input: unknown key, wrong type, value out of range, unusable file.
///
/// Structured: the scenario key it concerns (dotted path such as "drive.frequency"; none
/// when the error has no single key, e.g. a file that cannot be read), the offending value
/// as the user would write it, and the rule it breaks. what() is the one-line message
/// formatted from them, "key = value: rule" (or "key: rule" without a value, or the rule
/// alone without a key), which the CLI prints and the Python binding raises with the same
/// fields.
class InputError : public std::runtime_error {
  public:
    /// An error about one key: "key = value: rule".
    InputError(std::string key, std::string value, std::string rule)
        : std::runtime_error(format(key, value, rule)), key_(std::move(key)),
          value_(std::move(value)), rule_(std::move(rule)) {}
    /// An error with no single key (unreadable file, a combination of keys): the message
    /// is the rule.
    explicit InputError(std::string message)
        : std::runtime_error(message), rule_(std::move(message)) {}
    explicit InputError(const char* message) : InputError(std::string(message)) {}

    /// An error about a key without a value to show ("particles.count: required ...").
    [[nodiscard]] static InputError missing(std::string key, std::string rule) {
        InputError e(key + ": " + rule);
        e.key_ = std::move(key);
        e.rule_ = std::move(rule);
        return e;
    }

    /// The same error located in a file that is not the scenario itself: what() becomes
    /// "location: key = value: rule" (e.g. "sweep.toml line 3, [vary] drive.acceleration:
    /// drive.acceleration = -1.0: must be ..."); key, value and rule are kept.
    [[nodiscard]] InputError at(const std::string& location) const {
        InputError e = *this;
        e.location_ = location_ ? location + ": " + *location_ : location;
        const std::string base = key_ && value_ ? format(*key_, *value_, rule_)
                                 : key_         ? *key_ + ": " + rule_
                                                : rule_;
        static_cast<std::runtime_error&>(e) = std::runtime_error(*e.location_ + ": " + base);
        return e;
    }
    /// Where the error was found, if located with at().
    [[nodiscard]] const std::optional<std::string>& location() const { return location_; }

    /// The scenario key (dotted path), if the error concerns one.
    [[nodiscard]] const std::optional<std::string>& key() const { return key_; }
    /// The offending value as written (TOML syntax for scenario values), if any.
    [[nodiscard]] const std::optional<std::string>& value() const { return value_; }
    /// What is allowed (the whole message for errors without a key).
    [[nodiscard]] const std::string& rule() const { return rule_; }

  private:
    static std::string format(const std::string& key, const std::string& value,
                              const std::string& rule) {
        return key + " = " + value + ": " + rule;
    }
    std::optional<std::string> key_;
    std::optional<std::string> value_;
    std::string rule_;
    std::optional<std::string> location_;
};

/// A double as the user would write it in a scenario file, for the value of an InputError:
/// the shortest text that reads back to the same double ("0.013", "1e-308", "1e+308"),
/// with ".0" appended to integral values so that it stays a TOML float ("40.0"), and the
/// TOML spellings "inf", "-inf" and "nan" for the non-finite values.
[[nodiscard]] inline std::string number_text(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0.0 ? "inf" : "-inf";
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
    std::string s(buf, r.ptr);
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}
/// An integer as written ("9223372036854775807").
template <std::integral T> [[nodiscard]] std::string number_text(T v) { return std::to_string(v); }

/// Physics breakdown during a run (overlap beyond a fraction of the radius, runaway
/// event rate, non-finite state).
class SimulationError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

} // namespace vibrobed

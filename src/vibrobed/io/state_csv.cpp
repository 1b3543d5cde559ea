#include "vibrobed/io/state_csv.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/hash.hpp"
#include "vibrobed/io/text_file.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <optional>

namespace vibrobed {

template <> const std::vector<std::string>& state_csv_required_columns<1>() {
    static const std::vector<std::string> c = {"z", "vz", "diameter"};
    return c;
}
template <> const std::vector<std::string>& state_csv_required_columns<2>() {
    static const std::vector<std::string> c = {"x", "z", "vx", "vz", "diameter"};
    return c;
}
template <> const std::vector<std::string>& state_csv_required_columns<3>() {
    static const std::vector<std::string> c = {"x", "y", "z", "vx", "vy", "vz", "diameter"};
    return c;
}
template <> const std::vector<std::string>& state_csv_spin_columns<1>() {
    static const std::vector<std::string> c = {};
    return c;
}
template <> const std::vector<std::string>& state_csv_spin_columns<2>() {
    static const std::vector<std::string> c = {"omega"};
    return c;
}
template <> const std::vector<std::string>& state_csv_spin_columns<3>() {
    static const std::vector<std::string> c = {"wx", "wy", "wz"};
    return c;
}

namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
        s.remove_suffix(1);
    return s;
}

/// Length of the valid UTF-8 sequence of a printable character at s[i] (0 if none: a
/// control character, a stray or truncated byte).
std::size_t printable_at(std::string_view s, std::size_t i) {
    const auto b = static_cast<unsigned char>(s[i]);
    if (b >= 0x20 && b < 0x7f) return 1;
    const std::size_t n = (b >= 0xc2 && b <= 0xdf) ? 2 : (b >= 0xe0 && b <= 0xef) ? 3
                        : (b >= 0xf0 && b <= 0xf4) ? 4 : 0;
    if (n == 0 || i + n > s.size()) return 0;
    for (std::size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return 0;
    return n;
}

/// s in quotes for a one-line message: UTF-8 text as it is, control characters and invalid
/// bytes as '?', cut after `limit` characters (long or binary garbage stays one short line).
std::string shown_text(std::string_view s, std::size_t limit = 40) {
    std::string out;
    std::size_t i = 0, shown = 0;
    for (; i < s.size() && shown < limit; ++shown) {
        const std::size_t n = printable_at(s, i);
        out += n ? s.substr(i, n) : std::string_view("?");
        i += n ? n : 1;
    }
    return "\"" + out + (i < s.size() ? "...\"" : "\"");
}

/// A file name in a message: long paths in full (up to 400 characters).
std::string shown_path(std::string_view s) { return shown_text(s, 400); }

std::string list(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
}

/// The columns of one dimension, in the order of the in-memory fields: position components,
/// velocity components, diameter, spin components.
template <int Dim> std::vector<std::string> all_columns() {
    auto c = state_csv_required_columns<Dim>();
    for (const auto& s : state_csv_spin_columns<Dim>()) c.push_back(s);
    return c;
}

/// Parses rows line by line; the caller feeds lines (without the newline).
template <int Dim> class Parser {
  public:
    Parser(std::string name, std::string key) : name_(std::move(name)), key_(std::move(key)) {}

    void line(std::string_view text, std::size_t lineno) {
        const std::string_view t = trim(text);
        if (t.empty() || t.front() == '#') return;
        if (!have_header_)
            header(t, lineno);
        else
            row(t, lineno);
    }

    ParticleState<Dim> finish() {
        if (!have_header_)
            fail("holds no header line (a line naming the columns, e.g. " +
                 list(state_csv_required_columns<Dim>()) + ")");
        if (st_.position.empty()) fail("holds no beads (a header but no rows)");
        return std::move(st_);
    }
    [[nodiscard]] bool has_spin() const { return spin_; }

  private:
    [[noreturn]] void fail(const std::string& rule) const {
        throw InputError(key_, shown_path(name_), rule);
    }

    void header(std::string_view t, std::size_t lineno) {
        const auto names = all_columns<Dim>();
        std::size_t start = 0;
        while (true) {
            const auto comma = t.find(',', start);
            const std::string_view field =
                trim(t.substr(start, comma == std::string_view::npos ? comma : comma - start));
            const auto it = std::find(names.begin(), names.end(), field);
            if (it == names.end())
                fail(fmt::format(
                    "line {}: unknown column {} in the header ({}D columns: {}; "
                    "optional {})",
                    lineno, shown_text(field), Dim, list(state_csv_required_columns<Dim>()),
                    Dim == 1 ? std::string("none") : list(state_csv_spin_columns<Dim>())));
            const auto index = static_cast<std::size_t>(it - names.begin());
            if (std::find(slots_.begin(), slots_.end(), index) != slots_.end())
                fail(
                    fmt::format("line {}: column \"{}\" appears twice in the header", lineno, *it));
            slots_.push_back(index);
            if (comma == std::string_view::npos) break;
            start = comma + 1;
        }
        const std::size_t required = state_csv_required_columns<Dim>().size();
        for (std::size_t k = 0; k < required; ++k)
            if (std::find(slots_.begin(), slots_.end(), k) == slots_.end())
                fail(
                    fmt::format("line {}: the header lacks the column \"{}\" (required in {}D: {})",
                                lineno, names[k], Dim, list(state_csv_required_columns<Dim>())));
        std::size_t spins = 0;
        for (const auto s : slots_) spins += s >= required;
        if (spins != 0 && spins != state_csv_spin_columns<Dim>().size())
            fail(fmt::format("line {}: give all of the spin columns {} or none", lineno,
                             list(state_csv_spin_columns<Dim>())));
        spin_ = spins != 0;
        have_header_ = true;
    }

    void row(std::string_view t, std::size_t lineno) {
        const auto names = all_columns<Dim>();
        std::array<double, 2 * Dim + 1 + spin_components<Dim>> v{};
        std::size_t start = 0;
        std::size_t k = 0;
        while (true) {
            const auto comma = t.find(',', start);
            if (k == slots_.size())
                fail(fmt::format("line {}: more than the header's {} fields", lineno,
                                 slots_.size()));
            std::string_view field =
                trim(t.substr(start, comma == std::string_view::npos ? comma : comma - start));
            const std::string& column = names[slots_[k]];
            if (!field.empty() && field.front() == '+') field.remove_prefix(1);
            double x = 0.0;
            const auto r = std::from_chars(field.data(), field.data() + field.size(), x);
            if (field.empty() || r.ec != std::errc{} || r.ptr != field.data() + field.size())
                fail(fmt::format("line {}, column {}: {} is not a number", lineno, column,
                                 shown_text(field)));
            if (!std::isfinite(x))
                fail(fmt::format("line {}, column {}: {} is not a finite number", lineno, column,
                                 shown_text(field)));
            v[slots_[k]] = x;
            ++k;
            if (comma == std::string_view::npos) break;
            start = comma + 1;
        }
        if (k != slots_.size())
            fail(fmt::format("line {}: {} fields, but the header names {}", lineno, k,
                             slots_.size()));
        Vec<Dim> r{}, u{};
        for (int c = 0; c < Dim; ++c) {
            r[static_cast<std::size_t>(c)] = v[static_cast<std::size_t>(c)];
            u[static_cast<std::size_t>(c)] = v[static_cast<std::size_t>(Dim + c)];
        }
        st_.position.push_back(r);
        st_.velocity.push_back(u);
        st_.diameter.push_back(v[2 * Dim]);
        if (spin_) {
            Spin<Dim> w{};
            for (std::size_t c = 0; c < w.size(); ++c) w[c] = v[2 * Dim + 1 + c];
            st_.spin.push_back(w);
        }
    }

    std::string name_, key_;
    bool have_header_ = false;
    bool spin_ = false;
    /// For each field of a row, the index of its column in all_columns<Dim>().
    std::vector<std::size_t> slots_;
    ParticleState<Dim> st_;
};

/// Splits a stream of chunks into lines and feeds them to a parser of the right dimension.
class CsvReader {
  public:
    CsvReader(int dim, const std::string& name, const std::string& key) : name_(name), key_(key) {
        switch (dim) {
        case 1:
            parser_.emplace<Parser<1>>(name, key);
            break;
        case 2:
            parser_.emplace<Parser<2>>(name, key);
            break;
        case 3:
            parser_.emplace<Parser<3>>(name, key);
            break;
        default:
            throw InputError("dimension", number_text(dim), "must be 1, 2 or 3");
        }
    }
    void feed(std::string_view chunk) {
        bytes_ += chunk.size();
        digest_ = fnv1a64(chunk, digest_);
        while (!chunk.empty()) {
            const auto nl = chunk.find('\n');
            const std::string_view piece = chunk.substr(0, nl);
            if (pending_.size() + piece.size() > max_state_csv_line)
                throw InputError(key_, shown_path(name_),
                                 fmt::format("line {} is longer than {}: not a state CSV file",
                                             lineno_ + 1,
                                             byte_text(static_cast<double>(max_state_csv_line))));
            if (nl == std::string_view::npos) {
                pending_.append(piece);
                return;
            }
            ++lineno_;
            if (pending_.empty())
                dispatch(piece);
            else {
                pending_.append(piece);
                dispatch(pending_);
                pending_.clear();
            }
            chunk.remove_prefix(nl + 1);
        }
    }
    StateFile finish() {
        if (!pending_.empty()) {
            ++lineno_;
            dispatch(pending_);
        }
        StateFile f;
        f.path = name_;
        f.bytes = bytes_;
        f.digest = fmt::format("{:016x}", digest_);
        std::visit(
            [&](auto& p) {
                if constexpr (!std::is_same_v<std::decay_t<decltype(p)>, std::monostate>) {
                    f.has_spin = p.has_spin();
                    f.state = p.finish();
                }
            },
            parser_);
        f.beads = std::visit([](const auto& s) { return s.size(); }, f.state);
        return f;
    }

  private:
    void dispatch(std::string_view line) {
        // A UTF-8 byte-order mark (spreadsheets write one) is not part of the first line.
        if (lineno_ == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
        if (line.find('\0') != std::string_view::npos)
            throw InputError(key_, shown_path(name_),
                             fmt::format("line {} holds a NUL byte: not a text file", lineno_));
        std::visit(
            [&](auto& p) {
                if constexpr (!std::is_same_v<std::decay_t<decltype(p)>, std::monostate>)
                    p.line(line, lineno_);
            },
            parser_);
    }
    std::string name_, key_;
    std::variant<std::monostate, Parser<1>, Parser<2>, Parser<3>> parser_;
    std::string pending_;
    std::size_t lineno_ = 0;
    std::size_t bytes_ = 0;
    std::uint64_t digest_ = fnv1a64("");
};

void put(std::string& out, double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general);
    out.append(buf, r.ptr);
}

template <int Dim>
std::string write_rows(const std::vector<Vec<Dim>>& position, const std::vector<Vec<Dim>>& velocity,
                       const std::vector<Spin<Dim>>& spin, const std::vector<double>& diameter,
                       const std::vector<std::string>& comments) {
    std::string out;
    for (const auto& c : comments) out += (c.rfind('#', 0) == 0 ? c : "# " + c) + "\n";
    const bool with_spin = spin_components<Dim> > 0 && !spin.empty();
    auto names = state_csv_required_columns<Dim>();
    if (with_spin)
        for (const auto& s : state_csv_spin_columns<Dim>()) names.push_back(s);
    for (std::size_t k = 0; k < names.size(); ++k) out += (k ? "," : "") + names[k];
    out += '\n';
    out.reserve(out.size() +
                position.size() * (with_spin ? 26 * (2 * Dim + 4) : 26 * (2 * Dim + 1)));
    for (std::size_t i = 0; i < position.size(); ++i) {
        for (int c = 0; c < Dim; ++c) {
            put(out, position[i][static_cast<std::size_t>(c)]);
            out += ',';
        }
        for (int c = 0; c < Dim; ++c) {
            put(out, velocity[i][static_cast<std::size_t>(c)]);
            out += ',';
        }
        put(out, diameter[i]);
        if (with_spin)
            for (const double w : spin[i]) {
                out += ',';
                put(out, w);
            }
        out += '\n';
    }
    return out;
}

} // namespace

StateFile parse_state_csv(std::string_view text, int dim, const std::string& name,
                          const std::string& key) {
    CsvReader r(dim, name, key);
    r.feed(text);
    return r.finish();
}

StateFile read_state_csv(const std::string& path, int dim, const std::string& key,
                         std::size_t limit) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const auto st = fs::status(path, ec);
    if (ec || !fs::exists(st)) throw InputError(key, shown_path(path), "the file does not exist");
    if (fs::is_directory(st))
        throw InputError(key, shown_path(path), "is a directory, not a CSV file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(key, shown_path(path), "the file cannot be read");
    CsvReader r(dim, path, key);
    std::string buf(std::size_t{1} << 16, '\0');
    std::size_t total = 0;
    while (in) {
        in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
        const auto n = static_cast<std::size_t>(in.gcount());
        total += n;
        if (total > limit)
            throw InputError(key, shown_path(path),
                             fmt::format("larger than the limit of {} for a state CSV file",
                                         byte_text(static_cast<double>(limit))));
        r.feed(std::string_view(buf.data(), n));
    }
    if (in.bad()) throw InputError(key, shown_path(path), "read error");
    return r.finish();
}

template <int Dim>
std::string write_state_csv(const ParticleState<Dim>& s, const std::vector<std::string>& comments) {
    return write_rows<Dim>(s.position, s.velocity, s.spin, s.diameter, comments);
}
template <int Dim>
std::string write_state_csv(const Snapshot<Dim>& s, const std::vector<std::string>& comments) {
    return write_rows<Dim>(s.position, s.velocity, s.spin, s.diameter, comments);
}

template <int Dim> ParticleState<Dim> state_of(const StateFile& f) {
    if (const auto* s = std::get_if<ParticleState<Dim>>(&f.state)) return *s;
    throw InputError("particles.initial", shown_path(f.path),
                     fmt::format("was read as a {}D state, not {}D", f.state.index() + 1, Dim));
}

template std::string write_state_csv<1>(const ParticleState<1>&, const std::vector<std::string>&);
template std::string write_state_csv<2>(const ParticleState<2>&, const std::vector<std::string>&);
template std::string write_state_csv<3>(const ParticleState<3>&, const std::vector<std::string>&);
template std::string write_state_csv<1>(const Snapshot<1>&, const std::vector<std::string>&);
template std::string write_state_csv<2>(const Snapshot<2>&, const std::vector<std::string>&);
template std::string write_state_csv<3>(const Snapshot<3>&, const std::vector<std::string>&);
template ParticleState<1> state_of<1>(const StateFile&);
template ParticleState<2> state_of<2>(const StateFile&);
template ParticleState<3> state_of<3>(const StateFile&);

} // namespace vibrobed

#pragma once
// Checkpoint files (docs/FORMATS.md, "checkpoint"): a versioned, checksummed binary file that
// holds the whole evolving state of a run, so that a resumed run continues bit for bit.
//
// Layout (little-endian hosts; the byte-order mark says which):
//   magic "VIBROCKP" | u32 format version | u32 byte-order mark 0x01020304
//   | u64 H | header: H bytes of JSON (version, build, machine, scenario, progress)
//   | u64 P | payload: P bytes of named fields | u64 FNV-1a-64 of every byte before it.
// A named field is u16 name length, the name, u64 value length, the value. A value is
// encoded by its type: numbers and enums as their bytes, arrays element by element,
// std::vector and std::string as a u64 count then the elements, std::optional as a bool
// (present) then the value if present, Vec<Dim> as its components, and an aggregate through its field visitor (below): as named fields when it is a field
// itself, as its values alone inside a vector.
//
// Field visitors. A state aggregate lists its fields once, next to its definition:
//     template <class Self, class F> static void fields(Self& s, F&& f) {
//         f("step", s.step);
//         f("r", s.r);
//     }
// (Self is the type itself or its const version.) Writing and reading both go through that
// list, so adding a field to the state is one edit there; the format version changes when
// the fields of a state change (a checkpoint is resumed by the build that wrote it).
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/vec.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace vibrobed {

/// Version of the checkpoint layout and of the states' field lists.
/// 2: MdState's beads in cell order (order) and its neighbour list in compressed rows with
/// periodic images (pair_start, pair_partner, pair_image); optional per-cycle collisions and
/// overlaps.
/// 3: EdState's per-bead bookkeeping in one record per bead (aux: cell, last partner, TC time,
/// mass) and its two events per bead in one record (events: inter, cross).
inline constexpr std::uint32_t checkpoint_format_version = 4;

namespace checkpoint {

template <class T>
concept HasFields = requires(T& t) {
    std::remove_const_t<T>::fields(t, [](std::string_view, auto&) {});
};

template <class T> struct is_std_array : std::false_type {};
template <class T, std::size_t N> struct is_std_array<std::array<T, N>> : std::true_type {};
template <class T> struct is_std_vector : std::false_type {};
template <class T, class A> struct is_std_vector<std::vector<T, A>> : std::true_type {};
template <class T> struct is_std_optional : std::false_type {};
template <class T> struct is_std_optional<std::optional<T>> : std::true_type {};
template <class T> struct is_vec : std::false_type {};
template <int D> struct is_vec<Vec<D>> : std::true_type {};
template <class T> inline constexpr bool is_raw = std::is_arithmetic_v<T> || std::is_enum_v<T>;
template <class> inline constexpr bool always_false = false;

/// Appends fields and values to a byte string.
class Writer {
  public:
    /// A named field: name, length, value (an aggregate as its named sub-fields).
    template <class T> void field(std::string_view name, const T& v) {
        const auto len = static_cast<std::uint16_t>(name.size());
        raw(&len, sizeof len);
        raw(name.data(), name.size());
        const std::size_t at = buf_.size();
        std::uint64_t size = 0;
        raw(&size, sizeof size);
        if constexpr (HasFields<const T>)
            T::fields(v, [&](std::string_view n, const auto& x) { field(n, x); });
        else
            value(v);
        size = buf_.size() - at - sizeof size;
        std::memcpy(buf_.data() + at, &size, sizeof size);
    }
    template <class T> void value(const T& v) {
        if constexpr (is_raw<T>) {
            raw(&v, sizeof v);
        } else if constexpr (std::is_bounded_array_v<T>) {
            for (const auto& x : v) value(x);
        } else if constexpr (is_std_array<T>::value) {
            if constexpr (is_raw<typename T::value_type>) raw(v.data(), sizeof(v[0]) * v.size());
            else
                for (const auto& x : v) value(x);
        } else if constexpr (is_std_vector<T>::value || std::is_same_v<T, std::string>) {
            const std::uint64_t n = v.size();
            raw(&n, sizeof n);
            if constexpr (is_raw<typename T::value_type>) raw(v.data(), sizeof(v[0]) * v.size());
            else
                for (const auto& x : v) value(x);
        } else if constexpr (is_std_optional<T>::value) {
            const bool present = v.has_value();
            value(present);
            if (present) value(*v);
        } else if constexpr (is_vec<T>::value) {
            value(v.c);
        } else if constexpr (HasFields<const T>) {
            T::fields(v, [&](std::string_view, const auto& x) { value(x); });
        } else {
            static_assert(always_false<T>, "no checkpoint encoding: give the type a fields() visitor");
        }
    }
    [[nodiscard]] const std::string& bytes() const { return buf_; }
    [[nodiscard]] std::string take() { return std::move(buf_); }

  private:
    void raw(const void* p, std::size_t n) {
        if (n) buf_.append(static_cast<const char*>(p), n);
    }
    std::string buf_;
};

/// Reads fields and values back in the order they were written. Throws InputError naming
/// the file (`where`) and the field when the bytes do not match.
class Reader {
  public:
    Reader(std::string_view bytes, std::string where) : buf_(bytes), where_(std::move(where)) {}

    template <class T> void field(std::string_view name, T& v) {
        std::uint16_t len = 0;
        raw(&len, sizeof len);
        if (len > remaining()) fail("truncated field name");
        const std::string_view got = buf_.substr(pos_, len);
        pos_ += len;
        if (got != name)
            fail("field \"" + std::string(got) + "\" where \"" + std::string(name) +
                 "\" was expected (a checkpoint of another version)");
        std::uint64_t size = 0;
        raw(&size, sizeof size);
        if (size > remaining()) fail("field \"" + std::string(name) + "\" is truncated");
        const std::size_t end = pos_ + static_cast<std::size_t>(size);
        if constexpr (HasFields<T>)
            T::fields(v, [&](std::string_view n, auto& x) { field(n, x); });
        else
            value(v);
        if (pos_ != end) fail("field \"" + std::string(name) + "\" has the wrong length");
    }
    template <class T> void value(T& v) {
        if constexpr (is_raw<T>) {
            raw(&v, sizeof v);
        } else if constexpr (std::is_bounded_array_v<T>) {
            for (auto& x : v) value(x);
        } else if constexpr (is_std_array<T>::value) {
            if constexpr (is_raw<typename T::value_type>) raw(v.data(), sizeof(v[0]) * v.size());
            else
                for (auto& x : v) value(x);
        } else if constexpr (is_std_vector<T>::value || std::is_same_v<T, std::string>) {
            std::uint64_t n = 0;
            raw(&n, sizeof n);
            // Every element takes at least one byte: a count beyond the rest is corrupt.
            if (n > remaining()) fail("a list is longer than the file");
            v.resize(static_cast<std::size_t>(n));
            if constexpr (is_raw<typename T::value_type>) raw(v.data(), sizeof(v[0]) * v.size());
            else
                for (auto& x : v) value(x);
        } else if constexpr (is_std_optional<T>::value) {
            std::uint8_t present = 0;
            raw(&present, sizeof present);
            if (present > 1) fail("an optional value's flag is neither 0 nor 1");
            if (present) {
                v.emplace();
                value(*v);
            } else {
                v.reset();
            }
        } else if constexpr (is_vec<T>::value) {
            value(v.c);
        } else if constexpr (HasFields<T>) {
            T::fields(v, [&](std::string_view, auto& x) { value(x); });
        } else {
            static_assert(always_false<T>, "no checkpoint encoding: give the type a fields() visitor");
        }
    }
    /// Throws unless every byte was read.
    void finish() const {
        if (pos_ != buf_.size()) fail("unexpected data after the last field");
    }
    [[nodiscard]] std::size_t remaining() const { return buf_.size() - pos_; }

  private:
    void raw(void* p, std::size_t n) {
        if (n > remaining()) fail("truncated");
        if (n) std::memcpy(p, buf_.data() + pos_, n);
        pos_ += n;
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(where_ + ": not a usable checkpoint (" + what + ")");
    }
    std::string_view buf_;
    std::size_t pos_ = 0;
    std::string where_;
};

} // namespace checkpoint

/// FNV-1a, 64 bits, of a byte string (the checkpoint checksum).
[[nodiscard]] std::uint64_t fnv1a64_bytes(std::string_view bytes);

/// A checkpoint file's two parts.
struct CheckpointFile {
    nlohmann::json header;
    std::string payload;
};

/// The file's bytes (layout above).
[[nodiscard]] std::string encode_checkpoint_file(const CheckpointFile& file);

/// Parses and checks a checkpoint file's bytes: magic, format version, byte order, lengths
/// and checksum. Throws InputError "PATH: not a usable checkpoint (...)" otherwise.
[[nodiscard]] CheckpointFile decode_checkpoint_file(std::string_view bytes,
                                                    const std::string& where);

/// Writes a checkpoint atomically and durably (write_file_atomic: temp file, fsync, rename).
void write_checkpoint_file(const std::string& path, const CheckpointFile& file);

/// Reads and checks a checkpoint file (InputError if absent, truncated or corrupt).
[[nodiscard]] CheckpointFile read_checkpoint_file(const std::string& path);

/// What decides whether a checkpoint continues bit for bit here (recorded in every header):
/// "version", "build" (compiler, build type, flags, options) and "machine" (architecture,
/// the CPU features that change floating-point results of the C library's run-time
/// dispatch, e.g. FMA variants of sin and exp, and the C library's version).
[[nodiscard]] nlohmann::json checkpoint_build_identity();

/// The entries of identity that differ from this build and machine, one line each
/// ("machine.cpu_features: [\"avx2\", \"fma\"] in the checkpoint, [\"avx2\"] here"); empty
/// when the checkpoint continues bit for bit here.
[[nodiscard]] std::vector<std::string> checkpoint_identity_differences(const nlohmann::json& identity);

} // namespace vibrobed

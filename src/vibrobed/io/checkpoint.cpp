#include "vibrobed/io/checkpoint.hpp"

#include "vibrobed/core/version.hpp"
#include "vibrobed/io/build_info.hpp"
#include "vibrobed/io/source_digest.hpp"
#include "vibrobed/io/writers.hpp"

#include <fmt/format.h>
#include <fstream>
#include <sstream>
#if defined(__GLIBC__)
#include <gnu/libc-version.h>
#endif

namespace vibrobed {
namespace {

constexpr char kMagic[8] = {'V', 'I', 'B', 'R', 'O', 'C', 'K', 'P'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;
/// magic, version, byte-order mark, header length, payload length, checksum.
constexpr std::size_t kFixedBytes = 8 + 4 + 4 + 8 + 8 + 8;

template <class T> void put(std::string& out, T v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T> T get(std::string_view in, std::size_t at) {
    T v{};
    std::memcpy(&v, in.data() + at, sizeof v);
    return v;
}

std::string cpu_arch() {
#if defined(__x86_64__)
    return "x86_64";
#elif defined(__aarch64__)
    return "aarch64";
#else
    return "other";
#endif
}

/// The CPU features that select different code paths with different rounding in the C
/// library's mathematical functions (glibc's ifunc variants of sin, cos, exp, log, pow, ...
/// for FMA, FMA4 and AVX2) or in the vector units this build may use.
nlohmann::json cpu_features() {
    nlohmann::json f = nlohmann::json::array();
#if defined(__x86_64__) && defined(__GNUC__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx")) f.push_back("avx");
    if (__builtin_cpu_supports("avx2")) f.push_back("avx2");
    if (__builtin_cpu_supports("avx512f")) f.push_back("avx512f");
    if (__builtin_cpu_supports("fma")) f.push_back("fma");
    if (__builtin_cpu_supports("fma4")) f.push_back("fma4");
#endif
    return f;
}

std::string libc_version() {
#if defined(__GLIBC__)
    return std::string("glibc ") + gnu_get_libc_version();
#else
    return "unknown";
#endif
}

} // namespace

std::uint64_t fnv1a64_bytes(std::string_view bytes) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (const char c : bytes) {
        h ^= static_cast<unsigned char>(c);
        h *= 0x100000001b3ULL;
    }
    return h;
}

std::string encode_checkpoint_file(const CheckpointFile& f) {
    const std::string header = f.header.dump();
    std::string out;
    out.reserve(kFixedBytes + header.size() + f.payload.size());
    out.append(kMagic, sizeof kMagic);
    put(out, checkpoint_format_version);
    put(out, kByteOrderMark);
    put(out, static_cast<std::uint64_t>(header.size()));
    out += header;
    put(out, static_cast<std::uint64_t>(f.payload.size()));
    out += f.payload;
    put(out, fnv1a64_bytes(out));
    return out;
}

CheckpointFile decode_checkpoint_file(std::string_view in, const std::string& where) {
    auto fail = [&](const std::string& what) {
        return InputError(where + ": not a usable checkpoint (" + what + ")");
    };
    if (in.size() < kFixedBytes) throw fail(fmt::format("{} bytes: truncated", in.size()));
    if (std::memcmp(in.data(), kMagic, sizeof kMagic) != 0) throw fail("not a vibrobed checkpoint");
    const auto format = get<std::uint32_t>(in, 8);
    if (get<std::uint32_t>(in, 12) != kByteOrderMark)
        throw fail("written on a machine of the other byte order");
    if (format != checkpoint_format_version)
        throw fail(fmt::format("format version {}, this build reads version {}", format,
                               checkpoint_format_version));
    const auto h = get<std::uint64_t>(in, 16);
    if (h > in.size() - kFixedBytes) throw fail("truncated header");
    const std::size_t hp = 24 + static_cast<std::size_t>(h);
    const auto p = get<std::uint64_t>(in, hp);
    if (p != in.size() - kFixedBytes - h)
        throw fail(fmt::format("{} bytes where the lengths say {}: truncated or extended",
                               in.size(), kFixedBytes + h + p));
    const std::size_t body = in.size() - 8;
    if (fnv1a64_bytes(in.substr(0, body)) != get<std::uint64_t>(in, body))
        throw fail("checksum mismatch: the file is corrupt");
    CheckpointFile f;
    try {
        f.header = nlohmann::json::parse(in.substr(24, static_cast<std::size_t>(h)));
    } catch (const nlohmann::json::exception&) {
        throw fail("unreadable header");
    }
    if (!f.header.is_object()) throw fail("unreadable header");
    f.payload = std::string(in.substr(hp + 8, static_cast<std::size_t>(p)));
    return f;
}

void write_checkpoint_file(const std::string& path, const CheckpointFile& f) {
    write_file_atomic(path, encode_checkpoint_file(f));
}

CheckpointFile read_checkpoint_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": no checkpoint (the file cannot be read)");
    std::ostringstream ss;
    ss << in.rdbuf();
    return decode_checkpoint_file(ss.str(), path);
}

nlohmann::json checkpoint_build_identity() {
    nlohmann::json j;
    j["version"] = version;
    j["build"] = {{"compiler", build_info::compiler},
                  {"build_type", build_info::build_type},
                  {"flags", build_info::flags},
                  {"native", build_info::native},
                  {"sanitize", build_info::sanitize},
                  {"sources", build_info::source_digest}};
    j["machine"] = {{"arch", cpu_arch()}, {"cpu_features", cpu_features()}, {"libc", libc_version()}};
    return j;
}

std::vector<std::string> checkpoint_identity_differences(const nlohmann::json& given) {
    const nlohmann::json here = checkpoint_build_identity();
    std::vector<std::string> out;
    // Compare the entries this build records (arrays as a whole).
    auto entry = [](const nlohmann::json& j, const std::string& section, const std::string& key) {
        if (j.contains(section) && j[section].is_object() && j[section].contains(key))
            return j[section][key];
        return nlohmann::json();
    };
    if (!given.contains("version") || given["version"] != here["version"])
        out.push_back(fmt::format("version: {} in the checkpoint, {} here",
                                  given.value("version", nlohmann::json()).dump(),
                                  here["version"].dump()));
    for (const char* section : {"build", "machine"})
        for (const auto& [key, v] : here[section].items()) {
            const auto g = entry(given, section, key);
            if (g != v)
                out.push_back(fmt::format("{}.{}: {} in the checkpoint, {} here", section, key,
                                          g.dump(), v.dump()));
        }
    return out;
}

} // namespace vibrobed

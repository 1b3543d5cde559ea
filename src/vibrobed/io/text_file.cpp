#include "vibrobed/io/text_file.hpp"

#include "vibrobed/core/error.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

namespace vibrobed {

std::string byte_text(double bytes) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int u = 0;
    while (bytes >= 1024.0 && u < 6) {
        bytes /= 1024.0;
        ++u;
    }
    return u == 0 ? fmt::format("{:.0f} B", bytes) : fmt::format("{:.3g} {}", bytes, units[u]);
}

std::string read_text_file(const std::string& path, const std::string& what, std::size_t limit) {
    namespace fs = std::filesystem;
    const std::string shown = "\"" + path + "\"";
    std::error_code ec;
    const auto st = fs::status(path, ec);
    if (ec || !fs::exists(st)) throw InputError(fmt::format("{} {}: does not exist", what, shown));
    if (fs::is_directory(st))
        throw InputError(fmt::format("{} {}: is a directory, not a file", what, shown));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(
            fmt::format("{} {}: cannot be read ({})", what, shown, std::strerror(errno)));
    std::string text;
    constexpr std::size_t chunk = 1 << 16;
    while (in) {
        const std::size_t old = text.size();
        const std::size_t want = std::min(chunk, limit + 1 - old);
        text.resize(old + want);
        in.read(text.data() + old, static_cast<std::streamsize>(want));
        text.resize(old + static_cast<std::size_t>(in.gcount()));
        if (text.size() > limit)
            throw InputError(fmt::format("{} {}: larger than the limit of {} for this kind of file",
                                         what, shown, byte_text(static_cast<double>(limit))));
        if (want == 0) break;
    }
    if (in.bad()) throw InputError(fmt::format("{} {}: read error", what, shown));
    return text;
}

} // namespace vibrobed

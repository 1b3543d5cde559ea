#include "vibrobed/io/output_check.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/io/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <sys/statvfs.h>
#include <unistd.h>

namespace vibrobed {

std::optional<double> free_bytes(const std::string& path) {
    struct statvfs st {};
    if (statvfs(path.c_str(), &st) != 0) return std::nullopt;
    return static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
}

void check_output_directory(const std::string& dir, double needed_bytes,
                            const std::string& option) {
    // A probe name of its own (mkstemp): several processes (a sweep's workers, Slurm array
    // tasks, two sweeps on one directory) check the same directory at the same moment.
    std::string probe = (std::filesystem::path(dir) / ".vibrobed-write-probe.XXXXXX").string();
    const int fd = ::mkstemp(probe.data());
    if (fd < 0) {
        const int err = errno;
        throw InputError(fmt::format("{} {}: not writable ({})", option, dir, std::strerror(err)));
    }
    // One byte really written: a full file system refuses it even when the open succeeds.
    const bool wrote = ::write(fd, "x", 1) == 1 && ::fsync(fd) == 0;
    const int err = errno;
    ::close(fd);
    ::unlink(probe.c_str());
    if (!wrote)
        throw InputError(
            fmt::format("{} {}: cannot be written ({})", option, dir, std::strerror(err)));
    const double needed = 1.1 * needed_bytes + 1024.0 * 1024.0;
    if (const auto free = free_bytes(dir); free && *free < needed)
        throw InputError(fmt::format("{} {}: the run writes about {} but only {} are free there",
                                     option, dir, byte_text(needed), byte_text(*free)));
}

} // namespace vibrobed

#include "vibrobed/analysis/run_claim.hpp"

#include "vibrobed/analysis/run_directory.hpp"
#include "vibrobed/io/writers.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>
#include <unistd.h>

namespace vibrobed {

RunClaim::RunClaim(const std::string& out_dir, const std::string& run_id) {
    const auto dir = std::filesystem::path(run_directory_path(out_dir, run_id));
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const std::string path = (dir / "claim.lock").string();
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
        throw std::runtime_error(fmt::format("cannot create {} ({})", path, std::strerror(errno)));
    if (const int err = lock_exclusive_nonblocking(fd); err != 0) {
        ::close(fd);
        if (err == EWOULDBLOCK) return; // another process runs it
        throw std::runtime_error(fmt::format("cannot lock {} ({})", path, std::strerror(err)));
    }
    fd_ = fd;
}

RunClaim::~RunClaim() {
    if (fd_ >= 0) ::close(fd_); // releases the lock
}

} // namespace vibrobed

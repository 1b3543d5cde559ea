#include "vibrobed/io/writers.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/profile_table.hpp"
#include "vibrobed/io/state_csv.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <utility>
#include <fmt/format.h>
#include <regex>
#include <stdexcept>
#include <sys/file.h>
#include <unistd.h>
#include <vector>

namespace vibrobed {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void io_failure(const std::string& what, const std::string& path, int err) {
    throw std::runtime_error(fmt::format("{} {}: {}", what, path, std::strerror(err)));
}

std::string parent_of(const std::string& path) {
    const auto p = fs::path(path).parent_path();
    return p.empty() ? std::string(".") : p.string();
}

} // namespace

void sync_path(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) io_failure("cannot open", path, errno);
    // EINVAL: the file system cannot sync this kind of object (nothing to wait for).
    if (::fsync(fd) != 0 && errno != EINVAL) {
        const int err = errno;
        ::close(fd);
        io_failure("cannot fsync", path, err);
    }
    ::close(fd);
}

void commit_file(const std::string& tmp, const std::string& path) {
    const std::string dir = parent_of(path);
    sync_path(tmp);
    sync_path(dir);
    if (::rename(tmp.c_str(), path.c_str()) != 0) io_failure("cannot rename " + tmp + " to", path, errno);
    sync_path(dir);
}

std::vector<std::string> create_directories_durably(const std::string& dir) {
    // Create from the outermost missing ancestor inwards, syncing each new entry's parent.
    std::vector<fs::path> missing;
    fs::path start = fs::path(dir).lexically_normal();
    if (!start.has_filename()) start = start.parent_path(); // "a/b/" -> "a/b"
    for (fs::path p = start; !p.empty() && !fs::exists(p); p = p.parent_path()) {
        missing.push_back(p);
        if (p == p.parent_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
        std::error_code ec;
        fs::create_directory(*it, ec);
        if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", it->string(), ec.message()));
        sync_path(parent_of(it->string()));
    }
    std::vector<std::string> made;
    for (const auto& p : missing) made.push_back(p.string());
    return made;
}

std::vector<std::string> prepare_output_directory(const std::string& dir) {
    std::error_code ec;
    if (fs::exists(dir, ec)) {
        if (!fs::is_directory(dir, ec))
            throw InputError(fmt::format("--out {}: exists and is not a directory", dir));
        if (!fs::is_empty(dir, ec))
            throw InputError(fmt::format("--out {}: exists and is not empty; nothing is "
                                         "overwritten, choose a new directory",
                                         dir));
        return {};
    }
    try {
        return create_directories_durably(dir);
    } catch (const std::runtime_error& e) {
        throw InputError(fmt::format("--out {}: cannot be created ({})", dir, e.what()));
    }
}

void remove_created_directories(const std::vector<std::string>& made) {
    std::error_code ec;
    for (const auto& d : made)
        if (!fs::remove(d, ec)) return; // not empty (or gone): its parents are not ours alone
}

int lock_exclusive_nonblocking(int fd) {
    while (::flock(fd, LOCK_EX | LOCK_NB) != 0)
        if (errno != EINTR) return errno;
    return 0;
}

DirectoryLock::DirectoryLock(const std::string& dir, const std::string& option) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0)
        throw InputError(fmt::format("{} {}: cannot be opened ({})", option, dir, std::strerror(errno)));
    if (const int err = lock_exclusive_nonblocking(fd_); err != 0) {
        ::close(fd_);
        fd_ = -1;
        if (err == EWOULDBLOCK)
            throw InputError(fmt::format("{} {}: another vibrobed process is writing there; wait "
                                         "for it or choose another directory",
                                         option, dir));
        throw InputError(fmt::format("{} {}: cannot be locked ({})", option, dir, std::strerror(err)));
    }
}

DirectoryLock::~DirectoryLock() {
    if (fd_ >= 0) ::close(fd_); // releases the lock
}

std::unique_ptr<DirectoryLock> claim_new_directory(const std::string& dir,
                                                   const std::string& option,
                                                   std::vector<std::string>* created) {
    std::vector<std::string> made = prepare_output_directory(dir);
    if (created) *created = std::move(made);
    auto claim = std::make_unique<DirectoryLock>(dir, option);
    if (!fs::is_empty(dir))
        throw InputError(fmt::format("{} {}: exists and is not empty; nothing is "
                                     "overwritten, choose a new directory",
                                     option, dir));
    return claim;
}

void write_file_atomic(const std::string& path, const std::string& content) {
    // A temporary of this process's own (two processes may write one file at once, e.g. two
    // sweeps sharing a directory: each renames a complete file, the last one wins).
    static std::atomic<unsigned> serial{0};
    const std::string tmp = fmt::format("{}.{}-{}.tmp", path, ::getpid(), serial++);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) io_failure("cannot write", tmp, errno);
    try {
        std::size_t done = 0;
        while (done < content.size()) {
            const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
            if (n < 0 && errno == EINTR) continue;
            if (n < 0) {
                const int err = errno;
                ::close(fd);
                io_failure("cannot write", tmp, err);
            }
            done += static_cast<std::size_t>(n);
        }
        if (::close(fd) != 0) io_failure("cannot close", tmp, errno);
        commit_file(tmp, path);
    } catch (...) {
        ::unlink(tmp.c_str()); // never leave a partial temporary behind
        throw;
    }
}

void remove_stale_temporaries(const std::string& dir) {
    static const std::regex temporary(R"(.+\.[0-9]+-[0-9]+\.tmp)");
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        if (!e.is_regular_file(ec)) continue;
        if (std::regex_match(e.path().filename().string(), temporary))
            std::filesystem::remove(e.path(), ec);
    }
}

std::string comment_header(const nlohmann::json& scenario) {
    return fmt::format("# vibrobed {} engine={} seed={}\n# scenario: {}\n", version,
                       scenario.value("engine", "?"), scenario.value("seed", 0ULL),
                       scenario.dump());
}

std::string profile_csv(const Measurement& m, const nlohmann::json& scenario) {
    std::string out = comment_header(scenario);
    const double hcm = m.com_height_phase0.mean;
    out += fmt::format("# h_cm = {:.17g} m (phase zero); rho0 = 1/h_cm; outside_fraction = {:.6g}\n",
                       hcm, m.profile.outside_fraction());
    out += "h,rho,h_over_hcm,rho_over_rho0,T,T_h,T_z\n";
    const ProfileTable t = profile_table(m);
    // Unknown temperatures (fewer than two beads in the bin, no horizontal axis, a profile
    // without velocities) are empty.
    const auto cell = [](const std::optional<double>& x) {
        return x ? fmt::format("{:.9g}", *x) : std::string();
    };
    for (std::size_t k = 0; k < t.size(); ++k)
        out += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{},{},{}\n", t.h[k], t.rho[k],
                           t.h_over_hcm[k], t.rho_over_rho0[k], cell(t.T[k]), cell(t.T_h[k]),
                           cell(t.T_z[k]));
    return out;
}

std::string timeseries_csv(const Measurement& m, const nlohmann::json& scenario) {
    std::string out = comment_header(scenario);
    out += "cycle,time,h_cm_phase0,h_cm_cycle_mean,kinetic_energy,potential_energy,"
           "pair_collisions,wall_collisions,plate_collisions,max_overlap\n";
    // Unknown values (LAMMPS runs: collisions, penetration) are empty cells.
    for (const auto& r : m.cycles) {
        const auto& c = r.collisions;
        out += fmt::format("{},{:.12g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{},{}\n", r.cycle,
                           r.time, r.com_height, r.cycle_mean_height, r.kinetic_energy,
                           r.potential_energy, c ? fmt::format("{}", c->pair) : "",
                           c ? fmt::format("{}", c->wall) : "",
                           c ? fmt::format("{}", c->plate) : "",
                           r.max_overlap ? fmt::format("{:.6g}", *r.max_overlap) : "");
    }
    return out;
}

template <int Dim>
std::string final_state_csv(const Snapshot<Dim>& snapshot, const nlohmann::json& scenario) {
    const std::string header = comment_header(scenario);
    std::vector<std::string> comments;
    for (std::size_t b = 0, e; (e = header.find('\n', b)) != std::string::npos; b = e + 1)
        comments.push_back(header.substr(b, e - b));
    comments.push_back(fmt::format("# final state at t = {} s", number_text(snapshot.time)));
    return write_state_csv(snapshot, comments);
}

template std::string final_state_csv<1>(const Snapshot<1>&, const nlohmann::json&);
template std::string final_state_csv<2>(const Snapshot<2>&, const nlohmann::json&);
template std::string final_state_csv<3>(const Snapshot<3>&, const nlohmann::json&);

} // namespace vibrobed

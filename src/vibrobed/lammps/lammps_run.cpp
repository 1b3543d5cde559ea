#include "vibrobed/lammps/lammps_run.hpp"

#include "vibrobed/core/error.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace vibrobed {
namespace fs = std::filesystem;
namespace {

/// What LAMMPS writes to its screen and the launcher to stdout/stderr.
constexpr const char* screen_file = "screen.txt";
constexpr const char* launcher_file = "launcher.txt";

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    for (std::string w; in >> w;) out.push_back(w);
    return out;
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// The first "ERROR" line of LAMMPS's log or screen, else the launcher's last line.
std::string failure_reason(const fs::path& dir) {
    for (const char* f : {lammps_log_file, screen_file, launcher_file}) {
        std::istringstream in(read_text(dir / f));
        std::string last;
        for (std::string line; std::getline(in, line);) {
            // LAMMPS's own errors start a line ("ERROR: ...", "ERROR on proc N: ..."), and so
            // do the deck's ("vibrobed: ERROR: ..."); the log also echoes the deck's commands,
            // whose text may contain the word.
            if (line.rfind("ERROR", 0) == 0 || line.rfind("vibrobed: ERROR", 0) == 0) return line;
            if (!line.empty()) last = line;
        }
        if (std::string_view(f) == launcher_file && !last.empty()) return last;
    }
    return "no ERROR line in log.lammps";
}

/// The environment of the child: the parent's, with OMP_NUM_THREADS = 1 unless set, and
/// Open MPI's permission to run as root when needed.
std::vector<std::string> child_environment(bool mpi) {
    std::vector<std::string> env;
    bool omp = false, root1 = false, root2 = false;
    for (char** e = environ; e && *e; ++e) {
        const std::string_view v(*e);
        omp = omp || v.rfind("OMP_NUM_THREADS=", 0) == 0;
        root1 = root1 || v.rfind("OMPI_ALLOW_RUN_AS_ROOT=", 0) == 0;
        root2 = root2 || v.rfind("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=", 0) == 0;
        env.emplace_back(v);
    }
    if (!omp) env.emplace_back("OMP_NUM_THREADS=1");
    if (mpi && ::geteuid() == 0) {
        if (!root1) env.emplace_back("OMPI_ALLOW_RUN_AS_ROOT=1");
        if (!root2) env.emplace_back("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1");
    }
    return env;
}

std::vector<char*> pointers(std::vector<std::string>& v) {
    std::vector<char*> out;
    for (auto& s : v) out.push_back(s.data());
    out.push_back(nullptr);
    return out;
}

/// Whether `name` is an executable file, looked up on PATH unless it holds a '/' (as
/// posix_spawnp does).
bool findable_program(const std::string& name) {
    const auto executable = [](const fs::path& p) {
        std::error_code ec;
        return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
    };
    if (name.empty()) return false;
    if (name.find('/') != std::string::npos) return executable(name);
    const char* path = std::getenv("PATH");
    const std::string dirs = path ? path : "/usr/bin:/bin";
    for (std::size_t a = 0; a <= dirs.size();) {
        const std::size_t b = std::min(dirs.find(':', a), dirs.size());
        const std::string d = dirs.substr(a, b - a);
        if (executable(fs::path(d.empty() ? "." : d) / name)) return true;
        a = b + 1;
    }
    return false;
}

InputError unstartable(const LammpsOptions& o, const std::string& why) {
    if (o.ranks > 1)
        return InputError("lammps.mpirun", "\"" + o.mpirun + "\"",
                          fmt::format("cannot be started ({}); install openmpi-bin or name the "
                                      "MPI launcher",
                                      why));
    return InputError("lammps.executable", "\"" + o.executable + "\"",
                      fmt::format("cannot be started ({}); install LAMMPS (Debian: lammps) or "
                                  "name its executable",
                                  why));
}

/// Starts the command in dir, in a process group of its own; returns its pid. Throws
/// InputError naming the key when the program cannot be started.
pid_t start(std::vector<std::string> argv, const fs::path& dir, const LammpsOptions& o) {
    const bool mpi = o.ranks > 1;
    std::vector<std::string> env = child_environment(mpi);
    auto args = pointers(argv);
    auto envp = pointers(env);
    posix_spawn_file_actions_t actions;
    posix_spawnattr_t attr;
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    const std::string d = dir.string();
    posix_spawn_file_actions_addchdir_np(&actions, d.c_str());
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, launcher_file,
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, args[0], &actions, &attr, args.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    if (rc != 0) throw unstartable(o, std::strerror(rc));
    return pid;
}

/// Waits for the child, stopping it (its whole process group) when cancel is set.
int wait_for(pid_t pid, const CancelToken* cancel) {
    int status = 0;
    while (true) {
        const pid_t w = ::waitpid(pid, &status, WNOHANG);
        if (w == pid) return status;
        if (w < 0 && errno != EINTR)
            throw std::runtime_error(fmt::format("waitpid: {}", std::strerror(errno)));
        if (cancel && cancel->requested()) {
            ::kill(-pid, SIGTERM);
            for (int i = 0; i < 100 && ::waitpid(pid, &status, WNOHANG) == 0; ++i)
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            ::kill(-pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            throw Cancelled(cancel->reason());
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
}

} // namespace

void check_lammps_programs(const LammpsOptions& o) {
    // With ranks > 1 the launcher starts the executable on every rank; only the launcher
    // is looked up here (the executable may live on the compute nodes only).
    const auto argv = lammps_command(o);
    if (argv.empty() || !findable_program(argv.front()))
        throw unstartable(o, "not an executable file on PATH");
}

std::vector<std::string> lammps_command(const LammpsOptions& o) {
    std::vector<std::string> argv;
    if (o.ranks > 1) {
        argv = split(o.mpirun);
        argv.push_back("-np");
        argv.push_back(std::to_string(o.ranks));
    }
    for (const auto& w : split(o.executable)) argv.push_back(w);
    for (const char* a : {"-in", lammps_input_file, "-log", lammps_log_file, "-screen",
                          screen_file, "-nocite"})
        argv.emplace_back(a);
    return argv;
}

LammpsImport run_lammps(const RunConfig& config, const std::string& work_dir,
                        const CancelToken* cancel) {
    const auto begin = std::chrono::steady_clock::now();
    const LammpsDeck deck = make_lammps_deck(config);
    check_lammps_programs(config.lammps);
    const fs::path dir(work_dir);
    // Outputs of an earlier run in this directory must not be read as this run's.
    fs::remove(dir / lammps_state_file);
    write_lammps_deck(deck, work_dir);
    for (const char* f : {lammps_samples_file, lammps_profile_file, lammps_final_file,
                          lammps_frames_file, lammps_log_file, screen_file, launcher_file})
        fs::remove(dir / f);
    for (const auto& f : lammps_moment_files(config.scenario.dim)) fs::remove(dir / f);
    const int status = wait_for(start(lammps_command(config.lammps), dir, config.lammps), cancel);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw SimulationError(fmt::format(
            "LAMMPS {} in {}: {}",
            WIFEXITED(status) ? fmt::format("exited with status {}", WEXITSTATUS(status))
                              : fmt::format("was killed by signal {}", WTERMSIG(status)),
            work_dir, failure_reason(dir)));
    LammpsImport run = import_lammps(work_dir);
    run.result.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return run;
}

} // namespace vibrobed

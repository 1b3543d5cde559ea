#pragma once
// Running the vibrobed executable from a test: a fresh temporary directory per test, files
// written into it, and the command's exit status, stdout and stderr.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace vibrobed::test {

struct CliResult {
    /// Exit status, or 128 + signal number when the process was killed by a signal.
    int status = -1;
    std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

class CliTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string(info->test_suite_name()) + "_" + info->name();
        for (char& c : name)
            if (c == '/') c = '_';
        // One directory per process and test: other checkouts may run the suite at once.
        dir_ = std::filesystem::temp_directory_path() /
               ("vibrobed_" + std::to_string(::getpid()) + "_" + name);
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override {
        if (!HasFailure()) std::filesystem::remove_all(dir_);
    }
    std::filesystem::path write(const std::string& name, const std::string& text) {
        const auto p = dir_ / name;
        std::filesystem::create_directories(p.parent_path());
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }
    std::string p(const std::string& name) const { return (dir_ / name).string(); }
    /// Runs a shell command line with stdout and stderr captured.
    CliResult sh(const std::string& cmd) {
        const auto out = dir_ / ".stdout", err = dir_ / ".stderr";
        const int raw = std::system(
            ("(" + cmd + ") >" + out.string() + " 2>" + err.string() + " </dev/null").c_str());
        CliResult r;
        r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : -1;
        r.out = slurp(out);
        r.err = slurp(err);
        std::filesystem::remove(out);
        std::filesystem::remove(err);
        return r;
    }
    /// Runs `vibrobed ARGS`.
    CliResult cli(const std::string& args) { return sh(std::string(VIBROBED_CLI) + " " + args); }

    std::filesystem::path dir_;
};

/// The small bed of the command-line tests: 20 beads of 1 mm in a box 8 mm wide with walls,
/// f = 50 Hz, alpha = 8, eps = 0.9, t_c = 5e-5 s, seed 3, 4 samples per cycle; a run takes a
/// fraction of a second. extra is appended (further tables, e.g. "[output]\n...").
inline std::string small_bed(int transient_cycles, int measure_cycles, const std::string& extra = "") {
    return "seed = 3\n[particles]\ncount = 20\ndiameter = 1e-3\n[box]\nwidth = 8e-3\n"
           "[drive]\nfrequency = 50.0\nacceleration = 8.0\n"
           "[contact]\nrestitution = 0.9\ncontact_time = 5e-5\n[run]\ntransient_cycles = " +
           std::to_string(transient_cycles) + "\nmeasure_cycles = " + std::to_string(measure_cycles) +
           "\nsamples_per_cycle = 4\n" + extra;
}

/// Number of lines of a message (1 for "error: ...\n").
inline long lines_of(const std::string& s) {
    long n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

} // namespace vibrobed::test

// `vibrobed study 3d --quick`: runs the 3D series (ED over the plate speed and over N in a
// fixed box, one MD check), fits the exponents, draws PNG and SVG; stopped by SIGTERM it
// exits 128 + 15 with its runs in flight checkpointed, and the next call resumes them; a
// call after a complete one reruns nothing. Bad study names are input errors.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {
int run(const std::string& args) {
    const int raw =
        std::system((std::string(VIBROBED_CLI) + " " + args + " >/dev/null 2>&1").c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}
nlohmann::json results(const fs::path& dir) {
    std::ifstream in(dir / "study3d-results.json");
    return nlohmann::json::parse(in);
}
} // namespace

TEST(StudyQuick, FitsTheThreeDimensionalExponentsAndDrawsTheFigure) {
    // The process id keeps concurrent test runs (other build trees) out of each other's way.
    const fs::path dir =
        fs::temp_directory_path() / ("vibrobed_study3d_" + std::to_string(getpid()));
    fs::remove_all(dir);
    const std::string command = "study 3d --quick --quiet --out " + dir.string();
    // Stopped by SIGTERM as soon as a run is in flight (its directory, no summary yet): exit
    // 128 + SIGTERM, no results yet, and the runs in flight saved checkpoints; the call
    // after it resumes them and completes.
    auto unfinished = [&](const char* file) {
        std::set<std::string> ids;
        std::error_code ec;
        if (fs::is_directory(dir / "runs", ec))
            for (const auto& e : fs::directory_iterator(dir / "runs", ec))
                if (!fs::exists(e.path() / "summary.json", ec) && (!file || fs::exists(e.path() / file, ec)))
                    ids.insert(e.path().filename().string());
        return ids;
    };
    std::set<std::string> in_flight;
    {
        const std::string line = "exec " + std::string(VIBROBED_CLI) + " " + command + " >/dev/null 2>&1";
        const pid_t pid = fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
            _exit(127);
        }
        bool ended = false;
        for (int k = 0; k < 60000 && unfinished(nullptr).empty() && !ended; ++k) {
            int raw = 0;
            ended = waitpid(pid, &raw, WNOHANG) == pid;
            if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        ASSERT_FALSE(ended) << "the study ended before a run was seen in flight";
        kill(pid, SIGTERM);
        int raw = 0;
        ASSERT_EQ(waitpid(pid, &raw, 0), pid);
        ASSERT_TRUE(WIFEXITED(raw));
        EXPECT_EQ(WEXITSTATUS(raw), 128 + SIGTERM);
        EXPECT_FALSE(fs::exists(dir / "study3d-results.json"));
        in_flight = unfinished("checkpoint");
        EXPECT_FALSE(in_flight.empty()) << "no run saved a checkpoint when stopped";
    }
    ASSERT_EQ(run(command), 0);
    for (const auto& id : in_flight) { // resumed and finished, their checkpoints gone
        EXPECT_TRUE(fs::exists(dir / "runs" / id / "summary.json")) << id;
        EXPECT_FALSE(fs::exists(dir / "runs" / id / "checkpoint")) << id;
    }
    EXPECT_TRUE(fs::exists(dir / "study3d.png"));
    EXPECT_TRUE(fs::exists(dir / "study3d.svg"));
    const auto r = results(dir);
    EXPECT_TRUE(r["failures"].empty()) << r["failures"].dump();
    const auto& fits = r["fits"];
    // The rise grows with the plate speed and falls with N at fixed container, as in 2D
    // (exponents 1.5 and -1) and in the 1D column (2 and -1); the quick fits are sharp enough
    // to tell the sign and the order of magnitude.
    for (const char* key : {"ed_speed_phase0", "ed_speed_mean"}) {
        ASSERT_TRUE(fits.contains(key)) << key;
        EXPECT_EQ(fits[key]["n"].get<int>(), 4) << key;
        EXPECT_GT(fits[key]["exponent"].get<double>(), 0.5) << key;
        EXPECT_LT(fits[key]["exponent"].get<double>(), 2.5) << key;
        EXPECT_LT(fits[key]["exponent_error"].get<double>(), 0.2) << key;
    }
    for (const char* key : {"ed_count_phase0", "ed_count_mean"}) {
        ASSERT_TRUE(fits.contains(key)) << key;
        EXPECT_GE(fits[key]["n"].get<int>(), 3) << key;
        EXPECT_LT(fits[key]["exponent"].get<double>(), -0.2) << key;
        EXPECT_GT(fits[key]["exponent"].get<double>(), -1.5) << key;
        EXPECT_LT(fits[key]["exponent_error"].get<double>(), 0.2) << key;
    }
    // The MD check point (N = 128, A0 omega = 0.5 m/s) and the ED series agree on the
    // time-averaged rise within 15% (sigma >> 1; the quick runs are short).
    double md = 0.0, ed = 0.0;
    for (const auto& run : r["runs"]) {
        const bool point = run["N"].get<double>() == 128.0 &&
                           std::abs(run["A0_omega"].get<double>() - 0.5) < 1e-9;
        if (!point) continue;
        if (run["engine"] == "md") md = run["delta_h_mean"].get<double>();
        if (run["engine"] == "ed" && run["series"] == "ed_count")
            ed = run["delta_h_mean"].get<double>();
    }
    ASSERT_GT(md, 0.0);
    ASSERT_GT(ed, 0.0);
    EXPECT_NEAR(md / ed, 1.0, 0.15);

    // Resuming: every run is stored, so the second call reruns nothing and gives the same
    // numbers, and no run directory is written again.
    auto stamps = [&] {
        std::map<std::string, fs::file_time_type> m;
        for (const auto& e : fs::directory_iterator(dir / "runs"))
            if (fs::exists(e.path() / "summary.json"))
                m[e.path().filename().string()] = fs::last_write_time(e.path() / "summary.json");
        return m;
    };
    const auto before = stamps();
    EXPECT_GE(before.size(), 8u);
    ASSERT_EQ(run(command), 0);
    EXPECT_EQ(results(dir)["summary"], r["summary"]);
    EXPECT_EQ(stamps(), before);
    fs::remove_all(dir);
}

TEST(StudyQuick, UnknownStudyIsBadInput) { EXPECT_EQ(run("study 4d --quick"), 2); }

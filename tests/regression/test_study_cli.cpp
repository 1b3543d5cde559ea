// `vibrobed study 3d --quick`: runs the 3D series (ED over the plate speed and over N in a
// fixed box, one MD check), fits the exponents, draws PNG and SVG; a second call resumes
// from the store without rerunning anything. Bad study names are input errors.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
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
    ASSERT_EQ(run("study 3d --quick --quiet --out " + dir.string()), 0);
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
    ASSERT_EQ(run("study 3d --quick --quiet --out " + dir.string()), 0);
    EXPECT_EQ(results(dir)["summary"], r["summary"]);
    EXPECT_EQ(stamps(), before);
    fs::remove_all(dir);
}

TEST(StudyQuick, UnknownStudyIsBadInput) { EXPECT_EQ(run("study 4d --quick"), 2); }

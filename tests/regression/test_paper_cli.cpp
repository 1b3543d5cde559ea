// `vibrobed paper FIG --quick`: runs the figure's series, fits, and draws PNG and SVG;
// a second call resumes from the store without rerunning anything.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {
/// Runs vibrobed; its standard output is kept in last_out.
std::string last_out;
int run(const std::string& args) {
    const auto out = fs::temp_directory_path() / "vibrobed_paper_stdout.txt";
    const int raw = std::system(
        (std::string(VIBROBED_CLI) + " " + args + " >" + out.string() + " 2>/dev/null").c_str());
    std::ifstream in(out);
    last_out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}
nlohmann::json results(const fs::path& dir, const std::string& fig) {
    std::ifstream in(dir / (fig + "-results.json"));
    return nlohmann::json::parse(in);
}
} // namespace

class PaperQuick : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperQuick, ReportsSlopesAndDrawsTheFigure) {
    const std::string fig = GetParam();
    // The process id keeps concurrent test runs (other build trees) out of each other's way.
    const fs::path dir =
        fs::temp_directory_path() / ("vibrobed_paper_" + fig + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    ASSERT_EQ(run("paper " + fig + " --quick --quiet --out " + dir.string()), 0);
    EXPECT_TRUE(fs::exists(dir / (fig + ".png")));
    EXPECT_TRUE(fs::exists(dir / (fig + ".svg")));
    const auto r = results(dir, fig);
    // Points whose runs broke down are left out by design and the output says so (it used
    // to exit 0 without a word on stdout); any other failure would exit 3.
    if (!r["failures"].empty())
        EXPECT_NE(last_out.find(fig + ": " + std::to_string(r["failures"].size()) +
                                " point(s) left out by design"),
                  std::string::npos)
            << last_out;
    if (fig == "fig2") {
        // Paper: 1.495 +- 0.009; the quick series must land within 5 of its own errors.
        const auto& f = r["md_fit_vs_A0_omega"];
        EXPECT_GE(f["n"].get<int>(), 8);
        EXPECT_LT(std::abs(f["exponent"].get<double>() - 1.495), 5 * f["exponent_error"].get<double>());
        EXPECT_LT(f["exponent_error"].get<double>(), 0.1);
    } else {
        // Paper: -0.90 +- 0.01 (and -1 acceptable); C = 0.02 s^{3/2} m^{-1/2}.
        const auto& f = r["md_fit_scaled_vs_X"];
        EXPECT_GE(f["n"].get<int>(), 6);
        EXPECT_LT(f["exponent"].get<double>(), -0.7);
        EXPECT_GT(f["exponent"].get<double>(), -1.2);
        const auto& c = r["md_collapse"];
        EXPECT_NEAR(c["C"].get<double>(), 0.02, 0.01);
    }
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
    ASSERT_EQ(run("paper " + fig + " --quick --quiet --out " + dir.string()), 0);
    EXPECT_EQ(results(dir, fig)["summary"], r["summary"]);
    EXPECT_EQ(stamps(), before);
    fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Figures, PaperQuick, ::testing::Values("fig2", "fig4"));

// What people read from the command line: `check` prints derived parameters with symbols,
// units and 4 significant digits; a run too short for block averaging reports its error as
// unknown (null in summary.json, "n/a" on screen, never 0), and `fit` leaves such runs out
// of a weighted fit by the rule of docs/sweeps.md.
#include "../support/cli_fixture.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

using namespace vibrobed::test;
namespace fs = std::filesystem;

namespace {

const std::string kSmallBed = small_bed(5, 10);

class CliOutput : public CliTest {
  protected:
    CliResult run(const std::string& args) { return cli(args); }
};

} // namespace

TEST_F(CliOutput, CheckPrintsSymbolsUnitsAndFourDigits) {
    const auto sc = write("bed.toml", kSmallBed);
    const auto r = run("check " + sc.string());
    ASSERT_EQ(r.status, 0) << r.err;
    // One line per derived parameter: symbol, value, unit, meaning (json name).
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n  t_c +5e-05 s +contact duration \(contact_time\))")))
        << r.out;
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n  alpha +8 +A0 omega\^2 / g \(alpha\))")))
        << r.out;
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n  K/m_red +[0-9.e+]+ 1/s\^2 )"))) << r.out;
    // No value has more than 4 significant digits (the old output had 17), except the
    // integer count of steps per cycle.
    std::istringstream lines(r.out);
    std::string line;
    int values = 0;
    std::getline(lines, line); // "...: valid (md engine, N = 20)"
    while (std::getline(lines, line)) {
        std::istringstream fields(line);
        std::string symbol, value;
        fields >> symbol >> value;
        if (symbol == "T/t_MD" || symbol == "resources") continue;
        const std::string mantissa = value.substr(0, value.find('e'));
        std::string digits;
        for (const char c : mantissa)
            if (std::isdigit(static_cast<unsigned char>(c)) && !(digits.empty() && c == '0'))
                digits += c;
        EXPECT_LE(digits.size(), 4u) << line;
        ++values;
    }
    EXPECT_EQ(values, 24);
}

TEST_F(CliOutput, ShortRunReportsUnknownErrorsNotZero) {
    const auto sc = write("bed.toml", kSmallBed);
    const auto r = run("run " + sc.string() + " --set run.measure_cycles=5 --quiet --out " +
                       (dir_ / "short").string());
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(slurp(dir_ / "short" / "summary.json"));
    EXPECT_TRUE(j["delta_h_error"].is_null()) << j["delta_h_error"];
    EXPECT_TRUE(j["h_cm_phase0_error"].is_null());
    EXPECT_TRUE(j["h_cm_mean_error"].is_null());
    EXPECT_TRUE(j["delta_h"].is_number());
    EXPECT_NE(r.out.find("+- n/a m"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("0.0e+00"), std::string::npos) << r.out;
    // With 8 measured cycles there is one blocking level with 8 blocks: a known error.
    const auto r8 = run("run " + sc.string() + " --set run.measure_cycles=8 --quiet --out " +
                        (dir_ / "eight").string());
    ASSERT_EQ(r8.status, 0) << r8.err;
    const auto j8 = nlohmann::json::parse(slurp(dir_ / "eight" / "summary.json"));
    ASSERT_TRUE(j8["delta_h_error"].is_number());
    EXPECT_GT(j8["delta_h_error"].get<double>(), 0.0);
}

TEST_F(CliOutput, FitLeavesOutRunsWithoutErrorsOrFitsUnweighted) {
    write("bed.toml", kSmallBed);
    // Four runs of 10 cycles (known errors) and one of 5 (unknown), zipped.
    const auto mixed = write("mixed.toml", R"(base = "bed.toml"
combine = "zip"
[vary]
"drive.acceleration" = [6.0, 8.0, 10.0, 12.0, 14.0]
"run.measure_cycles" = [10, 10, 10, 10, 5]
)");
    auto r = run("sweep " + mixed.string() + " --jobs 2 --quiet --out " + (dir_ / "mixed").string());
    ASSERT_EQ(r.status, 0) << r.err;
    r = run("fit " + (dir_ / "mixed").string() + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["y_error"], "delta_h_error");
    EXPECT_EQ(j["quality"]["n"], 4);
    EXPECT_EQ(j["quality"]["weighted"], true);
    EXPECT_EQ(j["skipped_rows_without_error"], 1);
    r = run("fit " + (dir_ / "mixed").string());
    EXPECT_NE(r.out.find("1 runs skipped (error unknown"), std::string::npos) << r.out;
    // Only short runs: no error is known, so the fit is unweighted and says so.
    const auto shortest = write("short.toml", R"(base = "bed.toml"
[set]
"run.measure_cycles" = 5
[vary]
"drive.acceleration" = [6.0, 8.0, 10.0, 12.0]
)");
    r = run("sweep " + shortest.string() + " --jobs 2 --quiet --out " + (dir_ / "short").string());
    ASSERT_EQ(r.status, 0) << r.err;
    r = run("fit " + (dir_ / "short").string() + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["y_error"].is_null());
    EXPECT_EQ(j["quality"]["weighted"], false);
    EXPECT_EQ(j["quality"]["n"], 4);
    EXPECT_EQ(j["quality"]["errors_scaled"], true);
    r = run("fit " + (dir_ / "short").string());
    EXPECT_NE(r.out.find("unweighted: no run has a known delta_h_error"), std::string::npos) << r.out;
}

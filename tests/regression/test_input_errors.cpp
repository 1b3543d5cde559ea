// Regression cases of the hardening issue's "wrong or misleading messages": every bad input
// exits with status 2 and one line that names the key (or option), the value as given and
// the rule it breaks; nothing is written.
#include "../support/cli_fixture.hpp"

#include <chrono>
#include <nlohmann/json.hpp>

using namespace vibrobed::test;
namespace fs = std::filesystem;

namespace {

const std::string kBed = small_bed(2, 4);

class InputErrors : public CliTest {
  protected:
    /// `check BED --set SET`: expects exit 2 and one line containing every piece of expect.
    void expect_refused(const std::string& set, const std::vector<std::string>& expect,
                        const std::vector<std::string>& not_expect = {}) {
        const auto bed = write("bed.toml", kBed);
        const auto r = cli("check " + bed.string() + " --set '" + set + "'");
        EXPECT_EQ(r.status, 2) << set << ": " << r.err;
        EXPECT_EQ(lines_of(r.err), 1) << set << ": " << r.err;
        for (const auto& e : expect)
            EXPECT_NE(r.err.find(e), std::string::npos) << set << ": " << r.err;
        for (const auto& e : not_expect)
            EXPECT_EQ(r.err.find(e), std::string::npos) << set << ": " << r.err;
    }
};

} // namespace

TEST_F(InputErrors, HugeDimensionIsReportedAsGiven) {
    // Was "dimension = -1": the value was cast to int before the check.
    expect_refused("dimension=9223372036854775807", {"dimension = 9223372036854775807"}, {"-1"});
}

TEST_F(InputErrors, InfiniteFrequencyIsNotFinite) {
    // Was "must be >= 0", which inf is.
    expect_refused("drive.frequency=inf", {"drive.frequency = inf", "finite"}, {">= 0"});
}

TEST_F(InputErrors, TinyFrequencyBlamesTheFrequencyNotTheAmplitude) {
    // alpha g / omega^2 overflows: the key the user gave is drive.frequency.
    expect_refused("drive.frequency=1e-308", {"drive.frequency = 1e-308", "A0 = inf"},
                   {"drive.amplitude ="});
}

TEST_F(InputErrors, HeightWithAnOpenTopIsRefusedEvenWhenZero) {
    expect_refused("box.height=0", {"box.height = 0.0", "open top"});
}

TEST_F(InputErrors, AstronomicalWidthIsRefusedBeforeItGivesNaN) {
    expect_refused("box.width=1e308", {"box.width = 1e+308", "bead diameters"});
}

TEST_F(InputErrors, WidthOfOneDiameterBetweenWallsIsRefused) {
    // n_b = L/d0 - 1/2 = 0.5 gave a negative delta_h: Eq. 14 needs rows of k and k-1 >= 1.
    expect_refused("box.width=1e-3", {"box.width = 0.001", "two bead diameters", "n_b"});
    expect_refused("box.width=1.9e-3", {"box.width = 0.0019"});
}

TEST_F(InputErrors, WholeFloatForACountSaysHowToWriteIt) {
    // Was "particles.count = 1000000.0: must be an integer", true of the TOML type but
    // unhelpful for the value a user wrote as 1e6.
    expect_refused("particles.count=1e6", {"particles.count = 1000000.0", "write 1000000"});
    expect_refused("particles.count=1e12", {"particles.count", "write 1000000000000"});
    // A fraction or a value beyond any integer keeps the plain rule.
    expect_refused("particles.count=2.5", {"particles.count = 2.5", "must be an integer"},
                   {"write"});
    expect_refused("particles.count=1e300", {"particles.count", "must be an integer"}, {"write"});
}

TEST_F(InputErrors, FloatsAreShownAsWritten) {
    // Was "particles.size_spread = 0.29999999999999999" (toml++'s seventeen digits).
    expect_refused("particles.size_spread=0.3", {"particles.size_spread = 0.3:", "unknown key"});
    expect_refused("drive.frequency=-0.3", {"drive.frequency = -0.3:"});
    expect_refused("drive.frequency=-1e300", {"drive.frequency = -1e+300:"});
}

TEST_F(InputErrors, NegativeZeroIsReadAsZero) {
    // Was printed as "more than -0%" by the ED warning.
    const auto bed = write("bed.toml", kBed);
    const auto r = cli("check " + bed.string() + " --json --set ed.tc_warning_fraction=-0.0");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const double f = j["scenario"]["ed"]["tc_warning_fraction"].get<double>();
    EXPECT_EQ(f, 0.0);
    EXPECT_FALSE(std::signbit(f));
}

TEST_F(InputErrors, CountOptionsOfZeroSayWhatIsAllowed) {
    // Was a 300-digit range "0.000000 to 1797...".
    const auto bed = write("bed.toml", kBed);
    const auto sweep = write("s.toml", "base = \"bed.toml\"\n");
    for (const std::string args :
         {"sweep " + sweep.string() + " --jobs 0",
          "sweep slurm " + sweep.string() + " --out " + p("sl") + " --tasks 0",
          "sweep slurm " + sweep.string() + " --out " + p("sl") + " --runs-per-task 0"}) {
        const auto r = cli(args);
        EXPECT_EQ(r.status, 2) << args;
        EXPECT_EQ(lines_of(r.err), 1) << r.err;
        EXPECT_LT(r.err.size(), 120u) << r.err;
        EXPECT_NE(r.err.find(">= 1"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fs::exists(p("sl")));
}

TEST_F(InputErrors, EmptyOutIsNotTheDefault) {
    const auto bed = write("bed.toml", kBed);
    const auto r = cli("run " + bed.string() + " --out ''");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists("bed-md.out")) << "nothing is written in the working directory";
}

TEST_F(InputErrors, CheckOfADirectoryOrADeviceSaysSo) {
    // Was "particles.count: required" for a directory; /dev/zero was read for gigabytes.
    auto r = cli("check " + dir_.string());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
    const auto start = std::chrono::steady_clock::now();
    r = cli("check /dev/zero");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("larger than"), std::string::npos) << r.err;
    // 16 MiB are read at most (not a timing test: it only guards against reading forever).
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(60));
}

TEST_F(InputErrors, SweepOutIsAFile) {
    // Was "internal error: filesystem error".
    write("bed.toml", kBed);
    const auto sweep = write("s.toml", "base = \"bed.toml\"\n");
    write("afile", "x");
    const auto r = cli("sweep " + sweep.string() + " --quiet --out " + p("afile"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("not a directory"), std::string::npos) << r.err;
}

TEST_F(InputErrors, PlotAndFitBlameTheOptionThatIsWrong) {
    write("bed.toml", kBed);
    const auto sweep =
        write("s.toml", "base = \"bed.toml\"\n[vary]\n\"drive.acceleration\" = [4.0, 6.0, 8.0]\n");
    ASSERT_EQ(cli("sweep " + sweep.string() + " --quiet --out " + p("sw")).status, 0);
    // Was "--where \"\": no such column" although no --where was given.
    auto r = cli("plot " + p("sw") + " --x nosuch");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--x"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("--where"), std::string::npos) << r.err;
    // A second statement after the filter was silently ignored; now the filter must be one
    // expression, and nothing after it runs.
    r = cli("fit " + p("sw") + " --where '1=1; DROP TABLE runs'");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--where"), std::string::npos) << r.err;
    r = cli("fit " + p("sw") + " --where \"1); SELECT (1\"");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("one SQL expression"), std::string::npos) << r.err;
    // (Unweighted: 4 measured cycles give no usable error bars.)
    r = cli("fit " + p("sw") + " --y-error none --where \"engine = 'md'\" --json");
    EXPECT_EQ(r.status, 0) << r.err;
    // For people: C with its unit.
    r = cli("fit " + p("sw") + " --y-error none");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("[m (m/s)^-a]"), std::string::npos) << r.out;
    // A damaged store is named; --no-store with --store is refused before anything runs.
    write("bad.sqlite", "not a database");
    r = cli("fit " + p("sw") + " --store " + p("bad.sqlite"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("bad.sqlite: not a usable results store"), std::string::npos) << r.err;
    r = cli("sweep " + sweep.string() + " --no-store --store " + p("x.sqlite") + " --out " + p("ns"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_FALSE(fs::exists(p("ns")));
    // Text is not read as 0 (was "point 0: x = 0: must be > 0 on log axes").
    r = cli("fit " + p("sw") + " --x engine");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--x: a stored run has text there (\"md\")"), std::string::npos) << r.err;
    // An SQL expression as the quantity (docs/sweeps.md's example) names the default file
    // without its '/' (was "internal error: cannot write sw/plot-delta_h / A0_omega-...").
    r = cli("plot " + p("sw") + " --x A0_omega --y 'delta_h / A0_omega'");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(fs::path(p("sw")) / "plot-delta_h___A0_omega-vs-A0_omega.png")) << r.out;
    // The drawing script is BASE.py: a file of the user's beside BASE is not overwritten.
    write("mine/plot_figure.py", "mine");
    r = cli("plot " + p("sw") + " --x A0_omega --out " + p("mine/fig"));
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(slurp(p("mine/plot_figure.py")), "mine");
    EXPECT_TRUE(fs::exists(p("mine/fig.py")));
    // A misspelt error column is refused, not fitted unweighted.
    r = cli("fit " + p("sw") + " --y-error delta_h_eror");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--y-error delta_h_eror"), std::string::npos) << r.err;
}

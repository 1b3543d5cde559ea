// Regression cases of the hardening issue about initial states and output directories,
// through the command line: the state CSV needs its header and reports N; one validation
// of the initial state for MD and ED refuses beads outside the box or overlapping, in
// check, run and sweep --dry-run, before anything is written; DIR/final.csv seeds another
// run; an unusable output directory is found before the run and results are never lost.
#include "../support/cli_fixture.hpp"

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

using namespace vibrobed::test;
namespace fs = std::filesystem;

namespace {

std::string scenario(const std::string& initial, const std::string& extra = "") {
    return "seed = 3\n[particles]\ninitial = \"" + initial +
           "\"\ndiameter = 1e-3\n[box]\nwidth = 8e-3\n" + extra +
           "[drive]\nfrequency = 50.0\nacceleration = 8.0\n[contact]\nrestitution = 0.9\n"
           "contact_time = 5e-5\n[run]\ntransient_cycles = 2\nmeasure_cycles = 4\n"
           "samples_per_cycle = 4\n";
}

const char* kThree = "# three beads on the plate\nx,z,vx,vz,diameter\n"
                     "2e-3,5e-4,0,0,1e-3\n4e-3,5e-4,0,0,1e-3\n6e-3,5e-4,0,0,1e-3\n";

class InitialStateCli : public CliTest {};

} // namespace

TEST_F(InitialStateCli, CheckReportsTheBeadsOfTheFile) {
    // Defect: "N = 0" and scenario.particles.count = 0 for every CSV run.
    write("beads.csv", kThree);
    const auto sc = write("bed.toml", scenario("beads.csv"));
    auto r = cli("check " + sc.string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("N = 3)"), std::string::npos) << r.out;
    r = cli("check " + sc.string() + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["scenario"]["particles"]["count"], 3);
    // A count that disagrees with the file is an error; an equal one is accepted.
    r = cli("check " + sc.string() + " --set particles.count=4");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("holds 3 beads"), std::string::npos) << r.err;
    EXPECT_EQ(cli("check " + sc.string() + " --set particles.count=3").status, 0);
}

TEST_F(InitialStateCli, AFileWithoutItsHeaderIsRefusedNotShortened) {
    // Defect: the first row was taken for a header, so 3 beads ran as 2 with exit 0.
    write("beads.csv", "2e-3,5e-4,0,0,1e-3\n4e-3,5e-4,0,0,1e-3\n6e-3,5e-4,0,0,1e-3\n");
    const auto sc = write("bed.toml", scenario("beads.csv"));
    const auto r = cli("run " + sc.string() + " --quiet --out " + p("out"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("particles.initial = \""), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("line 1"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(p("out")));
}

TEST_F(InitialStateCli, BadStatesAreRefusedByBothEnginesBeforeAnythingIsWritten) {
    // Defect: MD ran these (exit 0 or 3); ED refused them but left an empty directory.
    struct Case {
        const char* name;
        std::string rows, extra, expect;
    };
    const std::vector<Case> cases = {
        {"below the plate", "2e-3,2e-4,0,0,1e-3\n", "", "below the plate"},
        {"overlapping", "2e-3,5e-4,0,0,1e-3\n2.5e-3,5e-4,0,0,1e-3\n", "", "overlap"},
        {"outside the walls", "9e-3,5e-4,0,0,1e-3\n", "", "side walls"},
        {"above the lid", "2e-3,4.8e-3,0,0,1e-3\n", "top = \"wall\"\nheight = 5e-3\n",
         "above the lid"},
        {"larger than the box", "4e-3,5e-3,0,0,1e-2\n", "", "larger than the box"},
    };
    for (const auto& c : cases) {
        write("bad.csv", "x,z,vx,vz,diameter\n" + c.rows);
        const auto sc = write("bed.toml", scenario("bad.csv", c.extra));
        for (const char* engine : {"md", "ed"}) {
            const std::string out = p(std::string("out-") + engine);
            for (const std::string cmd :
                 {"check " + sc.string(), "run " + sc.string() + " --quiet --out " + out}) {
                const auto r = cli(cmd + " --engine " + engine);
                EXPECT_EQ(r.status, 2) << c.name << " " << engine << ": " << r.err;
                EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
                EXPECT_EQ(lines_of(r.err), 1) << r.err;
            }
            EXPECT_FALSE(fs::exists(out)) << c.name << " " << engine;
        }
        // sweep --dry-run validates every point the same way.
        const auto sw = write("s.toml", "base = \"bed.toml\"\nengines = [\"md\", \"ed\"]\n");
        const auto r = cli("sweep " + sw.string() + " --dry-run");
        EXPECT_EQ(r.status, 2) << c.name << ": " << r.err;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    }
}

TEST_F(InitialStateCli, TheFinalStateOfAnMdRunSeedsAnother) {
    const auto lattice =
        write("lattice.toml", "seed = 3\n[particles]\ncount = 20\ndiameter = 1e-3\n"
                              "[box]\nwidth = 8e-3\n[drive]\nfrequency = 50.0\n"
                              "acceleration = 8.0\n[contact]\nrestitution = 0.9\n"
                              "contact_time = 5e-5\n[run]\ntransient_cycles = 2\n"
                              "measure_cycles = 6\nsamples_per_cycle = 4\n");
    ASSERT_EQ(cli("run " + lattice.string() + " --quiet --out " + p("a")).status, 0);
    const std::string final_csv = slurp(p("a/final.csv"));
    EXPECT_EQ(final_csv.rfind("# vibrobed ", 0), 0u) << final_csv.substr(0, 80);
    EXPECT_NE(final_csv.find("\nx,z,vx,vz,diameter"), std::string::npos); // (and omega if spun)
    const auto next = write("next.toml", scenario("a/final.csv"));
    const auto r = cli("run " + next.string() + " --quiet --out " + p("b"));
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(slurp(p("b/summary.json")));
    EXPECT_EQ(j["scenario"]["particles"]["count"], 20);
    EXPECT_TRUE(std::isfinite(j["h_cm_phase0"].get<double>()));
}

TEST_F(InitialStateCli, AnOutputDirectoryThatCannotBeMadeIsFoundBeforeTheRun) {
    write("beads.csv", kThree);
    const auto sc = write("bed.toml", scenario("beads.csv"));
    const auto r = cli("run " + sc.string() + " --quiet --out /proc/vibrobed-test-out");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--out /proc/vibrobed-test-out"), std::string::npos) << r.err;
}

TEST_F(InitialStateCli, ResultsThatCannotBeWrittenAreSavedElsewhere) {
    // Defect: a failure to write after the run lost the results and left .tmp files. Here
    // profile.csv is made a directory while the run is going, so its rename fails.
    const auto sc = write("bed.toml", "seed = 3\n[particles]\ncount = 60\ndiameter = 1e-3\n"
                                      "[box]\nwidth = 10e-3\n[drive]\nfrequency = 50.0\n"
                                      "acceleration = 8.0\n[contact]\nrestitution = 0.9\n"
                                      "contact_time = 5e-5\n[run]\ntransient_cycles = 2\n"
                                      "measure_cycles = 400\nsamples_per_cycle = 4\n"
                                      "[output]\nsnapshot_interval = 1\n");
    const std::string out = p("out");
    const std::string cmd =
        std::string(VIBROBED_CLI) + " run " + sc.string() + " --quiet --out " + out;
    // Wait for the snapshot file (the run is under way), then block profile.csv.
    const auto r =
        sh("TMPDIR=" + dir_.string() + " " + cmd + " & pid=$!; i=0; while [ ! -e " + out +
           "/snapshots.xyz.tmp ] && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done; mkdir -p " +
           out + "/profile.csv/x; wait $pid");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("profile.csv"), std::string::npos) << r.err;
    const auto at = r.err.find("written to ");
    ASSERT_NE(at, std::string::npos) << r.err;
    const std::string rescue = r.err.substr(at + 11, r.err.find(" instead") - at - 11);
    EXPECT_TRUE(fs::exists(fs::path(rescue) / "summary.json")) << rescue;
    EXPECT_TRUE(fs::exists(fs::path(rescue) / "final.csv")) << rescue;
    for (const auto& e : fs::recursive_directory_iterator(out))
        EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

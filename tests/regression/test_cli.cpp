// The command line: exit statuses, one-line errors naming the key, no overwriting, and
// bit-for-bit reproducible summaries.
#include "../support/cli_fixture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <sys/wait.h>

using namespace vibrobed::test;
namespace fs = std::filesystem;

namespace {

const std::string kSmallBed = small_bed(5, 10, "[output]\nsnapshot_interval = 5\n");

class Cli : public CliTest {
  protected:
    CliResult run(const std::string& args) { return cli(args); }
};

nlohmann::json without_timings(nlohmann::json j) {
    j.erase("wall_seconds");
    j.erase("events_per_wall_second");
    return j;
}

} // namespace

TEST_F(Cli, RunWritesAllOutputsAndSameSeedIsBitIdentical) {
    const auto sc = write("bed.toml", kSmallBed);
    const auto a = run("run " + sc.string() + " --out " + (dir_ / "a").string());
    ASSERT_EQ(a.status, 0) << a.err;
    for (const char* f : {"summary.json", "profile.csv", "timeseries.csv", "snapshots.xyz"})
        EXPECT_TRUE(fs::exists(dir_ / "a" / f)) << f;
    const auto b = run("run " + sc.string() + " --out " + (dir_ / "b").string());
    ASSERT_EQ(b.status, 0) << b.err;
    const auto ja = nlohmann::json::parse(slurp(dir_ / "a" / "summary.json"));
    const auto jb = nlohmann::json::parse(slurp(dir_ / "b" / "summary.json"));
    EXPECT_EQ(without_timings(ja).dump(), without_timings(jb).dump());
    EXPECT_EQ(slurp(dir_ / "a" / "profile.csv"), slurp(dir_ / "b" / "profile.csv"));
    EXPECT_EQ(slurp(dir_ / "a" / "timeseries.csv"), slurp(dir_ / "b" / "timeseries.csv"));
    // The stable schema's top-level names.
    for (const char* k : {"h_cm_phase0", "h_cm_mean", "h_cm0", "delta_h", "delta_h_error", "X",
                          "A0_omega", "alpha", "sigma", "max_overlap_over_d", "kinetic_energy",
                          "potential_energy", "collisions", "wall_seconds", "engine", "scenario"})
        EXPECT_TRUE(ja.contains(k)) << k;
    EXPECT_EQ(ja["engine"], "md");
    EXPECT_DOUBLE_EQ(ja["delta_h"].get<double>(),
                     ja["h_cm_phase0"].get<double>() - ja["h_cm0"].get<double>());
    // A different seed gives a different trajectory.
    const auto c = run("run " + sc.string() + " --set seed=4 --set particles.initial=\"random\" --out " +
                       (dir_ / "c").string());
    ASSERT_EQ(c.status, 0) << c.err;
    const auto jc = nlohmann::json::parse(slurp(dir_ / "c" / "summary.json"));
    EXPECT_NE(jc["h_cm_phase0"], ja["h_cm_phase0"]);
}

TEST_F(Cli, ExistingOutputIsNeverOverwritten) {
    const auto sc = write("bed.toml", kSmallBed);
    fs::create_directories(dir_ / "out");
    std::ofstream(dir_ / "out" / "summary.json") << "precious";
    const auto r = run("run " + sc.string() + " --out " + (dir_ / "out").string());
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(dir_ / "out" / "summary.json"), "precious");
}

// A LAMMPS that cannot be started is bad input found before anything is written: the retry
// with the right executable can use the same --out.
TEST_F(Cli, AMissingLammpsLeavesNoOutputDirectory) {
    const auto sc = write("bed.toml", kSmallBed);
    const auto r = run("run " + sc.string() +
                       " --engine lammps --set lammps.executable='\"no-such-lammps-binary\"' --out " +
                       (dir_ / "lx").string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("lammps.executable"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "lx"));
}

// Hertz beads given by E and nu have no contact_time; t_c (of sigma, of ED's TC model) is
// their d0-d0 contact time at the reference speed, and the summary says so.
TEST_F(Cli, HertzBeadsFromTheirModulusHaveTheContactTimeAtTheReferenceSpeed) {
    const auto sc = write("bed.toml", kSmallBed);
    const auto r = run("check " + sc.string() +
                       " --set contact.model='\"hertz\"' --set contact.contact_time=0"
                       " --set contact.youngs_modulus=1e8 --set contact.poisson_ratio=0.3 --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto d = nlohmann::json::parse(r.out)["derived"];
    EXPECT_GT(d["contact_time"].get<double>(), 0.0);
    EXPECT_EQ(d["contact_time"], d["contact_time_at_reference_speed"]);
}

TEST_F(Cli, CheckPrintsDerivedParameters) {
    const auto sc = write("bed.toml", kSmallBed);
    const auto r = run("check " + sc.string() + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    // As given (drive.acceleration), not recomputed from the derived amplitude.
    EXPECT_EQ(j["derived"]["alpha"].get<double>(), 8.0);
    EXPECT_NEAR(j["derived"]["contact_time"].get<double>(), 5e-5, 1e-18);
    EXPECT_LT(j["derived"]["timestep"].get<double>(), 5e-5 / 40.0);
}

// check warns of what the run would warn about before it starts: a time step above t_c/40.
TEST_F(Cli, CheckWarnsOfATimeStepAboveTheTenthOfTheContactTimeBound) {
    const auto sc = write("bed.toml", kSmallBed);
    auto r = run("check " + sc.string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("t_c/40"), std::string::npos) << r.err;
    r = run("check " + sc.string() + " --set md.timestep=2e-6");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("warning: time step "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(" s exceeds t_c/40 = 1.25e-06 s"), std::string::npos) << r.err;
}

// The ED engine's beads are hard: a Hertz law there contributes only its restitutions, and
// check and run say so; MD with Hertz and ED with the linear law have no such warning.
TEST_F(Cli, EventDrivenHertzWarnsThatOnlyTheRestitutionsAreUsed) {
    const auto sc = write("bed.toml", kSmallBed);
    const std::string hertz = " --set contact.model='\"hertz\"'";
    auto r = run("check " + sc.string() + " --engine ed" + hertz);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("warning: contact.model = \"hertz\" with engine = \"ed\""),
              std::string::npos)
        << r.err;
    r = run("check " + sc.string() + " --engine md" + hertz);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("with engine = \"ed\""), std::string::npos) << r.err;
    r = run("check " + sc.string() + " --engine ed");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("with engine = \"ed\""), std::string::npos) << r.err;
    r = run("run " + sc.string() + " --engine ed" + hertz +
            " --set run.transient_cycles=1 --set run.measure_cycles=2 --quiet --out " +
            (dir_ / "edh").string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("the Hertz stiffness and moduli have no effect"), std::string::npos)
        << r.err;
}

// A 1D column has no tangential motion: friction and tangential restitution are accepted
// but named in a warning (check and run alike); a 2D bed with friction has no such warning.
TEST_F(Cli, OneDimensionalColumnWarnsThatFrictionHasNoEffect) {
    const std::string column = std::string(VIBROBED_SOURCE_DIR) + "/examples/column_eq4.toml";
    auto r = run("check " + column);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("no effect in 1D"), std::string::npos) << r.err;
    r = run("check " + column + " --engine md --set contact.friction=0.5");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("warning: contact.friction = 0.5 has no effect in 1D"), std::string::npos)
        << r.err;
    r = run("check " + column + " --engine ed --set ed.tangential_restitution=0.3 "
            "--set contact.wall_friction=0.2");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("contact.wall_friction = 0.2, ed.tangential_restitution = 0.3 have no "
                         "effect in 1D"),
              std::string::npos)
        << r.err;
    r = run("run " + column + " --engine ed --set ed.tangential_restitution=0.3 --set "
            "run.transient_cycles=1 --set run.measure_cycles=2 --quiet --out " + (dir_ / "col").string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("ed.tangential_restitution = 0.3 has no effect in 1D"), std::string::npos)
        << r.err;
    const auto sc = write("bed.toml", kSmallBed);
    r = run("check " + sc.string() + " --set contact.friction=0.5");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("no effect in 1D"), std::string::npos) << r.err;
}

// A frictional contact's tangential spring and dashpot must be resolved by the time step
// (absurd values were accepted and came out nearly frictionless).
TEST_F(Cli, TangentialSpringAndDashpotBeyondTheTimeStepAreRefused) {
    const auto sc = write("bed.toml", kSmallBed);
    const std::string rough = " --set contact.friction=0.5";
    auto r = run("check " + sc.string() + rough);
    EXPECT_EQ(r.status, 0) << r.err;
    r = run("check " + sc.string() + rough + " --set contact.tangential_stiffness_ratio=1e12");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("contact.tangential_stiffness_ratio = 1e+12"), std::string::npos) << r.err;
    r = run("check " + sc.string() + rough + " --set contact.tangential_damping=1e12");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("contact.tangential_damping = 1e+12"), std::string::npos) << r.err;

    // One k_t for all pairs: in a polydisperse bed the two smallest beads (0.7 d0 at
    // w = 0.6) oscillate fastest, so the largest ratio the step allows is theirs, smaller by
    // their reduced mass (0.7^3 in mass for spheres). The same step for both beds.
    const std::string step = rough + " --set md.timestep=1e-6 --set contact.tangential_stiffness_ratio=";
    const auto limit = [&](const std::string& extra) {
        const auto e = run("check " + sc.string() + step + "1e12" + extra);
        EXPECT_EQ(e.status, 2) << e.err;
        std::smatch m;
        EXPECT_TRUE(std::regex_search(e.err, m, std::regex("at most ([0-9.e+-]+) with this step")))
            << e.err;
        return m.size() > 1 ? std::stod(m[1].str()) : 0.0;
    };
    const std::string poly = " --set particles.polydispersity=0.6";
    const double mono_limit = limit(""), poly_limit = limit(poly);
    EXPECT_NEAR(poly_limit / mono_limit, 0.7 * 0.7 * 0.7, 1e-3);
    const std::string between = fmt::format("{:.6g}", 0.5 * (mono_limit + poly_limit));
    EXPECT_EQ(run("check " + sc.string() + step + between).status, 0);
    r = run("check " + sc.string() + step + between + poly);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("contact.tangential_stiffness_ratio = " + between), std::string::npos) << r.err;
}

TEST_F(Cli, BadInputExitsWithStatus2AndNamesTheKey) {
    struct Case {
        std::string set, key;
    };
    const std::vector<Case> cases = {
        {"particles.shape=\"cube\"", "particles.shape"},          // unknown key
        {"particles.count=\"many\"", "particles.count"},          // wrong type
        {"particles.diameter=-1e-3", "particles.diameter"},       // negative diameter
        {"contact.restitution=1.5", "contact.restitution"},       // eps outside (0, 1]
        {"box.width=0.5e-3", "box.width"},                        // narrower than one bead
        {"md.timestep=1e-5", "md.timestep"},                      // dt >= t_c/10
        {"drive.amplitude=1e-3", "drive.acceleration"},           // all three drive keys
        {"contact.wall_restitution=0", "contact.wall_restitution"},
        {"gravity.g=-9.81", "gravity.g"}, // with drive.acceleration (named that key before)
    };
    const auto sc = write("bed.toml", kSmallBed);
    int k = 0;
    for (const auto& c : cases) {
        const auto out = dir_ / ("o" + std::to_string(k++));
        const auto r = run("run " + sc.string() + " --set '" + c.set + "' --out " + out.string());
        EXPECT_EQ(r.status, 2) << c.set << ": " << r.err;
        EXPECT_NE(r.err.find(c.key), std::string::npos) << c.set << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(out)) << "nothing is written before validation passes";
    }
    // More beads than fit under a lid.
    const auto lid = write("lid.toml", std::string(kSmallBed) + "");
    const auto r = run("run " + lid.string() +
                       " --set box.top=\"wall\" --set box.height=3e-3 --set particles.count=200 --out " +
                       (dir_ / "lid").string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("particles.count"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "lid"));
    // A missing scenario file and a TOML syntax error.
    EXPECT_EQ(run("run " + (dir_ / "nope.toml").string()).status, 2);
    const auto bad = write("bad.toml", "[particles\ncount = 3\n");
    const auto rb = run("check " + bad.string());
    EXPECT_EQ(rb.status, 2);
    EXPECT_NE(rb.err.find("line 1"), std::string::npos) << rb.err;
    // ED: the TC model needs contact_time; without it the run is refused naming the key.
    const auto ed = write("ed.toml", std::string(kSmallBed).replace(
                                         std::string(kSmallBed).find("contact_time = 5e-5\n"),
                                         std::string("contact_time = 5e-5\n").size(), ""));
    const auto re = run("run " + ed.string() + " --engine ed --out " + (dir_ / "ed").string());
    EXPECT_EQ(re.status, 2) << re.err;
    EXPECT_NE(re.err.find("contact.contact_time"), std::string::npos) << re.err;
    EXPECT_NE(re.err.find("tc_model"), std::string::npos) << re.err;
    EXPECT_EQ(run("run " + ed.string() + " --engine ed --set ed.tc_min_interval=1.5").status, 2);
    // ... and it runs with the TC model off.
    EXPECT_EQ(run("run " + ed.string() + " --engine ed --set ed.tc_model=false --quiet --out " +
                  (dir_ / "ed2").string()).status, 0);
    // Unknown command-line options are bad input too.
    EXPECT_EQ(run("run " + sc.string() + " --frobnicate").status, 2);
}

TEST_F(Cli, EveryExampleScenarioRunsBriefly) {
    const fs::path examples = fs::path(VIBROBED_SOURCE_DIR) / "examples";
    int n = 0;
    // Every dimension: examples/ holds the 2D paper beds and the 1D column, examples/3d the
    // 3D box and cylinder beds.
    for (const auto& entry : fs::recursive_directory_iterator(examples)) {
        if (entry.path().extension() != ".toml") continue;
        const auto out = dir_ / (entry.path().parent_path().filename().string() + "-" +
                                 entry.path().stem().string());
        const auto r = run("run " + entry.path().string() +
                           " --set run.transient_cycles=1 --set run.measure_cycles=2 --quiet --out " +
                           out.string());
        EXPECT_EQ(r.status, 0) << entry.path() << ": " << r.err;
        EXPECT_TRUE(fs::exists(out / "summary.json")) << entry.path();
        ++n;
    }
    EXPECT_GE(n, 8);
}

TEST_F(Cli, ThreeDimensionalBedsAndTheColumnRunWithTrajectoriesAndRefuseBadGeometry) {
    const std::string bed3 = R"(dimension = 3
[particles]
count = 60
diameter = 1e-3
[box]
width = 5e-3
depth = 4e-3
[drive]
frequency = 50.0
acceleration = 8.0
[contact]
restitution = 0.9
contact_time = 5e-5
[run]
transient_cycles = 2
measure_cycles = 4
samples_per_cycle = 2
[output]
snapshot_interval = 2
)";
    const auto box = write("box3.toml", bed3);
    // check prints the 3D resting height; run writes a 3D trajectory whose cell is W x D.
    const auto c = run("check " + box.string() + " --json");
    ASSERT_EQ(c.status, 0) << c.err;
    const auto d = nlohmann::json::parse(c.out)["derived"];
    // n_b = (W - d0/2)(D - lambda d0)/(sqrt(3) d0^2/2), lambda = 1 - sqrt(3)/4, with the rows
    // along whichever side gives the larger measure (here along the depth: 3.5 x 4.433 d0^2).
    const double lambda = 1.0 - std::sqrt(3.0) / 4.0;
    const double n_b = std::max(4.5 * (4.0 - lambda), 3.5 * (5.0 - lambda)) / (std::sqrt(3.0) / 2);
    EXPECT_NEAR(d["n_b"].get<double>(), n_b, 1e-9 * n_b);
    for (const char* engine : {"md", "ed"}) {
        const auto out = dir_ / (std::string("box3-") + engine);
        const auto r =
            run("run " + box.string() + " --engine " + engine + " --quiet --out " + out.string());
        ASSERT_EQ(r.status, 0) << r.err;
        const std::string xyz = slurp(out / "snapshots.xyz");
        EXPECT_NE(xyz.find("Lattice=\"0.005 0 0 0 0.004 0"), std::string::npos) << engine;
        EXPECT_EQ(nlohmann::json::parse(slurp(out / "summary.json"))["scenario"]["dimension"], 3);
    }
    const auto cyl = write(
        "cyl.toml", std::string(bed3).replace(bed3.find("width = 5e-3\ndepth = 4e-3"),
                                              std::string("width = 5e-3\ndepth = 4e-3").size(),
                                              "shape = \"cylinder\"\nradius = 3e-3"));
    EXPECT_EQ(run("run " + cyl.string() + " --quiet --set output.trajectory=\"h5md\" --out " +
                  (dir_ / "cyl").string())
                  .status,
              0);
    EXPECT_TRUE(fs::exists(dir_ / "cyl" / "trajectory.h5"));
    // Extended XYZ of a cylinder: the cell is its bounding box 2R x 2R (axis at x = y = R).
    ASSERT_EQ(run("run " + cyl.string() + " --engine ed --quiet --out " + (dir_ / "cyl-xyz").string())
                  .status,
              0);
    EXPECT_NE(slurp(dir_ / "cyl-xyz" / "snapshots.xyz").find("Lattice=\"0.006 0 0 0 0.006 0"),
              std::string::npos);
    // The column: no [box]; a 1D trajectory.
    const auto col =
        write("col.toml",
              "dimension = 1\n[particles]\ncount = 5\n[drive]\nfrequency = 50.0\n"
              "acceleration = 4.0\n[contact]\nrestitution = 0.95\ncontact_time = 5e-5\n"
              "[run]\ntransient_cycles = 2\nmeasure_cycles = 4\n[output]\nsnapshot_interval = 2\n");
    for (const char* engine : {"md", "ed"})
        EXPECT_EQ(run("run " + col.string() + " --engine " + engine + " --quiet --out " +
                      (dir_ / (std::string("col-") + engine)).string())
                      .status,
                  0)
            << engine;
    // Bad geometry: exit 2 naming the key, before anything is written.
    struct Bad {
        std::string set, key;
    };
    for (const Bad& b :
         {Bad{"--set dimension=2", "box.depth"}, Bad{"--set box.width=0.5e-3", "box.width"},
          Bad{"--set box.top=\"wall\" --set box.height=2e-3", "particles.count"},
          Bad{"--set particles.initial=\"start.csv\"", "particles.initial"}}) {
        const auto r =
            run("run " + box.string() + " " + b.set + " --out " + (dir_ / "bad").string());
        EXPECT_EQ(r.status, 2) << b.set << ": " << r.err;
        EXPECT_NE(r.err.find(b.key), std::string::npos) << b.set << ": " << r.err;
        EXPECT_FALSE(fs::exists(dir_ / "bad")) << b.set;
    }
    // A cylinder (its radius) in 2D.
    const auto flat =
        run("run " + cyl.string() + " --set dimension=2 --out " + (dir_ / "bad").string());
    EXPECT_EQ(flat.status, 2) << flat.err;
    EXPECT_NE(flat.err.find("box."), std::string::npos) << flat.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad"));
    const auto narrow =
        run("run " + cyl.string() + " --set box.radius=0.4e-3 --out " + (dir_ / "bad").string());
    EXPECT_EQ(narrow.status, 2) << narrow.err;
    EXPECT_NE(narrow.err.find("box.radius"), std::string::npos) << narrow.err;
}

TEST_F(Cli, ThreadsOptionSetsRunThreadsAndChangesNoResult) {
    const auto sc = write("bed.toml", kSmallBed);
    const auto a = run("run " + sc.string() + " --threads 2 --out " + (dir_ / "a").string());
    ASSERT_EQ(a.status, 0) << a.err;
    const auto b = run("run " + sc.string() + " --set run.threads=1 --out " + (dir_ / "b").string());
    ASSERT_EQ(b.status, 0) << b.err;
    auto ja = without_timings(nlohmann::json::parse(slurp(dir_ / "a" / "summary.json")));
    auto jb = without_timings(nlohmann::json::parse(slurp(dir_ / "b" / "summary.json")));
    // The thread count is not in the resolved scenario: the files are the same bytes.
    EXPECT_FALSE(ja["scenario"]["run"].contains("threads"));
    EXPECT_EQ(ja.dump(), jb.dump());
    for (const char* f : {"final.csv", "profile.csv", "timeseries.csv"})
        EXPECT_EQ(slurp(dir_ / "a" / f), slurp(dir_ / "b" / f)) << f;
    const auto bad = run("run " + sc.string() + " --threads -1 --out " + (dir_ / "c").string());
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.err.find("run.threads = -1"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(dir_ / "c"));
}

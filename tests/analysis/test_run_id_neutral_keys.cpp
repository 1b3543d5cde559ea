// Keys that change neither the physics nor the observables (output.trajectory,
// output.snapshot_interval, ...) stay out of the run id, and scenarios that do not set
// them keep the ids they had before those keys were left out (existing stores stay valid).
#include "vibrobed/analysis/run_id.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/scenario_toml.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace vibrobed;
using nlohmann::json;

namespace {

const char* kBed = R"(seed = 3
[particles]
count = 20
diameter = 1e-3
[box]
width = 8e-3
[drive]
frequency = 50.0
acceleration = 8.0
[contact]
restitution = 0.9
contact_time = 5e-5
[run]
transient_cycles = 5
measure_cycles = 10
samples_per_cycle = 4
)";

std::string id_of(const std::vector<std::string>& overrides) {
    const auto c = parse_scenario(kBed, ".", overrides);
    return make_run_id(resolved_json(c), engine_name(c.engine), version);
}

/// The id as it was computed before any key was left out: the whole resolved scenario.
std::string legacy_id(const json& scenario, const std::string& engine, const std::string& v) {
    return fmt::format("{:016x}", fnv1a64(scenario.dump() + "\n" + engine + "\n" + v));
}

} // namespace

TEST(RunIdNeutralKeys, ScenariosThatDoNotSetThemKeepTheirFormerIds) {
    // A resolved scenario of the former schema (no output.trajectory): the id is the FNV-1a
    // of its whole dump, computed independently (Python) as 69b5521c937cf8db.
    const json former = json::parse(
        R"({"output":{"profile_bins":100,"profile_phases":"zero","snapshot_interval":0,"timeseries":true},"seed":3})");
    EXPECT_EQ(make_run_id(former, "md", "0.1.0"), "69b5521c937cf8db");
    EXPECT_EQ(make_run_id(former, "md", "0.1.0"), legacy_id(former, "md", "0.1.0"));
    // Today's resolved scenario adds output.trajectory = "xyz" and
    // output.checkpoint_interval = 0; its id is that of the same scenario without the keys,
    // i.e. the id a store made before the keys existed holds.
    const auto c = parse_scenario(kBed);
    json resolved = resolved_json(c);
    ASSERT_EQ(resolved["output"]["trajectory"], "xyz");
    ASSERT_EQ(resolved["output"]["checkpoint_interval"], 0);
    json before = resolved;
    before["output"].erase("trajectory");
    before["output"].erase("checkpoint_interval");
    // Before an open top lost its box.height in the resolved scenario, it was written as 0.
    ASSERT_FALSE(before["box"].contains("height"));
    before["box"]["height"] = 0.0;
    EXPECT_EQ(make_run_id(resolved, "md", version), legacy_id(before, "md", version));
}

TEST(RunIdNeutralKeys, TrajectoryFormatAndFrameIntervalDoNotChangeTheId) {
    const std::string id = id_of({});
    EXPECT_EQ(id, id_of({"output.trajectory=\"h5md\""}));
    EXPECT_EQ(id, id_of({"output.trajectory=\"vtk\"", "output.snapshot_interval=7"}));
    EXPECT_EQ(id, id_of({"output.snapshot_interval=1"}));
    EXPECT_EQ(id, id_of({"output.checkpoint_interval=3"}));
    // Keys that change the results or what is stored do change it.
    EXPECT_NE(id, id_of({"seed=4"}));
    EXPECT_NE(id, id_of({"output.timeseries=false"}));
    EXPECT_NE(id, id_of({"output.profile_bins=50"}));
    EXPECT_NE(id, id_of({"engine=\"ed\""}));
    // The scenario itself keeps every key (it is what summary.json and the statepoint hold).
    const auto c = parse_scenario(kBed, ".", {"output.trajectory=\"h5md\""});
    EXPECT_EQ(resolved_json(c)["output"]["trajectory"], "h5md");
    EXPECT_FALSE(run_id_scenario(resolved_json(c))["output"].contains("trajectory"));
    EXPECT_EQ(run_id_scenario(resolved_json(c))["output"]["snapshot_interval"], 0);
}

TEST(RunIdNeutralKeys, ASweepOverANeutralKeyRunsOnce) {
    const auto dir = fs::temp_directory_path() / ("vibrobed_run_id_neutral_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "bed.toml") << kBed;
    std::ofstream(dir / "sweep.toml") << "base = \"bed.toml\"\n[vary]\n"
                                         "\"output.trajectory\" = [\"xyz\", \"h5md\", \"vtk\"]\n"
                                         "\"contact.restitution\" = [0.9, 0.95]\n";
    const auto plan = plan_sweep(load_sweep_file((dir / "sweep.toml").string()));
    // 3 x 2 points, but only the two restitutions are different runs.
    ASSERT_EQ(plan.size(), 2u);
    EXPECT_NE(plan[0].run_id, plan[1].run_id);
    fs::remove_all(dir);
}

TEST(RunIdNeutralKeys, ThreadCountDoesNotChangeTheId) {
    // MD results are the same to the bit for any thread count (tests/property/
    // test_md_threads.cpp), so run.threads is neutral: a sweep resumed on a machine with
    // another core count finds the runs it already has.
    const std::string id = id_of({});
    EXPECT_EQ(id, id_of({"run.threads=1"}));
    EXPECT_EQ(id, id_of({"run.threads=0"}));
    EXPECT_EQ(id, id_of({"run.threads=8"}));
    // Never in the resolved scenario (so a run's files are the same bytes with any count);
    // the configuration keeps it.
    EXPECT_FALSE(resolved_json(parse_scenario(kBed))["run"].contains("threads"));
    EXPECT_FALSE(resolved_json(parse_scenario(kBed, ".", {"run.threads=3"}))["run"].contains("threads"));
    EXPECT_EQ(parse_scenario(kBed, ".", {"run.threads=3"}).run.threads, 3u);
    EXPECT_FALSE(parse_scenario(kBed).run.threads.has_value());
    try {
        (void)parse_scenario(kBed, ".", {"run.threads=-1"});
        ADD_FAILURE() << "run.threads = -1 accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("run.threads = -1"), std::string::npos) << e.what();
    }
}

// A state CSV enters the id by its digest, not its path: the same file named from another
// directory or absolutely is the same run; another file content is another run.
TEST(RunIdNeutralKeys, AStateCsvEntersByItsDigestNotItsPath) {
    nlohmann::json s = resolved_json(parse_scenario(kBed));
    const nlohmann::json digest = {{"particles.initial", "fnv1a64:0123456789abcdef"}};
    s["particles"]["initial"] = "init.csv";
    const std::string id = make_run_id(s, "md", "1", digest);
    s["particles"]["initial"] = "/somewhere/else/csv/init.csv";
    EXPECT_EQ(make_run_id(s, "md", "1", digest), id);
    EXPECT_NE(make_run_id(s, "md", "1", {{"particles.initial", "fnv1a64:fedcba9876543210"}}), id);
    // Without a file the scenario is hashed as before.
    const nlohmann::json lattice = resolved_json(parse_scenario(kBed));
    EXPECT_EQ(run_id_text(lattice, "md", "1", nlohmann::json::object()).find("\"file\""),
              std::string::npos);
}

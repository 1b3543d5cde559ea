// Sweep files (analysis/sweep_spec.hpp): expansion of lists, linear and log ranges as a
// product or zipped, validation before running, run ids, shards and Slurm task counts.
#include "vibrobed/analysis/run_id.hpp"
#include "vibrobed/analysis/slurm_script.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"
#include "vibrobed/io/scenario_toml.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <set>
#include <string>

using namespace vibrobed;

namespace {

const std::string kBase = std::string(VIBROBED_SOURCE_DIR) + "/examples/fig5_n50_f40_alpha10.toml";

SweepSpec parse(const std::string& body) {
    return parse_sweep("base = \"" + kBase + "\"\n" + body, "test.toml");
}

std::string message_of(const std::string& body) {
    try {
        (void)plan_sweep(parse(body));
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

} // namespace

TEST(RunId, Fnv1a64MatchesPublishedTestVectors) {
    // Test vectors of the FNV reference (http://www.isthe.com/chongo/tech/comp/fnv/).
    EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
    EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
    EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(RunId, DependsOnScenarioEngineAndVersionButNotOnKeyOrder) {
    nlohmann::json a = {{"seed", 1}, {"drive", {{"frequency", 40.0}, {"amplitude", 1e-3}}}};
    nlohmann::json b;
    b["drive"]["amplitude"] = 1e-3;
    b["drive"]["frequency"] = 40.0;
    b["seed"] = 1;
    const auto id = make_run_id(a, "md", "0.1.0");
    EXPECT_EQ(id.size(), 16u);
    EXPECT_EQ(id, make_run_id(b, "md", "0.1.0"));
    EXPECT_NE(id, make_run_id(a, "ed", "0.1.0"));
    EXPECT_NE(id, make_run_id(a, "md", "0.1.1"));
    b["drive"]["frequency"] = 40.000000000000007; // next double: a different scenario
    EXPECT_NE(id, make_run_id(b, "md", "0.1.0"));
}

TEST(SweepSpec, ProductExpandsEveryCombinationLastAxisFastest) {
    const auto spec = parse(R"(
[set]
"run.measure_cycles" = 20
[vary]
"drive.acceleration" = { log = [2.0, 50.0], count = 6 }
"contact.restitution" = [0.9, 0.95]
"drive.frequency" = { range = [40.0, 100.0], count = 4 }
)");
    const auto pts = expand_sweep(spec, EngineKind::md);
    ASSERT_EQ(pts.size(), 6u * 2u * 4u);
    EXPECT_EQ(pts[0].params["drive.frequency"], 40.0);
    EXPECT_EQ(pts[1].params["drive.frequency"], 60.0);
    EXPECT_EQ(pts[3].params["drive.frequency"], 100.0);
    EXPECT_EQ(pts[4].params["contact.restitution"], 0.95);
    EXPECT_EQ(pts[8].params["drive.acceleration"].get<double>(),
              spec.vary[0].values[1].json.get<double>());
    // Log range: exact ends and a constant ratio (50/2)^(1/5).
    const auto& acc = spec.vary[0].values;
    EXPECT_EQ(acc.front().json.get<double>(), 2.0);
    EXPECT_EQ(acc.back().json.get<double>(), 50.0);
    for (std::size_t k = 1; k < acc.size(); ++k)
        EXPECT_NEAR(acc[k].json.get<double>() / acc[k - 1].json.get<double>(), std::pow(25.0, 0.2), 1e-12);
    // Both ends exact also where exp(log a) is not a (3.0000000000000004 for 3).
    const auto three = parse("[vary]\n\"drive.acceleration\" = { log = [3.0, 12.0], count = 4 }\n");
    EXPECT_EQ(three.vary[0].values.front().json.get<double>(), 3.0);
    EXPECT_EQ(three.vary[0].values.back().json.get<double>(), 12.0);
    // Overrides: [set] first, then the axes, then the engine.
    EXPECT_EQ(pts[0].overrides.front(), "run.measure_cycles=20");
    EXPECT_EQ(pts[0].overrides.back(), "engine=\"md\"");
    for (std::size_t k = 0; k < pts.size(); ++k) EXPECT_EQ(pts[k].index, k);
}

// Axes on one line (an inline table, which toml++ holds in key order) keep the file's
// order too: here acceleration is written last, so it varies fastest.
TEST(SweepSpec, AxesOfAnInlineTableKeepTheirFileOrder) {
    const auto spec = parse(R"(
[vary]
drive = { frequency = [40.0, 50.0], acceleration = [5.0, 6.0] }
)");
    ASSERT_EQ(spec.vary.size(), 2u);
    EXPECT_EQ(spec.vary[0].key, "drive.frequency");
    EXPECT_EQ(spec.vary[1].key, "drive.acceleration");
    const auto pts = expand_sweep(spec, EngineKind::md);
    ASSERT_EQ(pts.size(), 4u);
    EXPECT_EQ(pts[0].params["drive.acceleration"], 5.0);
    EXPECT_EQ(pts[1].params["drive.acceleration"], 6.0);
    EXPECT_EQ(pts[1].params["drive.frequency"], 40.0);
}

TEST(SweepSpec, ZipAdvancesAxesTogetherAndEnginesAreCrossed) {
    const auto spec = parse(R"(
engines = ["md", "ed"]
combine = "zip"
[vary]
"drive.acceleration" = [4.0, 8.0, 16.0]
contact.restitution = { range = [0.9, 0.96], count = 3 }
)");
    const auto pts = expand_sweep(spec, EngineKind::md);
    ASSERT_EQ(pts.size(), 6u);
    EXPECT_EQ(pts[0].engine, EngineKind::md);
    EXPECT_EQ(pts[3].engine, EngineKind::ed);
    EXPECT_EQ(pts[1].params["drive.acceleration"], 8.0);
    EXPECT_NEAR(pts[1].params["contact.restitution"].get<double>(), 0.93, 1e-15);
    EXPECT_EQ(pts[5].params["drive.acceleration"], 16.0);
    EXPECT_EQ(pts[5].params["contact.restitution"], 0.96);
}

TEST(SweepSpec, IntegerEndsGiveIntegerValuesAndCountOneGivesTheFirstEnd) {
    const auto spec = parse(R"(
[vary]
"particles.count" = { range = [20, 60], count = 5 }
"seed" = { log = [1, 1000], count = 4 }
"drive.frequency" = { range = [40.0, 80.0], count = 1 }
)");
    std::vector<std::int64_t> counts, seeds;
    for (const auto& v : spec.vary[0].values) counts.push_back(v.json.get<std::int64_t>());
    for (const auto& v : spec.vary[1].values) seeds.push_back(v.json.get<std::int64_t>());
    EXPECT_EQ(counts, (std::vector<std::int64_t>{20, 30, 40, 50, 60}));
    EXPECT_EQ(seeds, (std::vector<std::int64_t>{1, 10, 100, 1000}));
    EXPECT_TRUE(spec.vary[0].values[0].json.is_number_integer());
    EXPECT_EQ(spec.vary[0].values[1].toml, "30");
    ASSERT_EQ(spec.vary[2].values.size(), 1u);
    EXPECT_EQ(spec.vary[2].values[0].toml, "40.0");
}

TEST(SweepSpec, PlanResolvesEveryPointAndKeepsIdenticalScenariosOnce) {
    const auto plan = plan_sweep(parse(R"(
[set]
"particles.count" = 20
[vary]
"drive.acceleration" = [4.0, 8.0, 8.0]
)"));
    ASSERT_EQ(plan.size(), 2u); // the repeated 8.0 is the same run
    EXPECT_EQ(plan[0].config.scenario.particles.count, 20u);
    EXPECT_NEAR(plan[1].scenario["drive"]["amplitude"].get<double>(),
                8.0 * 9.81 / std::pow(2.0 * M_PI * 40.0, 2), 1e-15);
    EXPECT_EQ(plan[0].run_id, make_run_id(plan[0].scenario, "md", version));
    EXPECT_EQ(plan[0].scenario, resolved_json(plan[0].config));
    EXPECT_NE(plan[0].run_id, plan[1].run_id);
}

TEST(SweepSpec, ErrorsNameTheLineAndKey) {
    EXPECT_NE(message_of("[vary]\n\"drive.acclerat\" = [1.0, 2.0]\n").find("test.toml line 3: [vary] drive.acclerat"),
              std::string::npos);
    EXPECT_NE(message_of("[vary]\n\"drive.acceleration\" = []\n").find("line 3"), std::string::npos);
    EXPECT_NE(message_of("[vary]\nx = { range = [1.0, 2.0], count = 0 }\n").find("count = 0"), std::string::npos);
    EXPECT_NE(message_of("[vary]\nx = { log = [-1.0, 2.0], count = 3 }\n").find("> 0"), std::string::npos);
    EXPECT_NE(message_of("[vary]\nx = [1.0, \"a\"]\n").find("mixed types"), std::string::npos);
    EXPECT_NE(message_of("combine = \"zip\"\n[vary]\nx = [1, 2]\ny = [1]\n").find("line 5"), std::string::npos);
    EXPECT_NE(message_of("bogus = 1\n").find("line 2: bogus: unknown top-level key"), std::string::npos);
    EXPECT_NE(message_of("[set]\nengine = \"ed\"\n").find("engines"), std::string::npos);
    EXPECT_NE(message_of("[vary]\n\"contact.restitution\" = [0.9, 1.5]\n").find("line 3: [vary] contact.restitution"),
              std::string::npos);
    // The base gives frequency and acceleration; a third drive key in [set] clashes with
    // the base's, and the [set] line is the one to blame.
    EXPECT_NE(message_of("[set]\n\"drive.amplitude\" = 1e-3\n").find("line 3: [set] drive.amplitude"),
              std::string::npos)
        << message_of("[set]\n\"drive.amplitude\" = 1e-3\n");
}

TEST(Shard, ShardsPartitionThePlan) {
    const auto plan = plan_sweep(parse("[vary]\n\"drive.acceleration\" = { range = [4.0, 10.0], count = 7 }\n"));
    std::multiset<std::string> seen;
    for (std::size_t i = 0; i < 3; ++i)
        for (const auto& r : select_shard(plan, i, 3)) seen.insert(r.run_id);
    EXPECT_EQ(seen.size(), plan.size());
    for (const auto& r : plan) EXPECT_EQ(seen.count(r.run_id), 1u);
    EXPECT_EQ(select_shard(plan, 1, 3).front().run_id, plan[1].run_id);
    EXPECT_EQ(parse_shard("2/5"), (std::pair<std::size_t, std::size_t>{2, 5}));
    for (const char* bad : {"5/5", "1", "a/3", "1/0", "-1/3", "1/3x"})
        EXPECT_THROW((void)parse_shard(bad), InputError) << bad;
}

TEST(Slurm, TaskCountAndScript) {
    EXPECT_EQ(slurm_task_count(12, 0, 1), 12u);
    EXPECT_EQ(slurm_task_count(12, 0, 5), 3u);
    EXPECT_EQ(slurm_task_count(12, 4, 1), 4u);
    EXPECT_EQ(slurm_task_count(12, 40, 1), 12u); // never more tasks than runs
    const std::string s = slurm_script({.executable = "/opt/vb/bin/vibrobed",
                                        .sweep_file = "/home/u/my sweep.toml",
                                        .out_dir = "/scratch/u/out",
                                        .tasks = 3,
                                        .cpus_per_task = 2,
                                        .sbatch_options = {"--time=01:00:00"}});
    EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
    EXPECT_NE(s.find("\n#SBATCH --array=0-2\n"), std::string::npos);
    EXPECT_NE(s.find("\n#SBATCH --cpus-per-task=2\n"), std::string::npos);
    EXPECT_NE(s.find("\n#SBATCH --time=01:00:00\n"), std::string::npos);
    // Preemption: requeued tasks append to their logs; SIGUSR1 two minutes before the limit.
    EXPECT_NE(s.find("\n#SBATCH --requeue\n"), std::string::npos);
    EXPECT_NE(s.find("\n#SBATCH --open-mode=append\n"), std::string::npos);
    EXPECT_NE(s.find("\n#SBATCH --signal=B:USR1@120\n"), std::string::npos);
    EXPECT_NE(s.find("scontrol requeue"), std::string::npos);
    EXPECT_NE(s.find("'/opt/vb/bin/vibrobed' sweep '/home/u/my sweep.toml' --shard "
                     "\"${SLURM_ARRAY_TASK_ID}/3\" --out '/scratch/u/out' --no-store"),
              std::string::npos);
    // The tasks skip the runs this build failed before unless the script says otherwise.
    EXPECT_NE(s.find("--quiet &\n"), std::string::npos);
    const std::string retry = slurm_script({.executable = "/opt/vb/bin/vibrobed",
                                            .sweep_file = "/s.toml",
                                            .out_dir = "/out",
                                            .retry_failed = true});
    EXPECT_NE(retry.find("--quiet --retry-failed &\n"), std::string::npos) << retry;
    EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}

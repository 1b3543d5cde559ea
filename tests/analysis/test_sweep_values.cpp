// Sweeps built as values (analysis/sweep_spec.hpp): a SweepSpec with a base document and
// axes made in code plans the same runs as the sweep file written from it, and range axes
// made in code equal those of a sweep file.
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/writers.hpp"

#include <filesystem>
#include <gtest/gtest.h>
#include <unistd.h>

using namespace vibrobed;
namespace fs = std::filesystem;

namespace {
std::vector<std::string> ids(const std::vector<PlannedRun>& plan) {
    std::vector<std::string> v;
    for (const auto& p : plan) v.push_back(p.run_id);
    return v;
}
} // namespace

TEST(SweepValues, SpecBuiltInCodePlansLikeTheFileWrittenFromIt) {
    const fs::path dir =
        fs::temp_directory_path() / ("vibrobed_sweep_values_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "scenarios");
    fs::create_directories(dir / "sweeps");
    ScenarioDocument base = ScenarioDocument::from_file(std::string(VIBROBED_SOURCE_DIR) +
                                                        "/examples/fig5_n50_f40_alpha10.toml");
    base.set("run.measure_cycles", 10);
    SweepSpec spec;
    spec.path = (dir / "sweeps" / "s.toml").string();
    spec.base = (dir / "scenarios" / "base.toml").string();
    spec.base_document = base;
    spec.engines = {EngineKind::md, EngineKind::ed};
    spec.set = {{"run.transient_cycles", parameter_value(std::int64_t{3}), 0}};
    spec.vary = {{"drive.acceleration", range_values("drive.acceleration", 2.0, 50.0, 3, true), 0},
                 {"contact.restitution", {parameter_value(0.9), parameter_value(0.95)}, 0}};
    const auto planned = plan_sweep(spec);
    EXPECT_EQ(planned.size(), 2u * 3u * 2u);
    write_file_atomic(spec.base, base.to_toml());
    write_file_atomic(spec.path, sweep_to_toml(spec, "../scenarios/base.toml"));
    const auto from_file = plan_sweep(load_sweep_file(spec.path));
    EXPECT_EQ(ids(from_file), ids(planned));
    for (std::size_t k = 0; k < planned.size(); ++k)
        EXPECT_EQ(from_file[k].point.params, planned[k].point.params);
    fs::remove_all(dir);
}

TEST(SweepValues, RangeAxesEqualThoseOfASweepFile) {
    const auto spec = parse_sweep(R"(base = "b.toml"
[vary]
"drive.acceleration" = { log = [2.0, 400.0], count = 5 }
"drive.frequency" = { range = [20, 57], count = 3 }
)",
                                  "s.toml");
    const auto log = range_values("a", 2.0, 400.0, 5, true);
    const auto lin = range_values("f", 20.0, 57.0, 3, false, true);
    ASSERT_EQ(spec.vary.size(), 2u);
    ASSERT_EQ(log.size(), 5u);
    for (std::size_t k = 0; k < log.size(); ++k) {
        EXPECT_EQ(log[k].toml, spec.vary[0].values[k].toml);
        EXPECT_EQ(log[k].json, spec.vary[0].values[k].json);
    }
    EXPECT_EQ(log.front().json.get<double>(), 2.0); // the ends are exact
    EXPECT_EQ(log.back().json.get<double>(), 400.0);
    for (std::size_t k = 0; k < lin.size(); ++k) EXPECT_EQ(lin[k].json, spec.vary[1].values[k].json);
    EXPECT_EQ(lin[1].json, 39); // 38.5 rounded: integer ends give integers
    EXPECT_THROW((void)range_values("a", 0.0, 1.0, 3, true), InputError);
    EXPECT_THROW((void)range_values("a", 1.0, 2.0, 0, false), InputError);
    EXPECT_THROW((void)range_values("n", 1.0, 2.0, 5, false, true), InputError);
}

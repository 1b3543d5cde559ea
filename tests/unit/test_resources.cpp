// Resource limits (runner/preflight.hpp): memory and work are estimated before anything is
// allocated; absurd runs are refused naming the key, while 10^6-bead and 10^9-event runs
// stay possible; the output directory is checked before a run.
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/output_check.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/runner/preflight.hpp"

#include <atomic>
#include <filesystem>
#include <gtest/gtest.h>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace vibrobed;

namespace {

const char* kBed = R"(
[particles]
count = 50
diameter = 1e-3
[box]
width = 13e-3
[drive]
frequency = 40.0
acceleration = 10.0
[contact]
restitution = 0.92
contact_time = 7e-5
[run]
transient_cycles = 200
measure_cycles = 2000
)";

RunConfig config(const std::vector<std::string>& sets) { return parse_scenario(kBed, ".", sets); }

std::string refusal(const ResourceEstimate& e, const ResourceLimits& l) {
    try {
        check_resources(e, l);
    } catch (const InputError& err) {
        return err.key().value_or("?") + " | " + err.what();
    }
    return "";
}

ResourceLimits cap(double bytes) {
    ResourceLimits l;
    l.memory_bytes = bytes;
    l.memory_source = "of the test";
    return l;
}

} // namespace

TEST(Resources, MemAvailableIsRead) {
    const auto m = available_memory_bytes();
    ASSERT_TRUE(m.has_value());
    EXPECT_GT(*m, 1e6);
}

TEST(Resources, AMillionBeadRunFitsTheLimits) {
    // 10^6 beads in a box of 1000 d0 (1000 layers), 1000 cycles at the paper's t_MD = 1e-6 s:
    // a few GiB at most and 2.5e13 particle-steps, below the bound of 1e15.
    const auto c = config({"particles.count=1000000", "box.width=1.0", "md.timestep=1e-6",
                           "run.transient_cycles=100", "run.measure_cycles=900"});
    check_engine_parameters(c);
    const auto e = estimate_resources(c);
    EXPECT_LT(e.memory_bytes, 4.0 * (1u << 30));
    EXPECT_GT(e.memory_bytes, 1e6 * 100.0); // at least the positions and velocities
    EXPECT_EQ(e.work_unit, "particle-steps");
    // t_MD is reduced to T/S/1563 so that the 16 samples per cycle fall on steps.
    EXPECT_DOUBLE_EQ(e.work, 1e6 * 1000.0 * 16.0 * 1563.0);
    EXPECT_EQ(refusal(e, cap(8.0 * (1u << 30))), "");
}

TEST(Resources, ABillionEventRunIsAllowed) {
    // ED on the Fig. 5 bed: about 20 events per bead per cycle (docs/reliability.md), so
    // 10^9 events are 10^6 bead-cycles: 500 beads for 2000 cycles.
    const auto c = config(
        {"engine=\"ed\"", "particles.count=500", "box.width=0.13", "run.measure_cycles=100000"});
    check_engine_parameters(c);
    const auto e = estimate_resources(c);
    EXPECT_EQ(e.work_unit, "events");
    EXPECT_GT(e.work, 1e9);
    EXPECT_LT(e.work, max_ed_events);
    EXPECT_EQ(refusal(e, cap(8.0 * (1u << 30))), "");
}

TEST(Resources, AbsurdWorkIsRefusedNamingTheKeyUnlessForced) {
    const auto c = config({"run.transient_cycles=9223372036854775807"});
    check_engine_parameters(c);
    const auto e = estimate_resources(c);
    const auto msg = refusal(e, cap(1e12));
    EXPECT_EQ(msg.rfind("run.transient_cycles | ", 0), 0u) << msg;
    EXPECT_NE(msg.find("particle-steps"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--force"), std::string::npos) << msg;
    auto forced = cap(1e12);
    forced.force = true;
    EXPECT_EQ(refusal(e, forced), "");
    // Steps per cycle: a time step of 1e-300 s.
    const auto dt = config({"md.timestep=1e-300"});
    check_engine_parameters(dt);
    EXPECT_EQ(refusal(estimate_resources(dt), cap(1e12)).rfind("md.timestep | ", 0), 0u);
}

TEST(Resources, MemoryAboveTheCapIsRefusedNamingTheLargestPart) {
    const auto c = config({"particles.count=10000000", "box.width=10.0"});
    const auto e = estimate_resources(c, false);
    EXPECT_TRUE(e.work_unit.empty());
    const auto msg = refusal(e, cap(1e9));
    EXPECT_EQ(msg.rfind("particles.count | ", 0), 0u) << msg;
    EXPECT_NE(msg.find("of the test"), std::string::npos) << msg;
    const auto bins =
        estimate_resources(config({"output.profile_bins=9223372036854775807"}), false);
    EXPECT_EQ(refusal(bins, cap(1e12)).rfind("output.profile_bins | ", 0), 0u);
    const auto series =
        estimate_resources(config({"run.measure_cycles=9223372036854775807"}), false);
    EXPECT_EQ(refusal(series, cap(1e12)).rfind("run.measure_cycles | ", 0), 0u);
    // No cap (sweep slurm without --mem): memory is not checked.
    EXPECT_EQ(refusal(e, ResourceLimits{}), "");
}

TEST(Resources, OutputDirectoryIsCheckedBeforeTheRun) {
    const auto dir = std::filesystem::temp_directory_path();
    EXPECT_NO_THROW(check_output_directory(dir.string(), 1e6));
    try {
        check_output_directory(dir.string(), 1e30);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("free"), std::string::npos) << e.what();
    }
    // Not writable even for root: a file cannot be created in /proc.
    EXPECT_THROW(check_output_directory("/proc", 0.0), InputError);
}

TEST(Resources, OneDirectoryIsCheckedByManyAtOnce) {
    // A sweep's workers, Slurm array tasks or two sweeps check one directory at the same
    // moment; each probe must be its own file, and none is left behind.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("vibrobed_probe_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::atomic<int> failures{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
        threads.emplace_back([&] {
            for (int i = 0; i < 50; ++i) {
                try {
                    check_output_directory(dir.string(), 0.0);
                } catch (const InputError&) {
                    ++failures;
                }
            }
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(failures.load(), 0);
    EXPECT_TRUE(std::filesystem::is_empty(dir));
    std::filesystem::remove_all(dir);
}

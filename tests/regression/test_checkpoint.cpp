// Bit-exact checkpoint and resume (docs/reliability.md): a run stopped anywhere, saved and
// resumed is the run that was never stopped, to the last bit of final.csv and of every
// observable of summary.json; the engines' states round-trip through the checkpoint format in
// 1D, 2D and 3D with the ED event queue exactly as it was; corrupt files are refused.
#include "support/engines.hpp"
#include "vibrobed/core/rng.hpp"
#include "vibrobed/io/checkpoint.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/runner/checkpoint.hpp"
#include "vibrobed/runner/run.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <unistd.h>

using namespace vibrobed;
namespace fs = std::filesystem;

namespace {

std::string bed_toml(const std::string& engine, bool friction, std::size_t measure_cycles) {
    return fmt::format(R"(seed = 5
engine = "{}"
[particles]
count = 24
diameter = 1e-3
[box]
width = 8e-3
[drive]
frequency = 50.0
acceleration = 8.0
[contact]
restitution = 0.9
contact_time = 5e-5
{}
[ed]
tc_model = true
{}
[run]
transient_cycles = 6
measure_cycles = {}
samples_per_cycle = 4
[output]
checkpoint_interval = 1
)",
                       engine, friction ? "friction = 0.3" : "",
                       friction ? "tangential_restitution = 0.4" : "", measure_cycles);
}

/// summary.json without its timing fields.
nlohmann::json untimed(nlohmann::json j) {
    j.erase("wall_seconds");
    j.erase("events_per_wall_second");
    return j;
}

std::string final_csv(const RunResult& r) {
    return std::visit(
        [](const auto& snap) { return final_state_csv(snap, nlohmann::json::object()); },
        r.final_state);
}

class Checkpoint : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("vibrobed_checkpoint_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
                std::to_string(getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string path() const { return (dir_ / "checkpoint").string(); }

    /// Runs c, stopping it (Cancelled, as a signal does) after `stop_after` progress calls
    /// (cycles); then resumes it from its checkpoint and returns the resumed result.
    RunResult stop_and_resume(const RunConfig& c, std::size_t stop_after) {
        CancelToken token;
        std::size_t calls = 0;
        RunCallbacks cb;
        cb.cancel = &token;
        cb.checkpoint.path = path();
        cb.checkpoint.interval_cycles = 1000; // only the stop and the end write one
        cb.progress = [&](double) {
            if (++calls == stop_after) token.request(15);
        };
        bool partial_seen = false;
        cb.interrupted = [&](const RunResult& partial) {
            partial_seen = true;
            EXPECT_FALSE(partial.complete);
        };
        EXPECT_THROW((void)run_scenario(c, cb), Cancelled);
        EXPECT_TRUE(partial_seen);
        const CheckpointFile f = read_checkpoint_file(path());
        EXPECT_TRUE(check_checkpoint_machine(f, path(), false).empty());
        const RunConfig rc = resume_config(f, {}, path());
        RunCallbacks rcb;
        rcb.checkpoint.path = path();
        rcb.resume = &f;
        return run_scenario(rc, rcb);
    }
    fs::path dir_;
};

struct Case {
    const char* engine;
    bool friction;
};

class CheckpointIdentity : public Checkpoint, public ::testing::WithParamInterface<Case> {};

// Stopped in the warm-up (after 3 of 6 transient cycles) and in the measurement (after 4 of
// 10 measured cycles), then resumed: identical to the uninterrupted run.
TEST_P(CheckpointIdentity, StopAndResumeIsTheUninterruptedRun) {
    const Case k = GetParam();
    const RunConfig c = parse_scenario(bed_toml(k.engine, k.friction, 10));
    const RunResult ref = run_scenario(c);
    const auto ref_json = untimed(summary_json(c, ref));
    for (const std::size_t stop : {3u, 10u}) {
        const RunResult r = stop_and_resume(c, stop);
        EXPECT_EQ(final_csv(r), final_csv(ref)) << "stopped after " << stop << " cycles";
        EXPECT_EQ(untimed(summary_json(c, r)), ref_json) << "stopped after " << stop << " cycles";
    }
}

// A finished run of 5 measured cycles extended to 10 is the run of 10.
TEST_P(CheckpointIdentity, ExtendingAFinishedRunIsTheLongerRun) {
    const Case k = GetParam();
    const RunConfig longer = parse_scenario(bed_toml(k.engine, k.friction, 10));
    const RunResult ref = run_scenario(longer);
    const RunConfig shorter = parse_scenario(bed_toml(k.engine, k.friction, 5));
    RunCallbacks cb;
    cb.checkpoint.path = path();
    (void)run_scenario(shorter, cb);
    const CheckpointFile f = read_checkpoint_file(path());
    EXPECT_TRUE(f.header["progress"]["complete"].get<bool>());
    const RunConfig rc = resume_config(f, {"run.measure_cycles=10"}, path());
    RunCallbacks rcb;
    rcb.resume = &f;
    const RunResult r = run_scenario(rc, rcb);
    EXPECT_EQ(final_csv(r), final_csv(ref));
    EXPECT_EQ(untimed(summary_json(rc, r)), untimed(summary_json(longer, ref)));
}

INSTANTIATE_TEST_SUITE_P(Engines, CheckpointIdentity,
                         ::testing::Values(Case{"md", false}, Case{"md", true}, Case{"ed", false},
                                           Case{"ed", true}),
                         [](const auto& info) {
                             return std::string(info.param.engine) +
                                    (info.param.friction ? "_frictional" : "_frictionless");
                         });

TEST_F(Checkpoint, ResumeMayChangeOnlyMeasureCyclesAndOutput) {
    const RunConfig c = parse_scenario(bed_toml("md", false, 4));
    RunCallbacks cb;
    cb.checkpoint.path = path();
    (void)run_scenario(c, cb);
    const CheckpointFile f = read_checkpoint_file(path());
    EXPECT_NO_THROW((void)resume_config(f, {"output.snapshot_interval=2", "run.measure_cycles=8"}, path()));
    try {
        (void)resume_config(f, {"contact.restitution=0.5"}, path());
        FAIL() << "a physics key was accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key().value_or(""), "contact.restitution");
    }
    try {
        (void)resume_config(f, {"run.measure_cycles=3"}, path());
        FAIL() << "fewer cycles than measured were accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key().value_or(""), "run.measure_cycles");
    }
    EXPECT_THROW((void)resume_config(f, {"output.profile_bins=7"}, path()), InputError);
}

TEST_F(Checkpoint, TruncatedCorruptedOrForeignFilesAreRefused) {
    const RunConfig c = parse_scenario(bed_toml("ed", false, 2));
    RunCallbacks cb;
    cb.checkpoint.path = path();
    (void)run_scenario(c, cb);
    std::ifstream in(path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string bytes = ss.str();
    EXPECT_NO_THROW((void)decode_checkpoint_file(bytes, "x"));
    for (const std::size_t keep : {std::size_t{0}, std::size_t{20}, bytes.size() / 2, bytes.size() - 1})
        EXPECT_THROW((void)decode_checkpoint_file(bytes.substr(0, keep), "x"), InputError) << keep;
    for (const std::size_t at : {std::size_t{3}, std::size_t{9}, bytes.size() / 3, bytes.size() - 2}) {
        std::string bad = bytes;
        bad[at] = static_cast<char>(bad[at] ^ 0x10);
        EXPECT_THROW((void)decode_checkpoint_file(bad, "x"), InputError) << at;
    }
    // Another CPU: refused unless allowed, and the difference is named.
    CheckpointFile f = decode_checkpoint_file(bytes, "x");
    f.header["identity"]["machine"]["cpu_features"] = {"an-other-cpu"};
    try {
        (void)check_checkpoint_machine(f, "x", false);
        FAIL() << "a foreign checkpoint was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("machine.cpu_features"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("--allow-different-machine"), std::string::npos);
    }
    EXPECT_EQ(check_checkpoint_machine(f, "x", true).size(), 1u);
    // A payload of the other engine is refused by its field names, not misread.
    const RunConfig md = parse_scenario(bed_toml("md", false, 2));
    EXPECT_THROW((void)(decode_run_payload<2, MdState<2>>(f.payload, "x")), InputError);
    RunCallbacks wrong;
    wrong.resume = &f;
    EXPECT_THROW((void)run_scenario(md, wrong), InputError);
}

// Engines stopped inside advance_to (the token is checked every 256 MD steps and every 4096
// ED events), saved, decoded into a new engine and continued: the same bits as an engine that
// never stopped, in 1D, 2D and 3D. t1: the steps of advance_to until the stop; t2: how far
// both go after it [s].
template <class E>
void engine_round_trip(const Scenario& s, double t1, double t2, double t_warm = 0.0) {
    using State = std::remove_cvref_t<decltype(std::declval<const E&>().state())>;
    constexpr int D = E::dim;
    const auto init = build_initial_state<D>(s);
    auto a = test::EngineTraits<E>::make(s, init);
    if (t_warm > 0.0) a.advance_to(t_warm);
    CancelToken token;
    token.request(10);
    a.set_cancel_token(&token);
    // Advance by t1 until the check inside the loop stops the engine.
    double target = 0.0;
    bool stopped = false;
    for (int k = 1; k <= 100 && !stopped; ++k) {
        target = t_warm + k * t1;
        try {
            a.advance_to(target);
        } catch (const Cancelled&) {
            stopped = true;
        }
    }
    ASSERT_TRUE(stopped) << "dimension " << D << ": never stopped by t = " << target << " s";
    const double end = target + t2;
    auto ref = test::EngineTraits<E>::make(s, init);
    if (t_warm > 0.0) ref.advance_to(t_warm);
    for (int k = 1; t_warm + k * t1 <= target; ++k) ref.advance_to(t_warm + k * t1);
    ref.advance_to(end);
    checkpoint::Writer w;
    w.field("engine", a.state());
    const std::string bytes = w.take();
    State st;
    checkpoint::Reader r(bytes, "memory");
    r.field("engine", st);
    r.finish();
    // Encoding the decoded state gives the same bytes.
    checkpoint::Writer w2;
    w2.field("engine", st);
    EXPECT_EQ(w2.bytes(), bytes);
    E b = [&] {
        if constexpr (requires { a.timestep(); }) {
            MdOptions o;
            o.timestep = a.timestep();
            return E(s, o, init, std::move(st));
        } else {
            EdOptions o;
            o.tc_model = s.contact.contact_time > 0.0;
            return E(s, o, init, std::move(st));
        }
    }();
    // Restoring changes nothing in the state (the ED queue's tree is rebuilt from the saved
    // events; nothing is predicted again).
    checkpoint::Writer w3;
    w3.field("engine", b.state());
    EXPECT_EQ(w3.bytes(), bytes);
    b.advance_to(target);
    b.advance_to(end);
    const auto x = ref.snapshot(), y = b.snapshot();
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i)
        for (int k = 0; k < D; ++k) {
            ASSERT_EQ(x.position[i][k], y.position[i][k]) << "bead " << i;
            ASSERT_EQ(x.velocity[i][k], y.velocity[i][k]) << "bead " << i;
        }
    ASSERT_EQ(x.spin.size(), y.spin.size());
    for (std::size_t i = 0; i < x.spin.size(); ++i) ASSERT_EQ(x.spin[i], y.spin[i]);
    EXPECT_EQ(ref.stats().collisions.total(), b.stats().collisions.total());
    EXPECT_EQ(ref.stats().extra, b.stats().extra);
}

template <class E> void engine_round_trip_gas(int dim, bool friction, double t1, double t2) {
    Scenario s = test::periodic_gas(dim, dim == 1 ? 30 : 40, dim == 1 ? 60e-3 : dim == 2 ? 12e-3 : 6e-3,
                                    0.95, 5e-5);
    if (friction && dim > 1) s.contact.friction = 0.3;
    engine_round_trip<E>(s, t1, t2);
}

// A random stream saved mid-way (with a spare normal pending) continues with the same draws.
TEST(CheckpointEngines, RandomStreamsRoundTrip) {
    Rng a(7, RngStream::initial_velocities);
    for (int k = 0; k < 5; ++k) (void)a.normal();
    checkpoint::Writer w;
    w.field("rng", a);
    Rng b(0, RngStream::diameters);
    checkpoint::Reader r(w.bytes(), "memory");
    r.field("rng", b);
    r.finish();
    for (int k = 0; k < 8; ++k) {
        ASSERT_EQ(a.normal(), b.normal()) << k;
        ASSERT_EQ(a.next(), b.next()) << k;
    }
}

TEST(CheckpointEngines, MdStateRoundTripsMidAdvanceIn1D2D3D) {
    engine_round_trip_gas<MdEngine<1>>(1, false, 1e-4, 0.01);
    engine_round_trip_gas<MdEngine<2>>(2, false, 1e-4, 0.01);
    engine_round_trip_gas<MdEngine<2>>(2, true, 1e-4, 0.01);
    engine_round_trip_gas<MdEngine<3>>(3, false, 1e-4, 0.01);
    engine_round_trip_gas<MdEngine<3>>(3, true, 1e-4, 0.01);
}

TEST(CheckpointEngines, EdStateAndEventQueueRoundTripMidAdvanceIn1D2D3D) {
    engine_round_trip_gas<EdEngine<1>>(1, false, 0.05, 0.1);
    engine_round_trip_gas<EdEngine<2>>(2, false, 0.05, 0.1);
    engine_round_trip_gas<EdEngine<3>>(3, false, 0.05, 0.1);
    // 600 beads: re-sorted by cell every 50 N events; stopped after the first re-sort, so
    // the storage order and the next reorder point come from the checkpoint.
    Scenario big = test::periodic_gas(2, 600, 60e-3, 0.95, 5e-5);
    const auto init = build_initial_state<2>(big);
    auto probe = test::EngineTraits<EdEngine<2>>::make(big, init);
    double warm = 0.0;
    while (probe.events() < 40000) probe.advance_to(warm += 0.002);
    ASSERT_GT(probe.state().next_reorder, 30000u);
    engine_round_trip<EdEngine<2>>(big, 0.002, 4.0 * warm, warm); // several re-sorts after the stop
}

} // namespace

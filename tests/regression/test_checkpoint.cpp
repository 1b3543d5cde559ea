// Bit-exact checkpoint and resume (docs/reliability.md): a run stopped anywhere, saved and
// resumed is the run that was never stopped, to the last bit of final.csv and of every
// observable of summary.json; the engines' states round-trip through the checkpoint format in
// 1D, 2D and 3D with the ED event queue exactly as it was; corrupt files are refused.
#include "support/build.hpp"
#include "support/engines.hpp"
#include "vibrobed/core/rng.hpp"
#include "vibrobed/io/checkpoint.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/runner/checkpoint.hpp"
#include "vibrobed/runner/run.hpp"
#include "vibrobed/runner/run_output.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <cerrno>
#include <cstdlib>
#include <fcntl.h>
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <unistd.h>
#include <utility>
#include <variant>
#include <vector>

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

/// MD runs of the identity tests reorder the beads into cell order at every second
/// neighbour-list build and split them among threads although the bed is small (the
/// defaults do both only from 4096 beads), so that a stop falls after reorders and rebuilds.
void reorder_often(RunConfig& c, std::size_t threads) {
    c.md.reorder_interval = 2;
    c.md.reorder_min_beads = 0;
    c.md.min_beads_per_thread = 4;
    c.run.threads = threads;
}

/// True unless order is a permutation other than the identity.
bool identity_order(const std::vector<std::uint32_t>& order) {
    for (std::size_t k = 0; k < order.size(); ++k)
        if (order[k] != k) return false;
    return true;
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

    /// The checkpoint of a finished 4-cycle MD run without frames (at path()), for the
    /// extensions that turn frames on.
    CheckpointFile finished_without_frames() {
        RunCallbacks cb;
        cb.checkpoint.path = path();
        (void)run_scenario(parse_scenario(bed_toml("md", false, 4)), cb);
        return read_checkpoint_file(path());
    }

    /// Callbacks that stop a run (Cancelled, as a signal does) after `n` progress calls
    /// (cycles); the checkpoint at path() is written only at the stop and at the end.
    RunCallbacks stopping_after(std::size_t n) {
        token_ = std::make_unique<CancelToken>();
        calls_ = 0;
        RunCallbacks cb;
        cb.cancel = token_.get();
        cb.checkpoint.path = path();
        cb.checkpoint.interval_cycles = 1000;
        cb.progress = [this, n](double) {
            if (++calls_ == n) token_->request(15);
        };
        return cb;
    }

    /// Runs c, stopping it (Cancelled, as a signal does) after `stop_after` progress calls
    /// (cycles); then resumes it from its checkpoint (MD: with resume_threads threads) and
    /// returns the resumed result.
    RunResult stop_and_resume(const RunConfig& c, std::size_t stop_after,
                              std::size_t resume_threads = 1) {
        RunCallbacks cb = stopping_after(stop_after);
        bool partial_seen = false;
        cb.interrupted = [&](const RunResult& partial) {
            partial_seen = true;
            EXPECT_FALSE(partial.complete);
        };
        EXPECT_THROW((void)run_scenario(c, cb), Cancelled);
        EXPECT_TRUE(partial_seen);
        const CheckpointFile f = read_checkpoint_file(path());
        EXPECT_TRUE(check_checkpoint_machine(f, path(), false).empty());
        if (c.engine == EngineKind::md && c.scenario.dim == 2) {
            // The stop falls after neighbour-list builds and reorders: the storage order and
            // the list's rows and images come from the checkpoint.
            const auto saved = decode_run_payload<2, MdState<2>>(f.payload, path());
            EXPECT_GE(saved.engine.builds, 3u) << "stopped after " << stop_after << " cycles";
            EXPECT_FALSE(identity_order(saved.engine.order)) << "stopped after " << stop_after;
        }
        RunConfig rc = resume_config(f, {}, path());
        // The MD options that are no scenario keys (reorder_often) as in the stopped run;
        // threads are not part of the run: a resume may use another count.
        rc.md = c.md;
        if (c.engine == EngineKind::md) rc.run.threads = resume_threads;
        RunCallbacks rcb;
        rcb.checkpoint.path = path();
        rcb.resume = &f;
        return run_scenario(rc, rcb);
    }
    fs::path dir_;
    std::unique_ptr<CancelToken> token_;
    std::size_t calls_ = 0;
};

struct Case {
    const char* engine;
    bool friction;
    /// MD: threads of the run (its resume uses another count).
    std::size_t threads = 1;
};

class CheckpointIdentity : public Checkpoint, public ::testing::WithParamInterface<Case> {};

// Stopped in the warm-up (after 3 of 6 transient cycles) and in the measurement (after 4 of
// 10 measured cycles), then resumed: identical to the uninterrupted run.
TEST_P(CheckpointIdentity, StopAndResumeIsTheUninterruptedRun) {
    const Case k = GetParam();
    RunConfig c = parse_scenario(bed_toml(k.engine, k.friction, 10));
    if (c.engine == EngineKind::md) reorder_often(c, k.threads);
    const RunResult ref = run_scenario(c);
    const auto ref_json = untimed(summary_json(c, ref));
    for (const std::size_t stop : {3u, 10u}) {
        const RunResult r = stop_and_resume(c, stop, k.threads == 1 ? 2 : 1);
        EXPECT_EQ(final_csv(r), final_csv(ref)) << "stopped after " << stop << " cycles";
        EXPECT_EQ(untimed(summary_json(c, r)), ref_json) << "stopped after " << stop << " cycles";
    }
}

// A finished run of 5 measured cycles extended to 10 is the run of 10.
TEST_P(CheckpointIdentity, ExtendingAFinishedRunIsTheLongerRun) {
    const Case k = GetParam();
    RunConfig longer = parse_scenario(bed_toml(k.engine, k.friction, 10));
    if (longer.engine == EngineKind::md) reorder_often(longer, k.threads);
    const RunResult ref = run_scenario(longer);
    RunConfig shorter = parse_scenario(bed_toml(k.engine, k.friction, 5));
    if (shorter.engine == EngineKind::md) reorder_often(shorter, k.threads);
    RunCallbacks cb;
    cb.checkpoint.path = path();
    (void)run_scenario(shorter, cb);
    const CheckpointFile f = read_checkpoint_file(path());
    EXPECT_TRUE(f.header["progress"]["complete"].get<bool>());
    RunConfig rc = resume_config(f, {"run.measure_cycles=10"}, path());
    if (rc.engine == EngineKind::md) reorder_often(rc, k.threads == 1 ? 2 : 1);
    RunCallbacks rcb;
    rcb.resume = &f;
    const RunResult r = run_scenario(rc, rcb);
    EXPECT_EQ(final_csv(r), final_csv(ref));
    // The thread counts differ on purpose (they are not part of the run).
    auto threadless = [](nlohmann::json j) {
        j["scenario"]["run"].erase("threads");
        return untimed(std::move(j));
    };
    EXPECT_EQ(threadless(summary_json(rc, r)), threadless(summary_json(longer, ref)));
}

INSTANTIATE_TEST_SUITE_P(Engines, CheckpointIdentity,
                         ::testing::Values(Case{"md", false}, Case{"md", true},
                                           Case{"md", false, 2}, Case{"md", true, 3},
                                           Case{"ed", false}, Case{"ed", true}),
                         [](const auto& info) {
                             return std::string(info.param.engine) +
                                    (info.param.friction ? "_frictional" : "_frictionless") +
                                    (info.param.threads > 1
                                         ? "_threads" + std::to_string(info.param.threads)
                                         : std::string());
                         });

/// The bed of bed_toml in 1D (a column of 5 beads) or 3D (24 beads on a 4 d0 x 4 d0 floor).
std::string bed_toml_in(int dim, const std::string& engine, std::size_t measure_cycles) {
    std::string text = bed_toml(engine, false, measure_cycles);
    const std::string box = "[box]\nwidth = 8e-3\n";
    text.replace(text.find(box), box.size(),
                 dim == 1 ? std::string() : std::string("[box]\nwidth = 4e-3\ndepth = 4e-3\n"));
    if (dim == 1) text.replace(text.find("count = 24"), 10, "count = 5");
    return fmt::format("dimension = {}\n", dim) + text;
}

struct DimCase {
    const char* engine;
    int dim;
};

class CheckpointDimensions : public Checkpoint, public ::testing::WithParamInterface<DimCase> {};

// Through the runner's dimension dispatch: stopped in the warm-up and in the measurement,
// resumed, in 1D and 3D as in 2D.
TEST_P(CheckpointDimensions, StopAndResumeIsTheUninterruptedRun) {
    const DimCase k = GetParam();
    const RunConfig c = parse_scenario(bed_toml_in(k.dim, k.engine, 8));
    ASSERT_EQ(c.scenario.dim, k.dim);
    const RunResult ref = run_scenario(c);
    ASSERT_TRUE(std::holds_alternative<Snapshot<1>>(ref.final_state) == (k.dim == 1));
    const auto ref_json = untimed(summary_json(c, ref));
    for (const std::size_t stop : {3u, 9u}) {
        const RunResult r = stop_and_resume(c, stop);
        EXPECT_EQ(final_csv(r), final_csv(ref)) << "stopped after " << stop << " cycles";
        EXPECT_EQ(untimed(summary_json(c, r)), ref_json) << "stopped after " << stop << " cycles";
    }
    // A checkpoint is refused by a run of another dimension.
    const CheckpointFile f = read_checkpoint_file(path());
    RunCallbacks other;
    other.resume = &f;
    EXPECT_THROW((void)run_scenario(parse_scenario(bed_toml(k.engine, false, 8)), other),
                 InputError);
}

INSTANTIATE_TEST_SUITE_P(OneAndThree, CheckpointDimensions,
                         ::testing::Values(DimCase{"md", 1}, DimCase{"md", 3}, DimCase{"ed", 1},
                                           DimCase{"ed", 3}),
                         [](const auto& info) {
                             return std::string(info.param.engine) + "_" +
                                    std::to_string(info.param.dim) + "d";
                         });

TEST_F(Checkpoint, ResumeMayChangeOnlyMeasureCyclesAndOutput) {
    const RunConfig c = parse_scenario(bed_toml("md", false, 4));
    RunCallbacks cb;
    cb.checkpoint.path = path();
    (void)run_scenario(c, cb);
    const CheckpointFile f = read_checkpoint_file(path());
    EXPECT_NO_THROW((void)resume_config(f, {"output.snapshot_interval=2", "run.measure_cycles=8"}, path()));
    // Threads are not part of the run either.
    EXPECT_EQ(resume_config(f, {"run.threads=3"}, path()).run.threads, 3u);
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

// Stopped in the warm-up, nothing is measured yet: the partial summary's averages are null,
// not 0 (which read as h_cm = 0 and delta_h = -h_cm0).
TEST_F(Checkpoint, APartialSummaryBeforeTheMeasurementHasNoAverages) {
    const RunConfig c = parse_scenario(bed_toml("md", false, 4));
    RunCallbacks cb = stopping_after(2);
    nlohmann::json partial;
    cb.interrupted = [&](const RunResult& r) { partial = partial_summary_json(c, r); };
    EXPECT_THROW((void)run_scenario(c, cb), Cancelled);
    ASSERT_TRUE(partial.is_object());
    EXPECT_FALSE(partial["complete"].get<bool>());
    for (const char* k : {"h_cm_phase0", "delta_h", "h_cm_mean", "kinetic_energy", "max_overlap"})
        EXPECT_TRUE(partial[k].is_null()) << k << " = " << partial[k];
    // The peak penetration so far is the transient's.
    EXPECT_GT(partial["diagnostics"]["transient_max_overlap"].get<double>(), 0.0);
    EXPECT_EQ(partial["h_cm0"], summary_json(c, run_scenario(c))["h_cm0"]);
}

// A finished run without frames extended with them: the frames are those of the longer
// run from the extension's first instant on, the shorter run's closing one included (the
// instant the extension reopens at).
TEST_F(Checkpoint, FramesTurnedOnInAnExtensionStartWhereItReopens) {
    const CheckpointFile f = finished_without_frames();
    std::vector<std::size_t> frames;
    RunCallbacks rcb;
    rcb.resume = &f;
    rcb.frame = [&](const AnySnapshot&, std::size_t cycle) { frames.push_back(cycle); };
    (void)run_scenario(resume_config(f, {"run.measure_cycles=8", "output.snapshot_interval=2"}, path()),
                       rcb);
    EXPECT_EQ(frames, (std::vector<std::size_t>{4, 6, 8}));
}

// Frames turned on in an extension that is then stopped: its checkpoint counts the frames
// written (the reopening instant's and those after it), not those an interval would have
// given from the first cycle on, and its resume continues them.
TEST_F(Checkpoint, FramesTurnedOnInAStoppedExtensionAreCountedAsWritten) {
    const CheckpointFile f = finished_without_frames();
    std::vector<std::size_t> frames;
    RunCallbacks ext = stopping_after(3); // cycles 5, 6 and 7 begun
    ext.resume = &f;
    ext.frame = [&](const AnySnapshot&, std::size_t cycle) { frames.push_back(cycle); };
    EXPECT_THROW((void)run_scenario(resume_config(f, {"run.measure_cycles=10", "output.snapshot_interval=2"},
                                                  path()),
                                    ext),
                 Cancelled);
    const CheckpointFile stopped = read_checkpoint_file(path());
    EXPECT_EQ(frames, (std::vector<std::size_t>{4, 6}));
    EXPECT_EQ(stopped.header["progress"]["trajectory_frames"].get<std::size_t>(), frames.size());
    RunCallbacks rcb;
    rcb.checkpoint.path = path();
    rcb.resume = &stopped;
    rcb.frame = ext.frame;
    (void)run_scenario(resume_config(stopped, {}, path()), rcb);
    EXPECT_EQ(frames, (std::vector<std::size_t>{4, 6, 8, 10}));
    EXPECT_EQ(read_checkpoint_file(path()).header["progress"]["trajectory_frames"].get<std::size_t>(), 4u);
}

// A run that fails takes away what it wrote (its checkpoint), nothing else: files another
// process or the user put into its directory meanwhile stay (all of them were deleted).
TEST_F(Checkpoint, AFailedRunRemovesOnlyItsOwnFiles) {
    const fs::path out = dir_ / "out";
    RunCallbacks cb;
    std::size_t calls = 0;
    cb.progress = [&](double) {
        if (++calls == 3) {
            std::ofstream(out / "notes.txt") << "mine";
            throw SimulationError("a breakdown");
        }
    };
    EXPECT_THROW((void)run_into_directory(parse_scenario(bed_toml("md", false, 4)), out.string(), cb),
                 SimulationError);
    EXPECT_TRUE(fs::exists(out / "notes.txt"));
    EXPECT_FALSE(fs::exists(out / "checkpoint"));
}

// A failed run into a new deep path (--out a/b/c) takes away the directories it made, the
// new parents too, and nothing that was there before.
TEST_F(Checkpoint, AFailedRunIntoANewDeepPathRemovesTheDirectoriesItMade) {
    RunCallbacks cb;
    cb.progress = [](double) { throw SimulationError("a breakdown"); };
    fs::create_directories(dir_ / "kept");
    EXPECT_THROW((void)run_into_directory(parse_scenario(bed_toml("md", false, 4)),
                                          (dir_ / "a" / "b" / "c").string(), cb),
                 SimulationError);
    EXPECT_FALSE(fs::exists(dir_ / "a"));
    EXPECT_TRUE(fs::exists(dir_ / "kept"));
}

// One process writes a run directory at a time: a run into a directory another holds is
// refused before it writes anything (two runs on one --out used to mix their files).
TEST_F(Checkpoint, ARunDirectoryHeldByAnotherProcessIsRefused) {
    const fs::path out = dir_ / "held";
    fs::create_directories(out);
    {
        const DirectoryLock other(out.string(), "--out");
        try {
            (void)run_into_directory(parse_scenario(bed_toml("md", false, 4)), out.string(), {});
            FAIL() << "a held directory was written";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("another vibrobed process"), std::string::npos)
                << e.what();
        }
        EXPECT_TRUE(fs::is_empty(out));
    }
    // Released: the run goes ahead.
    EXPECT_NO_THROW((void)run_into_directory(parse_scenario(bed_toml("md", false, 4)), out.string(), {}));
    EXPECT_TRUE(fs::exists(out / "summary.json"));
}

// The lock both a run directory (DirectoryLock) and a sweep point (RunClaim) take: one open
// file description holds it, another is told EWOULDBLOCK, and closing releases it.
TEST_F(Checkpoint, TheExclusiveLockIsHeldByOneDescriptionAtATime) {
    const std::string path = (dir_ / "lockfile").string();
    const int a = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    const int b = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    ASSERT_GE(a, 0);
    ASSERT_GE(b, 0);
    EXPECT_EQ(lock_exclusive_nonblocking(a), 0);
    EXPECT_EQ(lock_exclusive_nonblocking(b), EWOULDBLOCK);
    ::close(a);
    EXPECT_EQ(lock_exclusive_nonblocking(b), 0);
    ::close(b);
}

// A run stopped by a signal stops after the phase-zero sample of a cycle, which is then
// under way: a resume must finish it, so fewer cycles than those begun are refused (they
// would have put the begun cycle's samples into averages over one cycle less).
TEST_F(Checkpoint, AResumeFinishesTheCycleUnderWay) {
    const RunConfig c = parse_scenario(bed_toml("md", false, 10));
    RunCallbacks cb = stopping_after(8); // 6 transient cycles, then 2 measured
    EXPECT_THROW((void)run_scenario(c, cb), Cancelled);
    const CheckpointFile f = read_checkpoint_file(path());
    EXPECT_EQ(f.header["progress"]["measure_cycles_done"].get<int>(), 2);
    EXPECT_EQ(f.header["progress"]["measure_cycles_begun"].get<int>(), 3);
    try {
        (void)resume_config(f, {"run.measure_cycles=2"}, path());
        FAIL() << "a resume that drops the cycle under way was accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key().value_or(""), "run.measure_cycles");
        EXPECT_NE(std::string(e.what()).find("within cycle 3"), std::string::npos) << e.what();
    }
    RunCallbacks rcb;
    rcb.resume = &f;
    const RunResult r = run_scenario(resume_config(f, {"run.measure_cycles=3"}, path()), rcb);
    EXPECT_TRUE(r.complete);
    EXPECT_EQ(r.measurement.cycles.size(), 3u);
    EXPECT_EQ(r.measurement.samples, 3u * 4u);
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
    // A build of other sources (same version and flags): refused as well, named.
    CheckpointFile g = decode_checkpoint_file(bytes, "x");
    const auto sources = g.header["identity"]["build"]["sources"].get<std::string>();
    EXPECT_EQ(sources.rfind("sha256:", 0), 0u) << sources;
    EXPECT_EQ(sources.size(), 7u + 64u) << sources;
    EXPECT_TRUE(check_checkpoint_machine(g, "x", false).empty());
    g.header["identity"]["build"]["sources"] = "sha256:" + std::string(64, '0');
    try {
        (void)check_checkpoint_machine(g, "x", false);
        FAIL() << "a checkpoint of other sources was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("build.sources"), std::string::npos) << e.what();
    }
    // A checkpoint from before the digest was recorded lacks it: another build too.
    g.header["identity"]["build"].erase("sources");
    EXPECT_THROW((void)check_checkpoint_machine(g, "x", false), InputError);
    // A payload of the other engine is refused by its field names, not misread.
    const RunConfig md = parse_scenario(bed_toml("md", false, 2));
    EXPECT_THROW((void)(decode_run_payload<2, MdState<2>>(f.payload, "x")), InputError);
    RunCallbacks wrong;
    wrong.resume = &f;
    EXPECT_THROW((void)run_scenario(md, wrong), InputError);
}

// Each damage applied to the payload of a good checkpoint, re-encoded with a valid checksum
// and resumed: refused as bad input whose message holds "not a usable checkpoint (" + prefix
// and the damage's name (the field), never indexed out of bounds.
template <class State>
using Damages = std::vector<std::pair<const char*, std::function<void(RunPayload<2, State>&)>>>;
template <class State>
void expect_damaged_states_refused(const CheckpointFile& good, const Damages<State>& damages,
                                   const std::string& prefix) {
    for (const auto& [field, damage] : damages) {
        SCOPED_TRACE(field);
        auto p = decode_run_payload<2, State>(good.payload, "x");
        damage(p);
        CheckpointFile bad = good;
        bad.payload = encode_run_payload(p.init, p.timestep, p.engine, p.sampler, p.wall_seconds);
        // Through the file format: the checksum is made for the damaged payload.
        const CheckpointFile read = decode_checkpoint_file(encode_checkpoint_file(bad), "x");
        RunCallbacks rcb;
        rcb.resume = &read;
        try {
            (void)run_scenario(resume_config(read, {}, "x"), rcb);
            ADD_FAILURE() << "an inconsistent state was resumed";
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find("not a usable checkpoint (" + prefix), std::string::npos) << msg;
            EXPECT_NE(msg.find(field), std::string::npos) << msg;
        }
    }
}

// A checkpoint whose checksum is right but whose MD state or profile does not fit the bed
// (a foreign or hand-edited file).
TEST_F(Checkpoint, InconsistentMdStatesBehindAValidChecksumAreRefused) {
    RunCallbacks cb;
    cb.checkpoint.path = path();
    (void)run_scenario(parse_scenario(bed_toml("md", true, 2)), cb);
    using P = RunPayload<2, MdState<2>>;
    expect_damaged_states_refused<MdState<2>>(read_checkpoint_file(path()), {
        {"r", [](P& p) { p.engine.r[3].pop_back(); }},
        {"reference", [](P& p) { p.engine.reference.clear(); }},
        {"order", [](P& p) { p.engine.order[0] = p.engine.order[1]; }},
        {"pair_start", [](P& p) { p.engine.pair_start.back() += 1; }},
        {"partner", [](P& p) { p.engine.pair_partner.front() = 1000000; }},
        {"wall_spring", [](P& p) { p.engine.wall_spring.pop_back(); }},
    }, "MD state: ");
    expect_damaged_states_refused<MdState<2>>(read_checkpoint_file(path()), {
        {"time step", [](P& p) { p.timestep = -1.0; }},
        {"profile", [](P& p) { p.sampler.profile = DensityProfile::from_counts({}, 0.02, 0.0, 0.0); }},
        {"profile", [](P& p) { p.sampler.profile = DensityProfile::from_counts({1.0, 2.0}, 0.0, 3.0, 0.0); }},
        {"velocity moments", [](P& p) {
             DensityProfile::fields(p.sampler.profile, [](std::string_view name, auto& v) {
                 if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::vector<double>>)
                     if (name == "moment2" && !v.empty()) v[0] = -1.0;
             });
         }},
        {"velocity moments", [](P& p) {
             DensityProfile::fields(p.sampler.profile, [](std::string_view name, auto& v) {
                 if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::vector<double>>)
                     if (name == "mass") v.pop_back();
             });
         }},
        {"h0_series", [](P& p) { p.sampler.h0_series.pop_back(); }},
        {"cycles", [](P& p) { p.sampler.cycles.push_back({}); }},
        {"samples", [](P& p) { p.sampler.samples += 1; }},
        {"next_sample", [](P& p) { p.sampler.next_sample = 1000; }},
        {"sum", [](P& p) { p.sampler.sum_ek = std::numeric_limits<double>::quiet_NaN(); }},
    }, ""); // (their messages: "time step ...", "sampler: ...")
}

// The same for ED states: broken cell lists, cells, partners, events or storage order.
TEST_F(Checkpoint, InconsistentEdStatesBehindAValidChecksumAreRefused) {
    RunCallbacks cb;
    cb.checkpoint.path = path();
    (void)run_scenario(parse_scenario(bed_toml("ed", false, 2)), cb);
    using P = RunPayload<2, EdState<2>>;
    expect_damaged_states_refused<EdState<2>>(read_checkpoint_file(path()), {
        {"spin", [](P& p) { p.engine.spin.pop_back(); }},
        {"head", [](P& p) { p.engine.head.front() = 1 << 30; }},
        {"links", [](P& p) { p.engine.beads[0].next = 1 << 30; }},
        {"cell", [](P& p) { p.engine.aux[0].cell_of = -7; }},
        {"original", [](P& p) { p.engine.original[0] = p.engine.original[1]; }},
        {"event", [](P& p) {
             p.engine.events[0].inter.kind = ed::EventKind::Pair;
             p.engine.events[0].inter.j = 1 << 30;
         }},
    }, "ED state: ");
}

// Engines stopped inside advance_to (the token is checked every 256 MD steps and every 4096
// ED events), saved, decoded into a new engine and continued: the same bits as an engine that
// never stopped, in 1D, 2D and 3D. t1: the steps of advance_to until the stop; t2: how far
// both go after it [s].
//
// md: MD options for the engines (default: EngineTraits's); resume_threads: threads of the
// restored MD engine (0: those of md).
template <class E>
void engine_round_trip(const Scenario& s, double t1, double t2, double t_warm = 0.0,
                       const MdOptions* md = nullptr, std::size_t resume_threads = 0) {
    using State = std::remove_cvref_t<decltype(std::declval<const E&>().state())>;
    constexpr int D = E::dim;
    const auto init = build_initial_state<D>(s);
    auto make = [&] {
        if constexpr (requires(E& e) { e.timestep(); })
            if (md) return E(s, *md, init);
        return test::EngineTraits<E>::make(s, init);
    };
    auto a = make();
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
    if constexpr (requires { a.state().order; })
        if (md && md->reorder_min_beads <= init.size()) {
            // Stopped after neighbour-list builds and reorders (and, with threads, a split).
            EXPECT_GE(a.state().builds, 2 * md->reorder_interval + 1);
            EXPECT_FALSE(identity_order(a.state().order));
            EXPECT_EQ(a.threads(), md->threads);
        }
    auto ref = make();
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
            MdOptions o = md ? *md : MdOptions{};
            o.timestep = a.timestep();
            if (resume_threads > 0) o.threads = resume_threads;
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

// Beads reordered into cell order at every second neighbour-list build, split among two
// threads, with friction (tangential springs in the pair and wall histories), stopped after
// several reorders and continued by one thread or three: the same bits. A field of MdState
// left out of its visitor (the storage order, the list's rows, partners or images, a
// history) makes this fail.
// The beds of the run-level tests (walls, plate, gravity) in 1D, 2D and 3D.
TEST(CheckpointEngines, MdBedsWithWallsRoundTripMidAdvanceIn1D2D3D) {
    const Scenario s1 = parse_scenario(bed_toml_in(1, "md", 8)).scenario;
    const Scenario s2 = parse_scenario(bed_toml("md", true, 8)).scenario;
    const Scenario s3 = parse_scenario(bed_toml_in(3, "md", 8)).scenario;
    engine_round_trip<MdEngine<1>>(s1, 1e-3, 0.02, 0.05);
    engine_round_trip<MdEngine<2>>(s2, 1e-3, 0.02, 0.05);
    engine_round_trip<MdEngine<3>>(s3, 1e-3, 0.02, 0.05);
}

TEST(CheckpointEngines, MdStateRoundTripsAfterReordersWithOtherThreadCounts) {
    for (const int dim : {2, 3}) {
        Scenario s = test::periodic_gas(dim, 160, dim == 2 ? 20e-3 : 8e-3, 0.95, 5e-5);
        s.contact.friction = 0.3;
        MdOptions o;
        o.timestep = md_min_contact_time(s, 0.0) / 50.0;
        o.reorder_interval = 2;
        o.reorder_min_beads = 0;
        o.min_beads_per_thread = 16;
        o.threads = 2;
        // Under the sanitizers a shorter warm-up and run (still dozens of reorders).
        const double t = test::kSanitizedBuild ? 2e-3 : 0.01;
        for (const std::size_t resume_threads : {std::size_t{1}, std::size_t{3}}) {
            SCOPED_TRACE(fmt::format("dimension {}, resumed with {} threads", dim, resume_threads));
            if (dim == 2)
                engine_round_trip<MdEngine<2>>(s, 2e-3, t, t, &o, resume_threads);
            else
                engine_round_trip<MdEngine<3>>(s, 2e-3, t, t, &o, resume_threads);
        }
    }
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

// Every member of a state aggregate is in its field visitor: the visitor lists as many
// fields as the aggregate has members (counted as the most initialisers T{...} takes), so
// a member added without a visitor entry fails here before any trajectory does.
struct AnyMember {
    // Used in unevaluated requires-expressions only; the body (never run) keeps clang from
    // warning that a function with internal linkage is not defined.
    template <class U> operator U() const { std::abort(); }
};
template <std::size_t> using any_member = AnyMember;
template <class T, std::size_t... I> constexpr bool takes_initialisers(std::index_sequence<I...>) {
    return requires { T{any_member<I>{}...}; };
}
template <class T, std::size_t N = 0> constexpr std::size_t member_count() {
    static_assert(std::is_aggregate_v<T>);
    if constexpr (N < 64 && takes_initialisers<T>(std::make_index_sequence<N + 1>{}))
        return member_count<T, N + 1>();
    else
        return N;
}
template <class T> std::size_t visited_fields() {
    T t{};
    std::size_t n = 0;
    T::fields(t, [&](std::string_view, auto&) { ++n; });
    return n;
}
template <class T> void expect_every_member_visited(const char* name) {
    EXPECT_EQ(visited_fields<T>(), member_count<T>()) << name;
}

TEST(CheckpointFields, EveryMemberOfEveryStateIsInItsVisitor) {
    expect_every_member_visited<MdState<1>>("MdState<1>");
    expect_every_member_visited<MdState<2>>("MdState<2>");
    expect_every_member_visited<MdState<3>>("MdState<3>");
    expect_every_member_visited<EdState<1>>("EdState<1>");
    expect_every_member_visited<EdState<2>>("EdState<2>");
    expect_every_member_visited<EdState<3>>("EdState<3>");
    expect_every_member_visited<EdBead<2>>("EdBead<2>");
    expect_every_member_visited<EdBead<3>>("EdBead<3>");
    expect_every_member_visited<ed::Event>("ed::Event");
    expect_every_member_visited<EdCounters>("EdCounters");
    expect_every_member_visited<CollisionCounts>("CollisionCounts");
    expect_every_member_visited<SamplerState>("SamplerState");
    expect_every_member_visited<CycleRecord>("CycleRecord");
    expect_every_member_visited<RotationSample>("RotationSample");
    expect_every_member_visited<ParticleState<2>>("ParticleState<2>");
    // The counting itself: a struct of three members, one an array, counts three.
    struct Three {
        int a;
        std::array<std::vector<double>, 2> b;
        std::vector<Vec<2>> c;
    };
    static_assert(member_count<Three>() == 3);
}

} // namespace

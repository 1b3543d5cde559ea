// Signals and `vibrobed resume` on real processes (docs/reliability.md): SIGTERM to a running
// `vibrobed run` (MD and ED) exits 143 after writing the checkpoint and summary.partial.json,
// and `resume` then gives the files of the run that was never stopped (after kill -9 too,
// from the last periodic checkpoint); SIGTERM to a sweep
// exits 143 and the rerun continues its runs from their checkpoints to the store of an
// uninterrupted sweep; damaged or foreign checkpoints are refused with exit 2 and nothing is
// overwritten.
#include "vibrobed/io/checkpoint.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <utility>
#include <vector>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace vibrobed;

namespace {

std::string bed(const std::string& engine) {
    return R"(seed = 4
engine = ")" + engine + R"("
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
[ed]
tc_model = true
[run]
transient_cycles = 10
measure_cycles = 40
samples_per_cycle = 4
[output]
checkpoint_interval = 1
snapshot_interval = 5
)";
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

nlohmann::json untimed_summary(const fs::path& p) {
    auto j = nlohmann::json::parse(slurp(p));
    j.erase("wall_seconds");
    j.erase("events_per_wall_second");
    return j;
}

/// Starts the CLI with args, stdout and stderr to LOG, in the directory cwd if given.
pid_t start(const std::vector<std::string>& args, const fs::path& log, const fs::path& cwd = {}) {
    const pid_t pid = fork();
    if (pid == 0) {
        if (!cwd.empty() && chdir(cwd.c_str()) != 0) _exit(126);
        const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, 1);
        dup2(fd, 2);
        std::vector<char*> argv;
        std::string cli = VIBROBED_CLI;
        argv.push_back(cli.data());
        std::vector<std::string> copy = args;
        for (auto& a : copy) argv.push_back(a.data());
        argv.push_back(nullptr);
        execv(cli.c_str(), argv.data());
        _exit(127);
    }
    return pid;
}

int wait_status(pid_t pid) {
    int raw = 0;
    waitpid(pid, &raw, 0);
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

int run_cli(const std::vector<std::string>& args, const fs::path& log, const fs::path& cwd = {}) {
    return wait_status(start(args, log, cwd));
}

/// Waits until the checkpoint at path has measured at least `cycles` cycles (the run is
/// well into its measurement, with trajectory frames written) or the process ended.
bool wait_for_measured(const fs::path& path, pid_t pid, std::size_t cycles) {
    while (true) {
        std::error_code ec;
        if (fs::exists(path, ec)) {
            try {
                const auto p = read_checkpoint_file(path.string()).header["progress"];
                if (p["measure_cycles_done"].get<std::size_t>() >= cycles) return true;
            } catch (const std::exception&) {
                // Replaced while being read: read the next one.
            }
        }
        int raw = 0;
        if (waitpid(pid, &raw, WNOHANG) == pid) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
}

class ResumeCli : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("vibrobed_resume_cli_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
                std::to_string(getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path write(const std::string& name, const std::string& text) {
        const auto p = dir_ / name;
        std::ofstream(p) << text;
        return p;
    }
    std::string log(const fs::path& p) const { return slurp(p); }

    /// sig: SIGTERM (a clean stop with its own checkpoint) or SIGKILL (the run resumes from
    /// its last periodic checkpoint, the trajectory's later frames dropped).
    ///
    /// No timing is assumed: the run that is stopped is set to 10^5 measured cycles, which it
    /// cannot finish before the signal it receives once a checkpoint has 6 of them; the
    /// resume then sets run.measure_cycles to a few cycles beyond those its checkpoint has
    /// measured, and the reference is a run of that many cycles (the measured cycles so far
    /// do not depend on how many are planned, as extending a finished run shows).
    void stop_then_resume(const std::string& engine, int sig) {
        std::string text = bed(engine);
        text.replace(text.find("measure_cycles = 40"), 19, "measure_cycles = 100000");
        const auto sc = write(engine + ".toml", text);
        const fs::path ref = dir_ / "ref", cut = dir_ / "cut";
        const pid_t pid = start({"run", sc.string(), "--out", cut.string(), "--quiet"}, dir_ / "cut.log");
        // Stopped in the measurement, after frames at cycles 0 and 5.
        ASSERT_TRUE(wait_for_measured(cut / "checkpoint", pid, 6)) << log(dir_ / "cut.log");
        kill(pid, sig);
        if (sig == SIGTERM) {
            ASSERT_EQ(wait_status(pid), 128 + SIGTERM) << log(dir_ / "cut.log");
            EXPECT_TRUE(fs::exists(cut / "summary.partial.json"));
            const auto partial = nlohmann::json::parse(slurp(cut / "summary.partial.json"));
            EXPECT_FALSE(partial["complete"].get<bool>());
        } else {
            (void)wait_status(pid);
        }
        EXPECT_FALSE(fs::exists(cut / "summary.json"));
        const CheckpointFile saved = read_checkpoint_file((cut / "checkpoint").string());
        const auto done = saved.header["progress"]["measure_cycles_done"].get<std::size_t>();
        const std::string cycles = "run.measure_cycles=" + std::to_string(done + 7);
        ASSERT_EQ(run_cli({"run", sc.string(), "--out", ref.string(), "--set", cycles, "--quiet"},
                          dir_ / "ref.log"),
                  0)
            << log(dir_ / "ref.log");
        ASSERT_EQ(run_cli({"resume", cut.string(), "--set", cycles, "--quiet"}, dir_ / "resume.log"), 0)
            << log(dir_ / "resume.log");
        EXPECT_EQ(slurp(cut / "final.csv"), slurp(ref / "final.csv"));
        EXPECT_EQ(slurp(cut / "profile.csv"), slurp(ref / "profile.csv"));
        EXPECT_EQ(slurp(cut / "timeseries.csv"), slurp(ref / "timeseries.csv"));
        // The trajectory continues from the frames written before the stop.
        EXPECT_EQ(slurp(cut / "snapshots.xyz"), slurp(ref / "snapshots.xyz"));
        EXPECT_EQ(untimed_summary(cut / "summary.json"), untimed_summary(ref / "summary.json"));
        EXPECT_FALSE(fs::exists(cut / "summary.partial.json"));
    }
    fs::path dir_;
};

TEST_F(ResumeCli, SigtermThenResumeIsTheUninterruptedRunMd) { stop_then_resume("md", SIGTERM); }
TEST_F(ResumeCli, SigtermThenResumeIsTheUninterruptedRunEd) { stop_then_resume("ed", SIGTERM); }
TEST_F(ResumeCli, KillNineThenResumeIsTheUninterruptedRun) { stop_then_resume("md", SIGKILL); }

// A run that starts from a state CSV named relative to the directory it runs in resumes
// from its checkpoint alone: the initial state is in the checkpoint, so the file may have
// been edited (here: made unreadable as a state) or removed since, and the resumed run is
// still the uninterrupted one, summary.json (with the file's digest) included.
// A stopped run with a VTK trajectory, resumed without one: the frames' temporaries of the
// stopped run (never to be committed) are removed once the run completes.
TEST_F(ResumeCli, AResumeWithoutTheTrajectoryRemovesItsTemporaries) {
    std::string text = bed("md");
    text.replace(text.find("measure_cycles = 40"), 19, "measure_cycles = 100000");
    const auto sc = write("md.toml", text);
    const fs::path cut = dir_ / "cut";
    const pid_t pid = start({"run", sc.string(), "--out", cut.string(), "--quiet", "--set",
                             "output.trajectory=\"vtk\""},
                            dir_ / "cut.log");
    ASSERT_TRUE(wait_for_measured(cut / "checkpoint", pid, 6)) << log(dir_ / "cut.log");
    kill(pid, SIGTERM);
    ASSERT_EQ(wait_status(pid), 128 + SIGTERM) << log(dir_ / "cut.log");
    EXPECT_TRUE(fs::exists(cut / "trajectory.tmp"));
    const auto done = read_checkpoint_file((cut / "checkpoint").string())
                          .header["progress"]["measure_cycles_begun"]
                          .get<std::size_t>();
    ASSERT_EQ(run_cli({"resume", cut.string(), "--set", "output.snapshot_interval=0", "--set",
                       "run.measure_cycles=" + std::to_string(done + 1), "--quiet"},
                      dir_ / "resume.log"),
              0)
        << log(dir_ / "resume.log");
    EXPECT_TRUE(fs::exists(cut / "summary.json"));
    EXPECT_FALSE(fs::exists(cut / "trajectory.tmp"));
    EXPECT_FALSE(fs::exists(cut / "trajectory.pvd"));
}

TEST_F(ResumeCli, ARunFromAStateCsvResumesWithoutTheFileAndIgnoresItsLaterEdits) {
    std::string text = bed("md");
    const auto first = write("first.toml", text);
    ASSERT_EQ(run_cli({"run", first.string(), "--out", (dir_ / "first").string(), "--set",
                       "run.measure_cycles=2", "--quiet"},
                      dir_ / "first.log"),
              0)
        << log(dir_ / "first.log");
    fs::copy_file(dir_ / "first" / "final.csv", dir_ / "start.csv");
    text.replace(text.find("count = 24\n"), 11, "initial = \"start.csv\"\n");
    write("csv.toml", text);
    auto cycles = [](int n) { return "run.measure_cycles=" + std::to_string(n); };
    ASSERT_EQ(run_cli({"run", "csv.toml", "--out", "ref", "--set", cycles(6), "--quiet"},
                      dir_ / "ref.log", dir_),
              0)
        << log(dir_ / "ref.log");
    ASSERT_EQ(run_cli({"run", "csv.toml", "--out", "cut", "--set", cycles(3), "--quiet"},
                      dir_ / "cut.log", dir_),
              0)
        << log(dir_ / "cut.log");
    write("start.csv", "x,z\nnot a state\n");
    ASSERT_EQ(run_cli({"resume", "cut", "--set", cycles(5), "--quiet"}, dir_ / "resume1.log", dir_), 0)
        << log(dir_ / "resume1.log");
    fs::remove(dir_ / "start.csv");
    // From another directory: nothing depends on where the resume runs.
    ASSERT_EQ(run_cli({"resume", (dir_ / "cut").string(), "--set", cycles(6), "--quiet"},
                      dir_ / "resume2.log", fs::temp_directory_path()),
              0)
        << log(dir_ / "resume2.log");
    EXPECT_EQ(slurp(dir_ / "cut" / "final.csv"), slurp(dir_ / "ref" / "final.csv"));
    EXPECT_EQ(slurp(dir_ / "cut" / "timeseries.csv"), slurp(dir_ / "ref" / "timeseries.csv"));
    EXPECT_EQ(untimed_summary(dir_ / "cut" / "summary.json"),
              untimed_summary(dir_ / "ref" / "summary.json"));
}

TEST_F(ResumeCli, DamagedOrForeignCheckpointsAreRefusedAndNothingIsOverwritten) {
    std::string text = bed("ed");
    text.replace(text.find("measure_cycles = 40"), 19, "measure_cycles = 4");
    const auto sc = write("bed.toml", text);
    const fs::path run = dir_ / "run";
    ASSERT_EQ(run_cli({"run", sc.string(), "--out", run.string(), "--quiet"}, dir_ / "run.log"), 0)
        << log(dir_ / "run.log");
    const std::string good = slurp(run / "checkpoint");
    auto files = [&] {
        std::map<std::string, std::string> m;
        for (const auto& e : fs::directory_iterator(run)) m[e.path().filename().string()] = slurp(e.path());
        return m;
    };
    for (const std::string& bad : {good.substr(0, good.size() / 2),
                                   good.substr(0, good.size() - 3) + std::string("xyz")}) {
        std::ofstream(run / "checkpoint", std::ios::binary | std::ios::trunc) << bad;
        const auto before = files();
        EXPECT_EQ(run_cli({"resume", run.string(), "--set", "run.measure_cycles=8", "--quiet"},
                          dir_ / "bad.log"),
                  2);
        EXPECT_NE(log(dir_ / "bad.log").find("not a usable checkpoint"), std::string::npos)
            << log(dir_ / "bad.log");
        EXPECT_EQ(files(), before);
    }
    // A checkpoint from another CPU: refused, then continued on request with a warning.
    CheckpointFile f = decode_checkpoint_file(good, "good");
    f.header["identity"]["machine"]["libc"] = "glibc 0.1";
    write_checkpoint_file((run / "checkpoint").string(), f);
    const auto before = files();
    EXPECT_EQ(run_cli({"resume", run.string(), "--quiet"}, dir_ / "foreign.log"), 2);
    EXPECT_NE(log(dir_ / "foreign.log").find("--allow-different-machine"), std::string::npos)
        << log(dir_ / "foreign.log");
    EXPECT_EQ(files(), before);
    EXPECT_EQ(run_cli({"resume", run.string(), "--allow-different-machine", "--set",
                       "run.measure_cycles=6", "--quiet"},
                      dir_ / "allowed.log"),
              0)
        << log(dir_ / "allowed.log");
    EXPECT_NE(log(dir_ / "allowed.log").find("warning: the checkpoint comes from another build"),
              std::string::npos);
    EXPECT_EQ(nlohmann::json::parse(slurp(run / "summary.json"))["scenario"]["run"]["measure_cycles"], 6);
    // The extended trajectory: frames at cycles 0 and 5 (the second from the extension).
    const std::string xyz = slurp(run / "snapshots.xyz");
    std::size_t frames = 0;
    for (std::size_t at = xyz.find("cycle="); at != std::string::npos; at = xyz.find("cycle=", at + 1))
        ++frames;
    EXPECT_EQ(frames, 2u);
    // A trajectory format a resume cannot continue is refused before anything runs.
    EXPECT_EQ(run_cli({"resume", run.string(), "--allow-different-machine", "--set",
                       "output.trajectory=\"h5md\"", "--quiet"},
                      dir_ / "h5md.log"),
              2)
        << log(dir_ / "h5md.log");
    // Bad input (a key a resume may not change, a value the scenario refuses, fewer cycles
    // than measured): exit 2 with one line naming the key, and no file changes.
    const auto settled = files();
    for (const auto& [set, key] : std::vector<std::pair<std::string, std::string>>{
             {"contact.restitution=0.5", "contact.restitution"},
             {"output.snapshot_interval=-1", "output.snapshot_interval"},
             {"run.measure_cycles=2", "run.measure_cycles"}}) {
        EXPECT_EQ(run_cli({"resume", run.string(), "--allow-different-machine", "--set", set,
                           "--quiet"},
                          dir_ / "input.log"),
                  2)
            << set;
        const std::string text = log(dir_ / "input.log");
        EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
        EXPECT_EQ(text.rfind("error: " + key, 0), 0u) << text;
        EXPECT_EQ(files(), settled) << set;
    }
}

TEST_F(ResumeCli, SigtermToASweepThenRerunContinuesItsRuns) {
    std::string base = bed("md");
    write("bed.toml", base);
    const auto sweep = write("s.toml", R"(base = "bed.toml"
engines = ["md"]
[vary]
"drive.acceleration" = [6.0, 9.0]
)");
    const fs::path ref = dir_ / "ref.sweep";
    ASSERT_EQ(run_cli({"sweep", sweep.string(), "--out", ref.string(), "--jobs", "2", "--quiet"},
                      dir_ / "ref.log"),
              0)
        << log(dir_ / "ref.log");
    // The sweep is frozen (SIGSTOP) once a run has a checkpoint, and stopped (SIGTERM, then
    // SIGCONT) only when a run is seen in flight with more than one cycle to go, so that it
    // must meet a cancellation check; if both runs got too far before the freeze (a loaded
    // machine can delay this process by seconds), the attempt starts again. No timing is
    // assumed.
    fs::path cut;
    bool caught = false;
    for (int attempt = 0; attempt < 20 && !caught; ++attempt) {
        cut = dir_ / ("cut" + std::to_string(attempt) + ".sweep");
        const pid_t pid = start({"sweep", sweep.string(), "--out", cut.string(), "--jobs", "2", "--quiet"},
                                dir_ / "cut.log");
        auto in_flight = [&](bool any_checkpoint) {
            std::error_code ec;
            if (!fs::is_directory(cut / "runs", ec)) return false;
            for (const auto& e : fs::directory_iterator(cut / "runs", ec)) {
                const fs::path ck = e.path() / "checkpoint";
                if (!fs::exists(ck) || fs::exists(e.path() / "summary.json")) continue;
                if (any_checkpoint) return true;
                try {
                    const auto p = read_checkpoint_file(ck.string()).header["progress"];
                    if (!p["measuring"].get<bool>() ||
                        p["measure_cycles_done"].get<std::size_t>() + 2 <= 40)
                        return true;
                } catch (const std::exception&) {
                }
            }
            return false;
        };
        bool ended = false;
        while (!in_flight(true) && !ended) {
            int raw = 0;
            ended = waitpid(pid, &raw, WNOHANG) == pid;
            if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        if (ended) continue; // finished unseen (this process was held up): again
        kill(pid, SIGSTOP);
        caught = in_flight(false);
        kill(pid, SIGTERM);
        kill(pid, SIGCONT);
        const int status = wait_status(pid);
        if (caught) ASSERT_EQ(status, 128 + SIGTERM) << log(dir_ / "cut.log");
    }
    ASSERT_TRUE(caught) << "no run was caught in flight in 20 attempts";
    ASSERT_EQ(run_cli({"sweep", sweep.string(), "--out", cut.string(), "--jobs", "2"}, dir_ / "rerun.log"), 0)
        << log(dir_ / "rerun.log");
    EXPECT_EQ(log(dir_ / "rerun.log").find("(0 of those that ran resumed"), std::string::npos)
        << log(dir_ / "rerun.log");
    EXPECT_NE(log(dir_ / "rerun.log").find("of those that ran resumed from checkpoints)"),
              std::string::npos)
        << log(dir_ / "rerun.log");
    std::size_t compared = 0;
    for (const auto& e : fs::directory_iterator(ref / "runs")) {
        const fs::path other = cut / "runs" / e.path().filename();
        EXPECT_EQ(slurp(other / "final.csv"), slurp(e.path() / "final.csv"));
        EXPECT_EQ(untimed_summary(other / "summary.json"), untimed_summary(e.path() / "summary.json"));
        EXPECT_FALSE(fs::exists(other / "checkpoint"));
        ++compared;
    }
    EXPECT_EQ(compared, 2u);
}

} // namespace

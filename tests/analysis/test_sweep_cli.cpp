// `vibrobed sweep`, `sweep slurm`, `sweep collect` and `fit` end to end: a sweep killed with
// SIGKILL resumes without repeating finished runs, cluster shards collected into the store
// equal the local pool, the sbatch script runs its shard, bad sweep files exit 2 naming
// the line and key.
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/io/checkpoint.hpp"
#include "vibrobed/io/writers.hpp"
#include "support/build.hpp"

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sqlite3.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace vibrobed;

namespace {

// Small fast beds: N = 20, 5 transient + measured cycles; 12 points (6 accelerations x 2
// restitutions), so X = N(1 - eps)/n_b and A0 omega both vary for the fits. Under the
// sanitizers (about 15 times slower) the contacts last 1e-4 s instead of 5e-5 s, half
// the MD steps; the sweeps, kills and stores these tests check are the same.
const std::string kBase = std::string(R"(seed = 3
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
contact_time = )") + (test::kSanitizedBuild ? "1e-4" : "5e-5") + R"(
[run]
transient_cycles = 5
measure_cycles = 10
samples_per_cycle = 4
)";

std::string sweep_text(int measure_cycles) {
    return "base = \"bed.toml\"\n"
           "engines = [\"md\"]\n"
           "[set]\n"
           "\"run.measure_cycles\" = " + std::to_string(measure_cycles) + "\n"
           "[vary]\n"
           "\"drive.acceleration\" = { log = [4.0, 16.0], count = 6 }\n"
           "\"contact.restitution\" = [0.9, 0.95]\n";
}

struct Result {
    int status;
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

nlohmann::json without_timings(nlohmann::json j) {
    j.erase("wall_seconds");
    j.erase("events_per_wall_second");
    return j;
}

class SweepCli : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("vibrobed_sweep_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        write("bed.toml", kBase);
    }
    void TearDown() override {
        if (!HasFailure()) fs::remove_all(dir_);
    }
    fs::path write(const std::string& name, const std::string& text) {
        const auto p = dir_ / name;
        std::ofstream(p) << text;
        return p;
    }
    Result sh(const std::string& cmd) {
        const auto out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
        const int raw = std::system(("(" + cmd + ") >" + out.string() + " 2>" + err.string() + " </dev/null").c_str());
        return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
    }
    Result cli(const std::string& args) { return sh(std::string(VIBROBED_CLI) + " " + args); }
    std::string p(const std::string& name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

/// "12 runs: A already done, R recovered from run directories, N ran, F failed".
std::array<int, 5> parse_report(const std::string& out) {
    std::smatch m;
    const std::regex re(R"((\d+) runs[^:]*: (\d+) already done, (\d+) recovered from run directories, (\d+) ran, (\d+) failed)");
    if (!std::regex_search(out, m, re)) return {-1, -1, -1, -1, -1};
    return {std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3]), std::stoi(m[4]), std::stoi(m[5])};
}

std::size_t count_or_zero(const std::string& store) {
    try {
        return ResultsStore(store, ResultsStore::Mode::read_only).size();
    } catch (const std::exception&) {
        return 0; // not created yet
    }
}

std::size_t complete_run_dirs(const fs::path& out) {
    std::size_t n = 0;
    if (fs::exists(out / "runs"))
        for (const auto& e : fs::directory_iterator(out / "runs")) n += fs::exists(e.path() / "summary.json");
    return n;
}

void expect_same_record(const RunRecord& a, const RunRecord& b, bool timings) {
    EXPECT_EQ(a.engine, b.engine);
    EXPECT_EQ(a.version, b.version);
    EXPECT_EQ(a.scenario.dump(), b.scenario.dump());
    EXPECT_EQ(a.params.dump(), b.params.dump());
    EXPECT_EQ(a.profile_csv, b.profile_csv);
    EXPECT_EQ(a.timeseries_csv, b.timeseries_csv);
    if (timings) {
        EXPECT_EQ(summary_to_json(a.summary).dump(), summary_to_json(b.summary).dump());
        EXPECT_EQ(a.started_at, b.started_at);
        EXPECT_EQ(a.finished_at, b.finished_at);
    } else
        EXPECT_EQ(without_timings(summary_to_json(a.summary)).dump(),
                  without_timings(summary_to_json(b.summary)).dump());
}

} // namespace

TEST_F(SweepCli, KilledSweepResumesWithEveryPointOnceAndNoFinishedRunRepeated) {
    // 40 measured cycles make each run ~0.2-0.3 s (15 about 1 s under the sanitizers), so
    // the kill lands mid-sweep.
    const auto sweep = write("sweep.toml", sweep_text(test::kSanitizedBuild ? 15 : 40));
    const std::string out = p("out"), store = out + "/sweep.sqlite";
    const auto plan = plan_sweep(load_sweep_file(sweep.string()));
    ASSERT_EQ(plan.size(), 12u);

    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        const int null = open("/dev/null", O_WRONLY);
        dup2(null, 1);
        dup2(null, 2);
        execl(VIBROBED_CLI, VIBROBED_CLI, "sweep", sweep.c_str(), "--out", out.c_str(), "--jobs", "2",
              static_cast<char*>(nullptr));
        _exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    std::size_t stored = 0;
    int status = 0;
    bool exited = false;
    while (std::chrono::steady_clock::now() < deadline) {
        stored = count_or_zero(store);
        if (stored >= 5) break;
        if (waitpid(pid, &status, WNOHANG) == pid) {
            exited = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!exited) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
    }
    ASSERT_FALSE(exited) << "the sweep ended before it could be killed";
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

    // State at the kill: committed rows, and run directories finished (maybe uncommitted).
    std::map<std::string, RunRecord> before;
    {
        const ResultsStore s(store, ResultsStore::Mode::read_only);
        for (const auto& id : s.run_ids()) before[id] = *s.get(id);
    }
    const std::size_t finished = complete_run_dirs(out);
    ASSERT_GE(before.size(), 5u);
    ASSERT_LT(finished, 12u) << "kill came too late to test resuming";
    ASSERT_GE(finished, before.size());

    const auto r = cli("sweep " + sweep.string() + " --out " + out + " --jobs 2");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto rep = parse_report(r.out);
    EXPECT_EQ(rep[0], 12);
    EXPECT_EQ(rep[1], static_cast<int>(before.size())) << r.out;                // already stored
    EXPECT_EQ(rep[2], static_cast<int>(finished - before.size())) << r.out;     // recovered
    EXPECT_EQ(rep[3], static_cast<int>(12 - finished)) << r.out;                // only the missing ran
    EXPECT_EQ(rep[4], 0);

    const ResultsStore s(store, ResultsStore::Mode::read_only);
    EXPECT_EQ(s.size(), 12u);
    std::set<std::string> expect;
    for (const auto& pr : plan) expect.insert(pr.run_id);
    EXPECT_EQ(s.run_ids(), expect);
    for (const auto& [id, rec] : before) expect_same_record(*s.get(id), rec, true);
    // Every row matches its run directory, including its start and finish times.
    for (const auto& id : expect) {
        const auto doc = nlohmann::json::parse(slurp(fs::path(out) / "runs" / id / "signac_job_document.json"));
        const auto row = *s.get(id);
        EXPECT_EQ(doc["started_at"], row.started_at);
        EXPECT_EQ(doc["finished_at"], row.finished_at);
    }
    // A third invocation has nothing left to do.
    const auto again = cli("sweep " + sweep.string() + " --out " + out);
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_EQ(parse_report(again.out)[1], 12) << again.out;
    EXPECT_EQ(parse_report(again.out)[3], 0) << again.out;
}

TEST_F(SweepCli, ShardsThroughTheClusterPathCollectToTheSameStoreAsTheLocalPool) {
    const auto sweep = write("sweep.toml", sweep_text(10));
    const std::string local = p("local"), cluster = p("cluster");
    auto r = cli("sweep " + sweep.string() + " --out " + local + " --jobs 2 --quiet");
    ASSERT_EQ(r.status, 0) << r.err;

    // Three shards, two at a time, with GNU parallel when installed, else background jobs.
    const std::string shard = std::string(VIBROBED_CLI) + " sweep " + sweep.string() + " --out " +
                              cluster + " --no-store --quiet --jobs 1 --shard ";
    // (VIBROBED_TEST_NO_PARALLEL=1 forces the background-job path.)
    const bool have_parallel = std::getenv("VIBROBED_TEST_NO_PARALLEL") == nullptr &&
                               std::system("command -v parallel >/dev/null 2>&1") == 0;
    r = have_parallel ? sh("parallel --will-cite -j 2 --halt now,fail=1 " + shard + "{}/3 ::: 0 1 2")
                      : sh(shard + "0/3 & a=$!; " + shard + "1/3 & b=$!; " + shard + "2/3 & c=$!; wait $a && wait $b && wait $c");
    ASSERT_EQ(r.status, 0) << (have_parallel ? "parallel: " : "background jobs: ") << r.err;
    EXPECT_FALSE(fs::exists(cluster + "/sweep.sqlite")) << "--no-store wrote the store";
    EXPECT_EQ(complete_run_dirs(cluster), 12u);

    // A run still in progress (no summary.json) and a damaged one are skipped, not stored.
    fs::create_directories(cluster + "/runs/00000000000000aa");
    fs::create_directories(cluster + "/runs/00000000000000bb");
    std::ofstream(cluster + "/runs/00000000000000bb/summary.json") << "{";
    r = cli("sweep collect " + cluster);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("12 runs added, 0 already stored, 1 incomplete, 1 invalid; 12 in the store"),
              std::string::npos) << r.out;
    EXPECT_NE(r.err.find("00000000000000bb"), std::string::npos) << r.err;
    r = cli("sweep collect " + cluster); // idempotent
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("0 runs added, 12 already stored"), std::string::npos) << r.out;
    // A directory without runs/ (here one run's own) is no sweep: no store is made in it.
    const std::string one_run = cluster + "/runs/" + fs::directory_iterator(cluster + "/runs")->path().filename().string();
    r = cli("sweep collect " + one_run);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("not a sweep directory"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(one_run + "/sweep.sqlite"));

    const ResultsStore a(local + "/sweep.sqlite", ResultsStore::Mode::read_only);
    const ResultsStore b(cluster + "/sweep.sqlite", ResultsStore::Mode::read_only);
    ASSERT_EQ(a.size(), 12u);
    ASSERT_EQ(a.run_ids(), b.run_ids());
    for (const auto& id : a.run_ids()) expect_same_record(*a.get(id), *b.get(id), false);
    // The numeric columns too, apart from wall_seconds.
    const std::vector<std::string> cols = {"delta_h", "delta_h_error", "h_cm_phase0", "h_cm_mean",
                                           "A0_omega", "alpha", "X", "sigma", "max_overlap_over_d"};
    EXPECT_EQ(a.select_numbers(cols, ""), b.select_numbers(cols, ""));

    // Rerunning the sweep on the collected store runs nothing.
    r = cli("sweep " + sweep.string() + " --out " + cluster);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(parse_report(r.out)[3], 0) << r.out;

    // fit reads the store: delta_h ~ (A0 omega)^a with errors, and the collapse with X.
    r = cli("fit " + cluster + " --x A0_omega --y delta_h --json");
    ASSERT_EQ(r.status, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["model"], "power_law");
    EXPECT_EQ(j["C_unit"], "m (m/s)^-a");
    EXPECT_EQ(j["quality"]["n"], 12);
    EXPECT_EQ(j["y_error"], "delta_h_error");
    EXPECT_GT(j["a"]["error"].get<double>(), 0.0);
    EXPECT_GT(j["a"]["value"].get<double>(), 0.0); // the bed rises with the drive
    r = cli("fit " + cluster + " --collapse --json --where \"engine='md' AND alpha > 5\"");
    ASSERT_EQ(r.status, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["model"], "collapse");
    EXPECT_EQ(j["quality"]["n"], 10); // alpha = 4 is left out (two restitutions)
    EXPECT_GT(j["b"]["error"].get<double>(), 0.0);
    r = cli("fit " + cluster + " --where \"no_such_column > 1\"");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.err.find("--where"), std::string::npos) << r.err;
    r = cli("fit " + cluster);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("delta_h = C * A0_omega^a"), std::string::npos) << r.out;
}

TEST_F(SweepCli, SbatchScriptIsWellFormedAndRunsItsShard) {
    const auto sweep = write("sweep.toml", sweep_text(10));
    const std::string out = p("cluster");
    auto r = cli("sweep slurm " + sweep.string() + " --out " + out + " --tasks 3 --sbatch-option=--time=00:10:00");
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string script = slurp(out + "/sweep.sbatch");
    EXPECT_EQ(script.rfind("#!/bin/bash\n", 0), 0u);
    EXPECT_NE(script.find("\n#SBATCH --array=0-2\n"), std::string::npos) << script;
    EXPECT_NE(script.find("\n#SBATCH --time=00:10:00\n"), std::string::npos) << script;
    EXPECT_NE(script.find("sweep '" + fs::absolute(sweep).string() + "' --shard \"${SLURM_ARRAY_TASK_ID}/3\" --out '" +
                          out + "' --no-store"),
              std::string::npos)
        << script;
    EXPECT_TRUE(fs::is_directory(out + "/slurm")); // Slurm does not create log directories
    EXPECT_EQ(sh("bash -n " + out + "/sweep.sbatch").status, 0);

    // Runs as array task 1 would: exactly shard 1/3 of the plan, no store.
    r = sh("SLURM_ARRAY_TASK_ID=1 bash " + out + "/sweep.sbatch");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto plan = plan_sweep(load_sweep_file(sweep.string()));
    std::set<std::string> expect, got;
    for (const auto& pr : select_shard(plan, 1, 3)) expect.insert(pr.run_id);
    for (const auto& e : fs::directory_iterator(out + "/runs")) got.insert(e.path().filename().string());
    EXPECT_EQ(got, expect);
    EXPECT_FALSE(fs::exists(out + "/sweep.sqlite"));

    // A local sweep on the same directory commits the shard's finished run directories
    // instead of rerunning them, and runs only the rest.
    r = cli("sweep " + sweep.string() + " --out " + out + " --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto rep = parse_report(r.out);
    EXPECT_EQ(rep[2], 4) << r.out; // recovered
    EXPECT_EQ(rep[3], 8) << r.out; // ran
    EXPECT_EQ(ResultsStore(out + "/sweep.sqlite", ResultsStore::Mode::read_only).size(), 12u);

    // --runs-per-task K gives ceil(12 / K) tasks (a new script: the old one is removed
    // first, a different one is not written over it).
    fs::remove(out + "/sweep.sbatch");
    r = cli("sweep slurm " + sweep.string() + " --out " + out + " --runs-per-task 5");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(slurp(out + "/sweep.sbatch").find("\n#SBATCH --array=0-2\n"), std::string::npos);
    EXPECT_NE(slurp(out + "/sweep.sbatch").find("/3\" --out"), std::string::npos);
}

TEST_F(SweepCli, BadSweepFilesExitTwoNamingLineAndKeyBeforeRunningAnything) {
    struct Case {
        const char* name;
        std::string text;
        std::vector<std::string> expect;
    };
    const std::string head = "base = \"bed.toml\"\n[vary]\n";
    const std::vector<Case> cases = {
        {"unknown parameter", head + "\"drive.acceleration\" = [4.0, 8.0]\n\"drive.acclerat\" = [1.0]\n",
         {"line 4", "drive.acclerat", "unknown key"}},
        {"empty list", head + "\"drive.acceleration\" = []\n", {"line 3", "drive.acceleration", "empty"}},
        {"empty range", head + "\"drive.acceleration\" = { range = [4.0, 8.0], count = 0 }\n",
         {"line 3", "drive.acceleration", "count = 0"}},
        {"log range end <= 0", head + "\"drive.acceleration\" = { log = [0.0, 8.0], count = 3 }\n",
         {"line 3", "drive.acceleration", "> 0"}},
        {"mixed types", head + "\"contact.restitution\" = [0.9, \"0.95\"]\n",
         {"line 3", "contact.restitution", "mixed types"}},
        {"zip length mismatch",
         "base = \"bed.toml\"\ncombine = \"zip\"\n[vary]\n\"drive.acceleration\" = [4.0, 8.0, 16.0]\n"
         "\"contact.restitution\" = [0.9, 0.95]\n",
         {"line 5", "contact.restitution", "zip"}},
        {"unknown top-level key", "base = \"bed.toml\"\njobs = 4\n", {"line 2", "jobs", "unknown top-level key"}},
        {"value out of range", head + "\"contact.restitution\" = [0.9, 1.2]\n",
         {"line 3", "contact.restitution", "1.2"}},
        {"TOML syntax", head + "\"drive.acceleration\" = [4.0, \n", {"line"}},
    };
    for (const auto& c : cases) {
        const auto f = write("bad.toml", c.text);
        const auto r = cli("sweep " + f.string() + " --out " + p("never"));
        EXPECT_EQ(r.status, 2) << c.name << ": " << r.err;
        EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << c.name << ": not one line: " << r.err;
        for (const auto& e : c.expect) EXPECT_NE(r.err.find(e), std::string::npos) << c.name << ": " << r.err;
        EXPECT_FALSE(fs::exists(p("never"))) << c.name << ": something was written";
    }
    EXPECT_EQ(cli("sweep " + write("ok.toml", sweep_text(10)).string() + " --shard 3/3").status, 2);
    EXPECT_EQ(cli("sweep").status, 2);
}

TEST_F(SweepCli, FailedRunIsRecordedTheOthersCompleteAndExitIsThree) {
    // ED with an event-rate ceiling of 1 per bead per cycle stops with a SimulationError.
    const auto sweep = write("fail.toml", "base = \"bed.toml\"\nengines = [\"ed\"]\n[vary]\n"
                                          "\"ed.max_events_per_bead_per_cycle\" = [1.0, 0.0]\n");
    const std::string out = p("out");
    const auto r = cli("sweep " + sweep.string() + " --out " + out);
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_EQ(parse_report(r.out)[3], 1) << r.out;
    EXPECT_EQ(parse_report(r.out)[4], 1) << r.out;
    const ResultsStore s(out + "/sweep.sqlite", ResultsStore::Mode::read_only);
    EXPECT_EQ(s.size(), 1u);
    std::size_t errors = 0;
    for (const auto& e : fs::directory_iterator(out + "/runs")) errors += fs::exists(e.path() / "error.txt");
    EXPECT_EQ(errors, 1u);
    // A rerun with the same build does not run the failed run again (it would fail the same
    // way) but still reports it and exits 3; --retry-failed runs it again.
    const auto again = cli("sweep " + sweep.string() + " --out " + out);
    EXPECT_EQ(again.status, 3);
    EXPECT_EQ(parse_report(again.out), (std::array<int, 5>{2, 1, 0, 0, 0})) << again.out;
    EXPECT_NE(again.out.find("1 runs not rerun: this build failed them before"), std::string::npos)
        << again.out;
    EXPECT_NE(again.err.find("--retry-failed"), std::string::npos) << again.err;
    EXPECT_NE(again.err.find("failed before with this build"), std::string::npos) << again.err;
    const auto retried = cli("sweep " + sweep.string() + " --out " + out + " --retry-failed");
    EXPECT_EQ(retried.status, 3);
    EXPECT_EQ(parse_report(retried.out), (std::array<int, 5>{2, 1, 0, 0, 1})) << retried.out;
    EXPECT_EQ(retried.out.find("not rerun"), std::string::npos) << retried.out;
}

TEST_F(SweepCli, FailuresOfAnotherBuildAreRetriedAndAnOldStoreGainsTheBuildColumn) {
    const auto sweep = write("fail.toml", "base = \"bed.toml\"\nengines = [\"ed\"]\n[vary]\n"
                                          "\"ed.max_events_per_bead_per_cycle\" = [1.0]\n");
    const std::string out = p("out");
    ASSERT_EQ(cli("sweep " + sweep.string() + " --out " + out).status, 3);
    // What a store of an earlier program holds: a failures table without the build column.
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((out + "/sweep.sqlite").c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "ALTER TABLE failures DROP COLUMN build", nullptr, nullptr, nullptr),
              SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_close(db);
    {
        const ResultsStore old(out + "/sweep.sqlite", ResultsStore::Mode::read_only);
        const auto f = old.failures();
        ASSERT_EQ(f.size(), 1u);
        EXPECT_EQ(f.begin()->second.build, "");
        EXPECT_EQ(f.begin()->second.kind, "simulation");
    }
    // A failure whose build is unknown is not this build's: it runs again (and fails again),
    // and the store has the column back with this build's identity.
    const auto r = cli("sweep " + sweep.string() + " --out " + out);
    EXPECT_EQ(r.status, 3);
    EXPECT_EQ(parse_report(r.out), (std::array<int, 5>{1, 0, 0, 0, 1})) << r.out;
    const ResultsStore s(out + "/sweep.sqlite", ResultsStore::Mode::read_only);
    const auto f = s.failures();
    ASSERT_EQ(f.size(), 1u);
    EXPECT_EQ(nlohmann::json::parse(f.begin()->second.build), checkpoint_build_identity());
}

TEST_F(SweepCli, WithoutAStoreTheRunDirectoryRecordsTheFailureAndItIsNotRerun) {
    const auto sweep = write("fail.toml", "base = \"bed.toml\"\nengines = [\"ed\"]\n[vary]\n"
                                          "\"ed.max_events_per_bead_per_cycle\" = [1.0, 0.0]\n");
    const std::string out = p("out");
    EXPECT_EQ(cli("sweep " + sweep.string() + " --out " + out + " --no-store").status, 3);
    fs::path failed_dir;
    for (const auto& e : fs::directory_iterator(out + "/runs"))
        if (fs::exists(e.path() / "error.json")) failed_dir = e.path();
    ASSERT_FALSE(failed_dir.empty());
    const auto again = cli("sweep " + sweep.string() + " --out " + out + " --no-store");
    EXPECT_EQ(again.status, 3);
    EXPECT_EQ(parse_report(again.out), (std::array<int, 5>{2, 1, 0, 0, 0})) << again.out;
    // Another build's record (here: an edited one) is not trusted: the run is retried.
    write_file_atomic((failed_dir / "error.json").string(),
                      R"({"kind": "simulation", "message": "x", "build": "another build"})");
    const auto other = cli("sweep " + sweep.string() + " --out " + out + " --no-store");
    EXPECT_EQ(other.status, 3);
    EXPECT_EQ(parse_report(other.out), (std::array<int, 5>{2, 1, 0, 0, 1})) << other.out;
}

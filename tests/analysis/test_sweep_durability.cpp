// kill -9 of a real `vibrobed sweep` at moments drawn from fixed seeds, then a rerun: the
// store equals that of an uninterrupted sweep (timing fields, stored_at and source aside),
// no run committed or finished before a kill is lost or run again, and nothing is stored
// twice (docs/reliability.md, "Data durability").
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/sweep_spec.hpp"
#include "vibrobed/io/summary.hpp"

#include <chrono>
#include <csignal>
#include <cstdint>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sqlite3.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace vibrobed;
using Clock = std::chrono::steady_clock;

namespace {

// Small fast beds (N = 20, 5 + 20 cycles, about a tenth of a second each); 12 points.
const char* kBase = R"(seed = 3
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
measure_cycles = 20
samples_per_cycle = 4
)";

const char* kSweep = R"(base = "bed.toml"
engines = ["md"]
[vary]
"drive.acceleration" = { log = [4.0, 16.0], count = 6 }
"contact.restitution" = [0.9, 0.95]
)";

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// SplitMix64 (Steele, Lea & Flood 2014): the kill moments from fixed seeds.
double uniform01(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// Starts `vibrobed sweep`, its stderr appended to OUT.stderr.
pid_t start_sweep(const fs::path& sweep, const fs::path& out) {
    const std::string err = out.string() + ".stderr";
    const pid_t pid = fork();
    if (pid == 0) {
        const int null = open("/dev/null", O_WRONLY);
        const int log = open(err.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
        dup2(null, 1);
        dup2(log, 2);
        execl(VIBROBED_CLI, VIBROBED_CLI, "sweep", sweep.c_str(), "--out", out.c_str(), "--jobs",
              "2", "--quiet", static_cast<char*>(nullptr));
        _exit(127);
    }
    return pid;
}

/// Runs a sweep to its end; its exit status.
int run_sweep_to_end(const fs::path& sweep, const fs::path& out) {
    const pid_t pid = start_sweep(sweep, out);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Starts a sweep and kills it with SIGKILL after `delay`; true if it was still running.
bool kill_sweep_after(const fs::path& sweep, const fs::path& out, std::chrono::duration<double> delay) {
    const auto start = Clock::now();
    const pid_t pid = start_sweep(sweep, out);
    std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(delay));
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false; // finished before the kill
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

/// What a kill left behind: committed rows, and run directories with summary.json
/// (finished, maybe not committed) with their start times.
struct State {
    std::map<std::string, RunRecord> stored;
    std::map<std::string, std::string> finished_dirs; // run id -> started_at
};

State state_of(const fs::path& out) {
    State s;
    try {
        const ResultsStore store((out / "sweep.sqlite").string(), ResultsStore::Mode::read_only);
        for (const auto& id : store.run_ids()) s.stored[id] = *store.get(id);
    } catch (const std::exception&) {
        // killed before the store was created
    }
    if (fs::exists(out / "runs"))
        for (const auto& e : fs::directory_iterator(out / "runs"))
            if (fs::exists(e.path() / "summary.json")) {
                const auto doc = nlohmann::json::parse(slurp(e.path() / "signac_job_document.json"));
                s.finished_dirs[e.path().filename().string()] = doc.at("started_at").get<std::string>();
            }
    return s;
}

nlohmann::json without_timings(nlohmann::json j) {
    j.erase("wall_seconds");
    j.erase("events_per_wall_second");
    return j;
}

/// One SQL query's first column as text, every row.
std::vector<std::string> query(const fs::path& db_path, const std::string& sql) {
    sqlite3* db = nullptr;
    std::vector<std::string> rows;
    if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
        sqlite3_close(db);
        ADD_FAILURE() << "cannot open " << db_path;
        return rows;
    }
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK)
        while (sqlite3_step(st) == SQLITE_ROW) {
            const auto* t = sqlite3_column_text(st, 0);
            rows.emplace_back(t ? reinterpret_cast<const char*>(t) : "NULL");
        }
    else
        ADD_FAILURE() << sqlite3_errmsg(db) << " in " << sql;
    sqlite3_finalize(st);
    sqlite3_close(db);
    return rows;
}

} // namespace

TEST(SweepDurability, KillNineAtRandomMomentsLosesNoFinishedRunAndDuplicatesNone) {
    // The process id keeps concurrent runs of the suite (other checkouts) apart.
    const fs::path dir = fs::temp_directory_path() / ("vibrobed_sweep_durability_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "bed.toml") << kBase;
    std::ofstream(dir / "sweep.toml") << kSweep;
    const fs::path sweep = dir / "sweep.toml";
    const auto plan = plan_sweep(load_sweep_file(sweep.string()));
    ASSERT_EQ(plan.size(), 12u);
    std::set<std::string> ids;
    for (const auto& p : plan) ids.insert(p.run_id);

    // The uninterrupted sweep, and its duration, which scales the kill moments.
    const auto t0 = Clock::now();
    ASSERT_EQ(run_sweep_to_end(sweep, dir / "reference"), 0) << slurp(dir / "reference.stderr");
    const double t_ref = std::chrono::duration<double>(Clock::now() - t0).count();
    const ResultsStore reference((dir / "reference" / "sweep.sqlite").string(), ResultsStore::Mode::read_only);
    ASSERT_EQ(reference.run_ids(), ids);

    // Six trials, each killed twice (the second time while it resumes the first), then
    // completed. Moments: fractions of t_ref from fixed seeds.
    std::size_t interrupted = 0, kills = 0;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        std::uint64_t rng = seed;
        const fs::path out = dir / ("trial" + std::to_string(seed));
        std::vector<State> at_kill;
        for (const double scale : {1.0, 0.6}) {
            const double u = 0.02 + 0.93 * uniform01(rng);
            interrupted += kill_sweep_after(sweep, out, std::chrono::duration<double>(u * scale * t_ref));
            ++kills;
            at_kill.push_back(state_of(out));
        }
        ASSERT_EQ(run_sweep_to_end(sweep, out), 0)
            << "trial " << seed << ": " << slurp(out.string() + ".stderr");

        const fs::path db = out / "sweep.sqlite";
        const ResultsStore store(db.string(), ResultsStore::Mode::read_only);
        EXPECT_EQ(store.run_ids(), ids) << "trial " << seed;
        EXPECT_EQ(store.size(), ids.size()) << "trial " << seed << ": a run stored twice";
        EXPECT_EQ(query(db, "PRAGMA integrity_check"), std::vector<std::string>{"ok"});
        EXPECT_EQ(query(db, "SELECT count(*) FROM failures"), std::vector<std::string>{"0"});
        // The same rows as the uninterrupted sweep, timing fields, stored_at and source aside.
        for (const auto& id : ids) {
            const auto a = *store.get(id), b = *reference.get(id);
            EXPECT_EQ(a.engine, b.engine);
            EXPECT_EQ(a.version, b.version);
            EXPECT_EQ(a.point_index, b.point_index);
            EXPECT_EQ(a.params.dump(), b.params.dump());
            EXPECT_EQ(a.scenario.dump(), b.scenario.dump());
            EXPECT_EQ(a.profile_csv, b.profile_csv) << id;
            EXPECT_EQ(a.timeseries_csv, b.timeseries_csv) << id;
            EXPECT_EQ(without_timings(a.summary).dump(), without_timings(b.summary).dump()) << id;
        }
        const std::vector<std::string> cols = {"delta_h", "delta_h_error", "h_cm_phase0", "h_cm_mean",
                                               "A0_omega", "alpha", "X", "sigma", "max_overlap_over_d"};
        EXPECT_EQ(store.select_numbers(cols, ""), reference.select_numbers(cols, ""));
        // Nothing finished before a kill was lost or run again: committed rows kept as they
        // were, finished directories committed with their own times.
        for (const auto& s : at_kill) {
            for (const auto& [id, row] : s.stored) {
                const auto now = *store.get(id);
                EXPECT_EQ(now.started_at, row.started_at) << "trial " << seed << ": " << id << " was rerun";
                EXPECT_EQ(nlohmann::json(now.summary).dump(), nlohmann::json(row.summary).dump());
            }
            for (const auto& [id, started] : s.finished_dirs)
                EXPECT_EQ(store.get(id)->started_at, started) << "trial " << seed << ": " << id << " was rerun";
        }
        // One complete directory per run, and no temporary file left.
        std::set<std::string> dirs;
        for (const auto& e : fs::directory_iterator(out / "runs")) {
            dirs.insert(e.path().filename().string());
            EXPECT_TRUE(fs::exists(e.path() / "summary.json")) << e.path();
            for (const auto& f : fs::directory_iterator(e.path()))
                EXPECT_NE(f.path().extension(), ".tmp") << f.path();
        }
        EXPECT_EQ(dirs, ids);
    }
    // The moments are fractions of a full sweep, so most kills land while it runs; demand a
    // quarter (a sweep can run faster than the reference did on a busy machine).
    EXPECT_GE(interrupted, kills / 4) << interrupted << " of " << kills << " kills hit a running sweep";
    RecordProperty("kills_during_the_sweep", static_cast<int>(interrupted));
    RecordProperty("reference_seconds", std::to_string(t_ref));
    if (!HasFailure()) fs::remove_all(dir);
}

// Regression cases of the hardening issue about sweeps: run ids hash the input CSV (an
// edited file is rerun, scenarios without a file keep their ids), the plan's size and each
// point's memory are checked before anything is expanded or allocated, concurrent sweeps on
// one directory share the points instead of running each twice, and `sweep slurm` checks
// against the memory of an array task.
#include "../support/cli_fixture.hpp"
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/run_id.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <regex>
#include <sqlite3.h>

using namespace vibrobed;
using namespace vibrobed::test;
namespace fs = std::filesystem;

namespace {

const std::string kBed = small_bed(2, 6);

/// "N runs: A already done, R recovered ..., X ran, F failed[, E run by another process]".
struct Report {
    int planned = -1, done = -1, recovered = -1, ran = -1, failed = -1, elsewhere = 0;
};
Report report(const std::string& out) {
    std::smatch m;
    const std::regex re(
        R"((\d+) runs[^:]*: (\d+) already done, (\d+) recovered from run directories, (\d+) ran, (\d+) failed(, (\d+) run by another process)?)");
    Report r;
    if (!std::regex_search(out, m, re)) return r;
    r = {std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3]),
         std::stoi(m[4]), std::stoi(m[5]), m[7].matched ? std::stoi(m[7]) : 0};
    return r;
}

class SweepHardening : public CliTest {};

} // namespace

TEST(RunIdInputs, ScenariosWithoutInputFilesKeepTheirIds) {
    // The id text of a run without input files is exactly what it was before input digests
    // entered the id: stores made earlier keep their run ids.
    const nlohmann::json j = {{"seed", 1}, {"particles", {{"count", 50}, {"initial", "lattice"}}}};
    EXPECT_EQ(run_id_text(j, "md", "0.1.0"), j.dump() + "\nmd\n0.1.0");
    EXPECT_EQ(make_run_id(j, "md", "0.1.0"),
              fmt::format("{:016x}", fnv1a64(j.dump() + "\nmd\n0.1.0")));
    EXPECT_EQ(make_run_id(j, "md", "0.1.0", nlohmann::json::object()),
              make_run_id(j, "md", "0.1.0"));
    const nlohmann::json a = {{"particles.initial", "fnv1a64:0123456789abcdef"}};
    const nlohmann::json b = {{"particles.initial", "fnv1a64:0123456789abcdee"}};
    EXPECT_NE(make_run_id(j, "md", "0.1.0", a), make_run_id(j, "md", "0.1.0"));
    EXPECT_NE(make_run_id(j, "md", "0.1.0", a), make_run_id(j, "md", "0.1.0", b));
}

TEST_F(SweepHardening, EditingTheInputCsvRerunsItsPoints) {
    // Defect: changing beads.csv from 3 to 5 beads reported "already done" with the old X.
    write("beads.csv",
          "x,z,vx,vz,diameter\n2e-3,5e-4,0,0,1e-3\n4e-3,5e-4,0,0,1e-3\n6e-3,5e-4,0,0,1e-3\n");
    std::string bed = kBed;
    bed.replace(bed.find("count = 20\n"), 11, "initial = \"beads.csv\"\n");
    write("bed.toml", bed);
    const auto sweep =
        write("s.toml", "base = \"bed.toml\"\n[vary]\n\"drive.acceleration\" = [6.0, 8.0]\n");
    const std::string args = "sweep " + sweep.string() + " --quiet --jobs 1 --out " + p("sw");
    auto r = cli(args);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(report(r.out).ran, 2) << r.out;
    r = cli(args);
    EXPECT_EQ(report(r.out).done, 2) << r.out;
    write("beads.csv", "x,z,vx,vz,diameter\n2e-3,5e-4,0,0,1e-3\n4e-3,5e-4,0,0,1e-3\n"
                       "6e-3,5e-4,0,0,1e-3\n2e-3,1.6e-3,0,0,1e-3\n4e-3,1.6e-3,0,0,1e-3\n");
    r = cli(args);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(report(r.out).done, 0) << r.out;
    EXPECT_EQ(report(r.out).ran, 2) << r.out;
    const ResultsStore store(p("sw/sweep.sqlite"), ResultsStore::Mode::read_only);
    EXPECT_EQ(store.size(), 4u);
    int five = 0;
    for (const auto& id : store.run_ids()) {
        const auto rec = store.get(id);
        five += rec->scenario["particles"]["count"] == 5;
        EXPECT_TRUE(rec->summary.inputs.contains("particles.initial"));
    }
    EXPECT_EQ(five, 2);
}

TEST_F(SweepHardening, AHugePointIsRefusedBeforeItIsBuilt) {
    // Defect: sweep --dry-run with particles.count = [50, 1000000000] was killed by the OOM
    // killer.
    write("bed.toml", kBed);
    const auto sweep =
        write("s.toml", "base = \"bed.toml\"\n[vary]\n\"particles.count\" = [50, 1000000000]\n"
                        "\"box.width\" = [20.0]\n");
    const auto r = cli("sweep " + sweep.string() + " --dry-run");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("particles.count = 1000000000"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("memory"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
}

TEST_F(SweepHardening, ABillionPointSweepIsRefusedBeforeItIsExpanded) {
    write("bed.toml", kBed);
    const auto sweep =
        write("s.toml", "base = \"bed.toml\"\n[vary]\n"
                        "\"drive.acceleration\" = { range = [2.0, 9.0], count = 1000 }\n"
                        "\"contact.restitution\" = { range = [0.5, 0.99], count = 1000 }\n"
                        "\"seed\" = { range = [1, 1000], count = 1000 }\n");
    auto r = cli("sweep " + sweep.string() + " --dry-run");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("1e+09 points"), std::string::npos) << r.err;
    // One range cannot hold more than 10^6 values.
    write("t.toml", "base = \"bed.toml\"\n[vary]\n\"seed\" = { range = [1, 9000000000], count = "
                    "9000000000 }\n");
    r = cli("sweep " + p("t.toml") + " --dry-run");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("at most 1000000 values"), std::string::npos) << r.err;
}

TEST_F(SweepHardening, ConcurrentSweepsOnOneDirectoryShareThePoints) {
    // Defect: two sweeps started on one directory both ran every point. Each run is now
    // claimed before it starts; between them the two processes run every point once.
    write("bed.toml", kBed);
    const auto sweep = write("s.toml", "base = \"bed.toml\"\n[vary]\n"
                                       "\"drive.acceleration\" = [4.0, 5.0, 6.0, 7.0, 8.0, 9.0]\n");
    const std::string cmd = std::string(VIBROBED_CLI) + " sweep " + sweep.string() +
                            " --quiet --jobs 1 --out " + p("sw");
    const auto r = sh(cmd + " > " + p("a.txt") + " 2> " + p("a.err") + " & " + cmd + " > " +
                      p("b.txt") + " 2> " + p("b.err") + "; wait");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto a = report(slurp(p("a.txt"))), b = report(slurp(p("b.txt")));
    ASSERT_EQ(a.planned, 6) << slurp(p("a.txt")) << slurp(p("a.err"));
    ASSERT_EQ(b.planned, 6) << slurp(p("b.txt")) << slurp(p("b.err"));
    EXPECT_EQ(a.ran + b.ran, 6) << slurp(p("a.txt")) << slurp(p("b.txt"));
    EXPECT_EQ(a.failed + b.failed, 0);
    // What one process did not run, the other did or had done before it looked.
    EXPECT_EQ(a.ran + a.done + a.recovered + a.elsewhere, 6);
    EXPECT_EQ(b.ran + b.done + b.recovered + b.elsewhere, 6);
    EXPECT_EQ(ResultsStore(p("sw/sweep.sqlite"), ResultsStore::Mode::read_only).size(), 6u);
    // A third invocation has nothing left to do.
    EXPECT_EQ(report(cli("sweep " + sweep.string() + " --quiet --out " + p("sw")).out).done, 6);
}

TEST_F(SweepHardening, SlurmChecksEachRunAgainstTheTaskMemory) {
    write("bed.toml", kBed);
    const auto sweep =
        write("s.toml", "base = \"bed.toml\"\n[vary]\n\"drive.acceleration\" = [4.0, 8.0]\n");
    auto r = cli("sweep slurm " + sweep.string() + " --out " + p("a"));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("note: memory not checked"), std::string::npos) << r.out;
    r = cli("sweep slurm " + sweep.string() + " --out " + p("b") + " --sbatch-option=--mem=1M");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("array task"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(p("b/sweep.sbatch")));
    r = cli("sweep slurm " + sweep.string() + " --out " + p("c") + " --sbatch-option=--mem=4G");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.out.find("note: memory not checked"), std::string::npos) << r.out;
    // sbatch's other spelling, "--mem SIZE", is checked too.
    r = cli("sweep slurm " + sweep.string() + " --out " + p("d") + " --sbatch-option='--mem 1M'");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("array task"), std::string::npos) << r.err;
    // A line break in an option would be a shell line of the script.
    r = cli("sweep slurm " + sweep.string() + " --out " + p("e") + " --sbatch-option=\"$(printf '--time=1\\necho INJECTED')\"");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_FALSE(fs::exists(p("e/sweep.sbatch")));
    // The script of an array that may be queued is not replaced by another; the same again is fine.
    r = cli("sweep slurm " + sweep.string() + " --out " + p("c") + " --sbatch-option=--mem=4G");
    EXPECT_EQ(r.status, 0) << r.err;
    const std::string before = slurp(p("c/sweep.sbatch"));
    r = cli("sweep slurm " + sweep.string() + " --out " + p("c") + " --tasks 1 --sbatch-option=--mem=4G");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("sweep.sbatch exists and differs"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(p("c/sweep.sbatch")), before);
}

// A store is vibrobed's or refused: another program's SQLite database given as --store (or
// found as DIR/sweep.sqlite) is bad input, and nothing in it is changed.
TEST_F(SweepHardening, AnotherProgramsDatabaseIsNotTakenAsAStore) {
    const std::string db = p("theirs.db");
    {
        sqlite3* h = nullptr;
        ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
        ASSERT_EQ(sqlite3_exec(h, "CREATE TABLE mydata(a); INSERT INTO mydata VALUES (1)", nullptr,
                               nullptr, nullptr),
                  SQLITE_OK);
        sqlite3_close(h);
    }
    const auto before = slurp(db);
    write("bed.toml", kBed);
    const auto sweep = write("s.toml", "base = \"bed.toml\"\n[vary]\n\"drive.acceleration\" = [4.0]\n");
    auto r = cli("sweep " + sweep.string() + " --out " + p("sw") + " --store " + db + " --quiet");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("not a vibrobed results store"), std::string::npos) << r.err;
    fs::create_directories(p("sw/runs"));
    r = cli("sweep collect " + p("sw") + " --store " + db);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(slurp(db), before);
    EXPECT_FALSE(fs::exists(db + "-wal"));
}

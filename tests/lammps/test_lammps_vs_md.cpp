// vibrobed's MD engine against Debian's LAMMPS running the deck vibrobed exports for the same
// bed (docs/lammps.md; the numbers and the longer runs are in docs/validation.md): the
// paper's frictionless bed, the same bed with Coulomb friction (gran/hooke/history), and a
// 3D box bed. Each compares h_cm at phase zero; they agree when
//
//     |h_md - h_lammps| <= 3 sqrt(s_md^2 + s_lammps^2) + 0.02 (h_md + h_lammps)/2,
//
// s the block-averaged standard errors. The 3 combined errors leave a false alarm in about
// 1 run in 370 if the errors are right; the 2% (about 0.37 mm here) covers what differs on
// purpose between the two codes: velocity Verlet (LAMMPS) against Gear-5 (vibrobed) at
// t_MD = t_c/70, whose restitution differs by up to 0.3% with the phase at which a contact
// starts (docs/lammps-comparison.md), and a time step shorter by up to 1 part in 10^4 so
// that a quarter cycle is a whole number of LAMMPS steps. What the tests can catch: walls
// given the pair's constants (Delta h 22% lower), a factor 2 in a damping rate (epsilon
// 0.85 instead of 0.92, Delta h about half), the plate out of phase, friction dropped.
//
// The runs are short (tens of cycles), so that each LAMMPS test takes a minute or two on a
// loaded machine: the frictionless 2D and the 3D beds run on 2 MPI ranks (the export's
// round trip through mpirun) for 40 measured cycles, because on a shared 2-core machine two
// ranks of a 50-bead bed spend most of a step waiting for each other (about 10x slower
// than serial under load); the frictional bed runs serially for 160.
#include "vibrobed/core/dimension.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/lammps/lammps_run.hpp"
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/runner/preflight.hpp"
#include "vibrobed/runner/run.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace vibrobed {
namespace {

namespace fs = std::filesystem;

/// The paper's Fig. 5 bed (examples/fig5_n50_f40_alpha10.toml) with a short protocol.
const char* kPaperBed = R"(
seed = 1
[particles]
count = 50
diameter = 1.0e-3
initial = "lattice"
[box]
width = 13.0e-3
sides = "walls"
[drive]
frequency = 40.0
acceleration = 10.0
[contact]
restitution = 0.92
wall_restitution = 0.96
contact_time = 7.0e-5
[md]
timestep = 1.0e-6
[run]
transient_cycles = 20
measure_cycles = 160
)";

/// A 3D box bed with the paper's bead, drive and contact: a 6 d0 x 6 d0 floor with walls,
/// N = 70 = 2.03 n_b (n_b = (L - d0/2)(L - (1 - sqrt(3)/4) d0)/(sqrt(3) d0^2/2) = 34.5),
/// X = (N/n_b)(1 - epsilon) = 0.16.
const char* kBoxBed3D = R"(
seed = 1
dimension = 3
[particles]
count = 70
diameter = 1.0e-3
initial = "lattice"
[box]
width = 6.0e-3
depth = 6.0e-3
sides = "walls"
[drive]
frequency = 40.0
acceleration = 10.0
[contact]
restitution = 0.92
wall_restitution = 0.96
contact_time = 7.0e-5
[md]
timestep = 1.0e-6
[run]
transient_cycles = 20
measure_cycles = 120
)";

/// vibrobed's MD engine on the configuration, in any dimension, through the sampler (the
/// runner's own run_scenario does the same in 2D).
Measurement vibrobed_md(const RunConfig& c) {
    Measurement m;
    with_dimension(c.scenario.dim, [&](auto dc) {
        constexpr int Dim = decltype(dc)::value;
        const auto init = initial_state<Dim>(c); // lattice, random or a state CSV
        MdEngine<Dim> engine(c.scenario, resolved_md_options(c), init);
        m = sample(engine, sampling_plan(c), [](const auto&, std::size_t) {}, [](double) {});
    });
    return m;
}

/// A work directory of this test process.
fs::path work_dir(const std::string& name) {
    return fs::temp_directory_path() /
           fmt::format("vibrobed_lammps_{}_{}", name, static_cast<long>(::getpid()));
}

struct Compared {
    BlockEstimate md, lammps;
};

/// The bed's temperature along axis a [J]: the profile's T_a averaged over its bins with the
/// observations as weights (0 when no bin has one).
double bed_temperature(const DensityProfile& p, int a) {
    double sum = 0.0, w = 0.0;
    for (std::size_t k = 0; k < p.bins(); ++k)
        if (const auto t = p.temperature(k, a)) {
            sum += p.density(k) * *t;
            w += p.density(k);
        }
    return w > 0.0 ? sum / w : 0.0;
}

/// Runs the bed in both codes (LAMMPS with `ranks` MPI ranks) and checks the agreement.
Compared compare(const std::string& name, const char* text,
                 const std::vector<std::string>& sets, std::size_t ranks) {
    std::vector<std::string> md_sets = sets, lammps_sets = sets;
    md_sets.push_back("engine=\"md\"");
    lammps_sets.push_back("engine=\"lammps\"");
    lammps_sets.push_back(fmt::format("lammps.ranks={}", ranks));
    // Idle ranks yield the core instead of polling (Open MPI's default is to spin, which on
    // a loaded machine keeps the rank that has work from running).
    lammps_sets.push_back("lammps.mpirun=\"mpirun --mca mpi_yield_when_idle 1\"");
    const RunConfig md = parse_scenario(text, ".", md_sets);
    const RunConfig lmp = parse_scenario(text, ".", lammps_sets);
    const fs::path dir = work_dir(name);
    fs::remove_all(dir);
    const LammpsImport run = run_lammps(lmp, dir.string());
    EXPECT_EQ(run.log.ranks, static_cast<double>(ranks));
    const Measurement a = vibrobed_md(md);
    const Measurement& b = run.result.measurement;
    EXPECT_EQ(a.samples, b.samples);
    EXPECT_EQ(a.cycles.size(), b.cycles.size());
    Compared out{a.com_height_phase0, b.com_height_phase0};
    EXPECT_TRUE(out.md.error && out.lammps.error) << name << ": too few cycles for errors";
    if (!out.md.error || !out.lammps.error) return out;
    const double se = std::hypot(*out.md.error, *out.lammps.error);
    const double tolerance = 3.0 * se + 0.02 * 0.5 * (out.md.mean + out.lammps.mean);
    EXPECT_LE(std::abs(out.md.mean - out.lammps.mean), tolerance)
        << name << ": h_cm at phase zero, vibrobed " << out.md.mean << " +- " << *out.md.error
        << " m, LAMMPS " << out.lammps.mean << " +- " << *out.lammps.error << " m";
    // The temperature profile comes through the import too (the deck's weighted histograms):
    // the bed's horizontal and vertical temperatures agree within 25%. A margin, not a
    // statistical bound: in these short runs the bed's temperature moves with its height
    // (paper2d, 40 cycles: T_z 15% apart while h_cm is 2.1 combined errors apart; the other
    // beds within 8%; 1000 cycles of the Fig. 2(b) bed agree within 5% slab by slab,
    // docs/validation.md). It catches a swapped axis (T_z/T_h is 1.25 to 2 on these beds) or
    // a wrong weight (no mass: a factor 10^6). The import's arithmetic is checked exactly
    // against the sampler in test_lammps_export.
    EXPECT_TRUE(b.profile.has_velocities()) << name;
    for (int axis : {0, md.scenario.dim - 1}) {
        const double ta = bed_temperature(a.profile, axis), tb = bed_temperature(b.profile, axis);
        std::cout << fmt::format("{}: bed temperature along axis {}: vibrobed MD {:.4e} J, "
                                 "LAMMPS {:.4e} J\n",
                                 name, axis, ta, tb);
        EXPECT_GT(ta, 0.0);
        EXPECT_NEAR(tb / ta, 1.0, 0.25) << name << " axis " << axis;
    }
    // For docs/validation.md (ctest -V shows it).
    std::cout << fmt::format("{}: h_cm(phase 0) vibrobed MD {:.4e} +- {:.1e} m, LAMMPS ({} "
                             "rank{}) {:.4e} +- {:.1e} m, difference {:.2f} combined errors, "
                             "tolerance {:.2e} m\n",
                             name, out.md.mean, *out.md.error, ranks, ranks == 1 ? "" : "s",
                             out.lammps.mean, *out.lammps.error,
                             (out.md.mean - out.lammps.mean) / se, tolerance);
    fs::remove_all(dir);
    return out;
}

TEST(LammpsVsMd, PaperBedFrictionless2DOnTwoRanks) {
    // 10 + 40 cycles: two ranks cost about 10x serial on a loaded 2-core machine.
    (void)compare("paper2d", kPaperBed, {"run.transient_cycles=10", "run.measure_cycles=40"}, 2);
}

TEST(LammpsVsMd, PaperBedWithFrictionIsGranHookeHistory) {
    // mu = 0.5 for pairs, walls and plate; k_t = 2/7 k_n; gamma_t = 0; I = 2/5 m r^2.
    const Compared c = compare("friction2d", kPaperBed,
                               {"contact.friction=0.5", "contact.tangential_stiffness_ratio=0.2857142857142857",
                                "particles.inertia_factor=0.4"},
                               1);
    // Friction matters on this bed: it halves h_cm(phase 0), 18.8 mm without friction and
    // 9.4 mm with (docs/validation.md), so a dropped tangential force fails here.
    EXPECT_LT(c.md.mean, 0.015);
    EXPECT_LT(c.lammps.mean, 0.015);
}

TEST(LammpsVsMd, PaperBedHertzIsPairGranularWithTsujiWalls) {
    // Hertz with Tsuji's damping (pair granular, fix wall/gran granular): the stiffness from
    // t_c at v_ref = 1 m/s. The walls' damping is what a deck of several `run`s got wrong in
    // Debian's LAMMPS (the wall's e converted again at each run: the bed heated up until a
    // bead left the box); the deck is one run, and the codes agree (docs/validation.md).
    (void)compare("hertz2d", kPaperBed, {"contact.model=\"hertz\""}, 1);
}

TEST(LammpsVsMd, BoxBed3DOnTwoRanks) {
    (void)compare("box3d", kBoxBed3D, {"run.transient_cycles=10", "run.measure_cycles=40"}, 2);
}

/// A periodic gas (no plate, no walls, g = 0), 2D or 3D, run by LAMMPS serially.
LammpsImport periodic_gas(int dim) {
    const std::string text = fmt::format(R"(
seed = 3
dimension = {0}
[particles]
count = 300
diameter = 1.0e-3
initial = "random"
initial_velocity = "random"
initial_speed = 1.0
[box]
width = {1}
{2}
sides = "periodic"
bottom = "periodic"
top = "periodic"
height = {1}
[gravity]
g = 0.0
[contact]
restitution = 0.95
contact_time = 1.0e-5
[run]
cycle_period = 1.0e-3
transient_cycles = 0
measure_cycles = 20
samples_per_cycle = 10
[output]
profile_phases = "all"
)",
                                         dim, dim == 3 ? "12.0e-3" : "30.0e-3",
                                         dim == 3 ? "depth = 12.0e-3" : "");
    const RunConfig c = parse_scenario(text, ".", {"engine=\"lammps\""});
    const fs::path dir = work_dir(fmt::format("gas{}d", dim));
    fs::remove_all(dir);
    LammpsImport run = run_lammps(c, dir.string());
    fs::remove_all(dir);
    return run;
}

/// Every height a LAMMPS run of a periodic gas reports lies in the primary cell, as
/// vibrobed's own: LAMMPS moves an atom back into the box only when it rebuilds its
/// neighbour lists, so without the deck's wrapped height and the import's wrapped positions
/// some of the 60 000 bead observations (200 samples of 300 beads) fall outside [0, H)
/// (27 in 2D and 66 in 3D before the fix) and h_cm is off by H/N for each.
TEST(LammpsVsMd, PeriodicGasIsMeasuredInThePrimaryCell) {
    for (const int dim : {2, 3}) {
        const LammpsImport run = periodic_gas(dim);
        const double H = run.config.scenario.box.height;
        const Measurement& m = run.result.measurement;
        EXPECT_EQ(m.samples, 200U) << dim << "D";
        EXPECT_EQ(m.profile.outside_fraction(), 0.0) << dim << "D";
        for (const CycleRecord& r : m.cycles) {
            EXPECT_GE(r.com_height, 0.0);
            EXPECT_LT(r.com_height, H);
        }
        std::visit(
            [&]<int D>(const Snapshot<D>& s) {
                const auto domain = periodic_domain<D>(run.config.scenario.box);
                for (const auto& p : s.position)
                    for (int k = 0; k < D; ++k) {
                        EXPECT_GE(p[k], 0.0) << dim << "D, axis " << k;
                        EXPECT_LT(p[k], domain.period[k]) << dim << "D, axis " << k;
                    }
            },
            run.result.final_state);
    }
}

/// A bed that starts from a state CSV (particles.initial = "drop.csv", relative to the
/// scenario) runs on LAMMPS, and its export is imported again after the file is gone: the
/// export keeps a copy of it. One bead dropped from 5 mm onto a resting plate, the same
/// bounces in both codes.
TEST(LammpsVsMd, StateCsvStartRunsAndImportsWithoutTheFile) {
    const fs::path dir = work_dir("csv");
    fs::remove_all(dir);
    fs::create_directories(dir);
    {
        std::ofstream f(dir / "drop.csv");
        f << "x,z,vx,vz,diameter\n0.0025,0.005,0,0,0.001\n";
    }
    const char* text = R"(
seed = 1
[particles]
initial = "drop.csv"
[box]
width = 5.0e-3
[drive]
frequency = 50.0
acceleration = 0.0
[contact]
restitution = 0.9
wall_restitution = 0.9
contact_time = 1.0e-5
[run]
transient_cycles = 0
measure_cycles = 10
samples_per_cycle = 10
)";
    const RunConfig md = parse_scenario(text, dir.string(), {"engine=\"md\""});
    const RunConfig lmp = parse_scenario(text, dir.string(), {"engine=\"lammps\""});
    const LammpsImport run = run_lammps(lmp, (dir / "lammps").string());
    EXPECT_TRUE(fs::exists(dir / "lammps" / lammps_state_file));
    const Measurement a = vibrobed_md(md);
    const Measurement& b = run.result.measurement;
    ASSERT_EQ(a.cycles.size(), b.cycles.size());
    ASSERT_GE(b.cycles.size(), 2U);
    // The bead falls freely from z = 5 mm until it meets the plate at t = sqrt(2 (5 - 0.5)
    // mm / g) = 30 ms, so at the first two phase-zero samples (t = 0 and T = 20 ms) both
    // codes give the free fall exactly (velocity Verlet and Gear-5 are exact under a
    // constant force, and with a resting plate the deck has no quarter cycle of waiting, so
    // both start at t = 0): a lattice start instead of the file's state would give 0.5 mm.
    const double g = 9.81, T = 0.02;
    for (const auto* m : {&a, &b}) {
        EXPECT_NEAR(m->cycles[0].com_height, 5.0e-3, 1e-12);
        EXPECT_NEAR(m->cycles[1].com_height, 5.0e-3 - 0.5 * g * T * T, 1e-9);
    }
    // Then it bounces with restitution 0.9 in both codes, which integrate the contacts
    // differently (velocity Verlet against Gear-5, here at t_c/50), so the heights drift
    // apart bounce by bounce: at most 1.7% apart over these 0.2 s (measured), checked with a
    // margin of 5%. (This part only shows that both runs continue alike; the free fall above
    // is the check of the start.)
    for (std::size_t k = 2; k < a.cycles.size(); ++k)
        EXPECT_NEAR(a.cycles[k].com_height, b.cycles[k].com_height,
                    0.05 * a.cycles[k].com_height)
            << "cycle " << k;
    fs::remove(dir / "drop.csv");
    const LammpsImport again = import_lammps((dir / "lammps").string());
    EXPECT_EQ(again.result.measurement.samples, b.samples);
    EXPECT_EQ(again.config.scenario.particles.count, 1U);
    fs::remove_all(dir);
}

/// Runs a shell command line; returns its exit status.
int shell(const std::string& command) {
    const int rc = std::system(command.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

nlohmann::json read_json(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return nlohmann::json::parse(text.str());
}

TEST(LammpsCli, ExportRunImportAndSweepWithBothEngines) {
    const fs::path dir = work_dir("cli");
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string cli = VIBROBED_CLI;
    {
        std::ofstream f(dir / "bed.toml");
        f << "engine = \"md\"\n" << kPaperBed;
    }
    // export, LAMMPS by hand (serial), import.
    ASSERT_EQ(shell(fmt::format("{} export lammps {} --out {} --set run.transient_cycles=1 "
                                "--set run.measure_cycles=8 --set output.snapshot_interval=2 > {} 2>&1",
                                cli, (dir / "bed.toml").string(), (dir / "deck").string(),
                                (dir / "export.txt").string())),
              0);
    ASSERT_TRUE(fs::exists(dir / "deck" / "in.lammps"));
    ASSERT_EQ(shell(fmt::format("cd {} && OMP_NUM_THREADS=1 lmp -in in.lammps -log log.lammps "
                                "-screen none -nocite",
                                (dir / "deck").string())),
              0);
    ASSERT_EQ(shell(fmt::format("{} import lammps {} --out {} > {} 2>&1", cli,
                                (dir / "deck").string(), (dir / "imported").string(),
                                (dir / "import.txt").string())),
              0);
    const auto summary = read_json(dir / "imported" / "summary.json");
    EXPECT_EQ(summary.at("engine"), "lammps");
    const auto& o = summary;
    // What LAMMPS does not report is null; h_cm is there.
    EXPECT_TRUE(o.at("sigma").is_null());
    EXPECT_TRUE(o.at("t_ev").is_null());
    EXPECT_TRUE(o.at("max_overlap_over_d").is_null());
    EXPECT_GT(o.at("h_cm_phase0").get<double>(), 1.8e-3);
    EXPECT_TRUE(fs::exists(dir / "imported" / "profile.csv"));
    EXPECT_TRUE(fs::exists(dir / "imported" / "timeseries.csv"));
    EXPECT_TRUE(fs::exists(dir / "imported" / "final.csv"));
    // The frames as `vibrobed run` writes them: phase zero of cycles 0, 2, ..., 8.
    {
        std::ifstream in(dir / "imported" / "snapshots.xyz");
        std::string line, cycles;
        while (std::getline(in, line))
            if (const auto at = line.find(" cycle="); at != std::string::npos)
                cycles += line.substr(at + 7, line.find(' ', at + 7) - at - 7) + ",";
        EXPECT_EQ(cycles, "0,2,4,6,8,");
    }
    // Importing an export whose run has not happened fails with exit 2, naming the file.
    ASSERT_EQ(shell(fmt::format("{} export lammps {} --out {} > /dev/null 2>&1", cli,
                                (dir / "bed.toml").string(), (dir / "unrun").string())),
              0);
    EXPECT_EQ(shell(fmt::format("{} import lammps {} > /dev/null 2>&1", cli,
                                (dir / "unrun").string())),
              2);

    // A sweep of one point on both engines: both runs are stored with their engine.
    {
        std::ofstream f(dir / "sweep.toml");
        f << "base = \"bed.toml\"\nengines = [\"md\", \"lammps\"]\n[set]\n"
             "\"run.transient_cycles\" = 1\n\"run.measure_cycles\" = 8\n[vary]\n"
             "\"drive.acceleration\" = [10.0]\n";
    }
    ASSERT_EQ(shell(fmt::format("{} sweep {} --out {} --jobs 1 --quiet > {} 2>&1", cli,
                                (dir / "sweep.toml").string(), (dir / "sweep").string(),
                                (dir / "sweep.txt").string())),
              0);
    std::vector<std::string> engines;
    for (const auto& e : fs::directory_iterator(dir / "sweep" / "runs"))
        engines.push_back(read_json(e.path() / "summary.json").at("engine"));
    std::sort(engines.begin(), engines.end());
    EXPECT_EQ(engines, (std::vector<std::string>{"lammps", "md"}));
    fs::remove_all(dir);
}

} // namespace
} // namespace vibrobed

// Trajectory files read back by other programs' libraries: H5MD through h5py, VTK through
// Python's XML parser (tests/io/read_trajectory.py). Values are compared exactly with the
// snapshots the writers were given: those of a real run in 2D, hand-made ones in 1D, 2D
// and 3D (spins, periodic boundaries).
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/summary.hpp"
#include "vibrobed/io/trajectory.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/runner/run.hpp"

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>

namespace fs = std::filesystem;
using namespace vibrobed;
using nlohmann::json;

namespace {

// A small fast bed (N = 20): 10 measured cycles, a frame every 5 (cycles 0, 5, 10).
const char* kBed = R"(seed = 3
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
measure_cycles = 10
samples_per_cycle = 4
[output]
snapshot_interval = 5
)";

fs::path fresh_dir(const std::string& tag) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("vibrobed_traj_") + tag + "_" + info->test_suite_name();
    for (auto& c : name)
        if (c == '/') c = '_'; // typed suites are named "Suite/0"
    // The process id keeps concurrent runs of the suite (other checkouts) apart.
    const auto d = fs::temp_directory_path() / (name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// The trajectory as read by read_trajectory.py (h5py or xml.etree).
json read_back(const std::string& kind, const fs::path& file) {
    const fs::path out = file.string() + ".json", err = file.string() + ".err";
    const std::string cmd = std::string(VIBROBED_PYTHON) + " " + VIBROBED_TRAJECTORY_READER + " " +
                            kind + " " + file.string() + " >" + out.string() + " 2>" + err.string();
    const int raw = std::system(cmd.c_str());
    if (!(WIFEXITED(raw) && WEXITSTATUS(raw) == 0)) {
        ADD_FAILURE() << cmd << " failed (python3-h5py installed?):\n" << slurp(err);
        return json::object();
    }
    return json::parse(slurp(out));
}

template <int Dim> std::vector<double> flat(const std::vector<Vec<Dim>>& v) {
    std::vector<double> out;
    for (const auto& x : v) out.insert(out.end(), x.c.begin(), x.c.end());
    return out;
}

/// Rows [frames][...] of an h5py value list, flattened per frame.
std::vector<double> flatten(const json& j) {
    std::vector<double> out;
    if (j.is_array())
        for (const auto& e : j) {
            const auto sub = flatten(e);
            out.insert(out.end(), sub.begin(), sub.end());
        }
    else
        out.push_back(j.get<double>());
    return out;
}

template <int Dim> std::array<double, 3> embedded(const Vec<Dim>& v) {
    if constexpr (Dim == 1) return {0.0, 0.0, v[0]};
    else if constexpr (Dim == 2) return {v[0], 0.0, v[1]};
    else return {v[0], v[1], v[2]};
}

struct Frame2 {
    Snapshot<2> snap;
    std::size_t cycle;
};

/// Runs the small bed, writing every format at once, and keeps the frames it wrote.
struct SmallRun {
    RunConfig config;
    RunResult result;
    std::vector<Frame2> frames;
};

SmallRun run_small_bed(const fs::path& dir, const std::string& engine = "md") {
    SmallRun r;
    r.config = parse_scenario(kBed, ".", {"engine=\"" + engine + "\""});
    const auto info = trajectory_info(r.config);
    std::vector<std::unique_ptr<TrajectoryWriter<2>>> writers;
    for (const auto& f : trajectory_format_names())
        writers.push_back(make_trajectory_writer<2>(f, dir.string(), info));
    RunCallbacks cb;
    cb.frame = [&](const AnySnapshot& any, std::size_t cycle) {
        const auto& s = std::get<Snapshot<2>>(any);
        r.frames.push_back({s, cycle});
        for (auto& w : writers) w->write(s, cycle);
    };
    r.result = run_scenario(r.config, cb);
    for (auto& w : writers) {
        EXPECT_EQ(w->frames(), r.frames.size());
        w->commit();
    }
    return r;
}

} // namespace

TEST(H5md, RunIsReadBackByH5pyWithTheRightShapesUnitsAndValues) {
    const auto dir = fresh_dir("h5md");
    const auto run = run_small_bed(dir);
    ASSERT_EQ(run.frames.size(), 3u); // cycles 0, 5, 10 of 10 measured
    EXPECT_FALSE(fs::exists(dir / "trajectory.h5.tmp"));
    const json h = read_back("h5md", dir / "trajectory.h5");
    ASSERT_TRUE(h.contains("h5md")) << h.dump().substr(0, 500);
    const std::size_t F = run.frames.size(), N = run.frames[0].snap.size();
    auto value = [&](const std::string& k) { return h.at(k).at("values"); };
    auto attr = [&](const std::string& k, const std::string& a) { return h.at(k).at("attrs").at(a); };

    // Metadata (H5MD 1.1: version, author, creator; the units module).
    EXPECT_EQ(attr("h5md", "version"), json::array({1, 1}));
    EXPECT_FALSE(attr("h5md/author", "name").get<std::string>().empty());
    EXPECT_EQ(attr("h5md/creator", "name"), "vibrobed");
    EXPECT_EQ(attr("h5md/modules/units", "system"), "SI");
    EXPECT_EQ(json::parse(attr("parameters", "scenario").get<std::string>()), resolved_json(run.config));

    // The box: the data's dimension (2), walls and an open top, edges L and the bed's top.
    EXPECT_EQ(attr("particles/all/box", "dimension"), 2);
    EXPECT_EQ(attr("particles/all/box", "boundary"), json::array({"none", "none"}));
    EXPECT_EQ(h.at("particles/all/box/edges/value").at("shape"), json::array({F, 2}));
    EXPECT_EQ(attr("particles/all/box/edges/value", "unit"), "m");

    // Positions, velocities, diameters: [frames][N][D] and [frames][N], exactly the snapshots.
    EXPECT_EQ(h.at("particles/all/position/value").at("shape"), json::array({F, N, 2}));
    EXPECT_EQ(h.at("particles/all/velocity/value").at("shape"), json::array({F, N, 2}));
    EXPECT_EQ(h.at("particles/all/diameter/value").at("shape"), json::array({F, N}));
    EXPECT_EQ(h.at("particles/all/mass").at("shape"), json::array({N}));
    EXPECT_EQ(attr("particles/all/position/value", "unit"), "m");
    EXPECT_EQ(attr("particles/all/velocity/value", "unit"), "m s-1");
    EXPECT_EQ(attr("particles/all/diameter/value", "unit"), "m");
    EXPECT_EQ(attr("particles/all/mass", "unit"), "kg");
    EXPECT_EQ(attr("particles/all/position/time", "unit"), "s");
    EXPECT_EQ(h.at("particles/all/position/step").at("dtype"), "<i8");
    // The engines track rotation: a spin element with one component per bead in 2D, in 1/s
    // (all zero in this frictionless bed).
    ASSERT_EQ(run.frames[0].snap.spin.size(), run.frames[0].snap.size());
    ASSERT_TRUE(h.contains("particles/all/spin"));
    EXPECT_EQ(attr("particles/all/spin/value", "unit"), "s-1");
    for (double w : flatten(value("particles/all/spin/value"))) EXPECT_EQ(w, 0.0);
    const auto pos = value("particles/all/position/value");
    const auto vel = value("particles/all/velocity/value");
    const auto dia = value("particles/all/diameter/value");
    const auto edges = value("particles/all/box/edges/value");
    for (std::size_t f = 0; f < F; ++f) {
        const auto& s = run.frames[f].snap;
        EXPECT_EQ(value("particles/all/position/step")[f], run.frames[f].cycle);
        EXPECT_EQ(value("particles/all/position/time")[f].get<double>(), s.time);
        EXPECT_EQ(flatten(pos[f]), flat(s.position)) << "frame " << f;
        EXPECT_EQ(flatten(vel[f]), flat(s.velocity)) << "frame " << f;
        EXPECT_EQ(flatten(dia[f]), s.diameter) << "frame " << f;
        EXPECT_EQ(edges[f][0].get<double>(), 8e-3);
        EXPECT_EQ(edges[f][1].get<double>(), frame_height(s, trajectory_info(run.config)));
        EXPECT_GT(edges[f][1].get<double>(), 1e-3);
        // h_cm at each frame is the run's own phase-zero h_cm of that cycle (timeseries.csv;
        // the closing instant of the last cycle, k = 10, starts no cycle and has no row).
        const double hcm = value("observables/h_cm/value")[f].get<double>();
        EXPECT_EQ(hcm, com_height(s));
        const auto& cycles = run.result.measurement.cycles;
        if (run.frames[f].cycle < cycles.size())
            EXPECT_EQ(hcm, cycles[run.frames[f].cycle].com_height);
        else
            EXPECT_EQ(run.frames[f].cycle, cycles.size());
        EXPECT_EQ(value("observables/plate_position/value")[f].get<double>(), s.plate_position);
        EXPECT_EQ(value("observables/plate_velocity/value")[f].get<double>(), s.plate_velocity);
        EXPECT_EQ(value("observables/kinetic_energy/value")[f].get<double>(), kinetic_energy(s));
        EXPECT_EQ(value("observables/potential_energy/value")[f].get<double>(),
                  potential_energy(s, 9.81));
    }
    EXPECT_EQ(flatten(value("particles/all/mass")), run.frames[0].snap.mass);
    // At phase zero the plate is at z0 = A0 sin(2 pi k) = 0 moving up at A0 omega.
    EXPECT_NEAR(value("observables/plate_position/value")[1].get<double>(), 0.0, 1e-15);
    EXPECT_NEAR(value("observables/plate_velocity/value")[1].get<double>(),
                run.result.observables.A0_omega, 1e-12);
    EXPECT_EQ(attr("observables/h_cm/value", "unit"), "m");
    EXPECT_EQ(attr("observables/plate_velocity/value", "unit"), "m s-1");
    EXPECT_EQ(attr("observables/kinetic_energy/value", "unit"), "J");

    // One clock: every element's step and time are hard links to the position's (H5MD
    // requires it of the box).
    const auto step_addr = h.at("particles/all/position/step").at("address");
    const auto time_addr = h.at("particles/all/position/time").at("address");
    for (const char* e : {"particles/all/velocity", "particles/all/diameter", "particles/all/box/edges",
                          "observables/h_cm", "observables/plate_position"}) {
        EXPECT_EQ(h.at(std::string(e) + "/step").at("address"), step_addr) << e;
        EXPECT_EQ(h.at(std::string(e) + "/time").at("address"), time_addr) << e;
    }
    if (!HasFailure()) fs::remove_all(dir);
}

TEST(Vtk, RunIsReadBackAsPolyDataFramesIndexedByTime) {
    const auto dir = fresh_dir("vtk");
    const auto run = run_small_bed(dir);
    ASSERT_EQ(run.frames.size(), 3u);
    EXPECT_FALSE(fs::exists(dir / "trajectory.tmp"));
    const json v = read_back("vtk", dir / "trajectory.pvd");
    ASSERT_EQ(v.value("type", ""), "Collection");
    ASSERT_EQ(v.at("frames").size(), run.frames.size());
    for (std::size_t f = 0; f < run.frames.size(); ++f) {
        const auto& s = run.frames[f].snap;
        const auto& e = v["frames"][f];
        const std::size_t n = s.size();
        EXPECT_EQ(e["timestep"].get<double>(), s.time);
        EXPECT_EQ(e["file"], fmt::format("trajectory/cycle_{:06}.vtp", run.frames[f].cycle));
        const auto& p = e["frame"];
        EXPECT_EQ(p["type"], "PolyData");
        EXPECT_EQ(p["piece"]["NumberOfPoints"], std::to_string(n));
        EXPECT_EQ(p["piece"]["NumberOfVerts"], std::to_string(n));
        EXPECT_EQ(p["field"]["TimeValue"]["values"][0].get<double>(), s.time);
        EXPECT_EQ(p["field"]["cycle"]["values"][0], run.frames[f].cycle);
        EXPECT_EQ(p["field"]["plate_position"]["values"][0].get<double>(), s.plate_position);
        std::vector<double> points, velocity;
        for (std::size_t i = 0; i < n; ++i) {
            for (double x : embedded(s.position[i])) points.push_back(x);
            for (double x : embedded(s.velocity[i])) velocity.push_back(x);
        }
        EXPECT_EQ(p["points"]["components"], 3);
        EXPECT_EQ(p["points"]["values"].get<std::vector<double>>(), points);
        EXPECT_EQ(p["point_data"]["velocity"]["values"].get<std::vector<double>>(), velocity);
        EXPECT_EQ(p["point_data"]["diameter"]["values"].get<std::vector<double>>(), s.diameter);
        EXPECT_EQ(p["point_data"]["mass"]["values"].get<std::vector<double>>(), s.mass);
        EXPECT_TRUE(p["point_data"].contains("spin"));
        // One vertex cell per bead.
        std::vector<long> conn, offs;
        for (std::size_t i = 0; i < n; ++i) {
            conn.push_back(static_cast<long>(i));
            offs.push_back(static_cast<long>(i + 1));
        }
        EXPECT_EQ(p["verts"]["connectivity"]["values"].get<std::vector<long>>(), conn);
        EXPECT_EQ(p["verts"]["offsets"]["values"].get<std::vector<long>>(), offs);
    }
    if (!HasFailure()) fs::remove_all(dir);
}

TEST(Trajectory, FramesDoNotChangeTheMeasurement) {
    // The reason output.snapshot_interval and output.trajectory stay out of the run id:
    // the same scenario with and without frames gives the same observables, in both engines.
    for (const char* engine : {"md", "ed"}) {
        const auto with = parse_scenario(kBed, ".", {std::string("engine=\"") + engine + "\"",
                                                     "output.trajectory=\"h5md\""});
        const auto without = parse_scenario(kBed, ".", {std::string("engine=\"") + engine + "\"",
                                                        "output.snapshot_interval=0"});
        std::size_t frames = 0;
        RunCallbacks cb;
        cb.frame = [&](const AnySnapshot&, std::size_t) { ++frames; };
        const auto a = run_scenario(with, cb);
        const auto b = run_scenario(without, cb);
        EXPECT_EQ(frames, 3u) << engine;
        EXPECT_EQ(nlohmann::json(a.observables).dump(), nlohmann::json(b.observables).dump()) << engine;
        auto sa = summary_json(with, a), sb = summary_json(without, b);
        for (auto* s : {&sa, &sb}) {
            s->erase("wall_seconds");
            s->erase("events_per_wall_second");
            (*s)["scenario"].erase("output");
        }
        EXPECT_EQ(sa.dump(), sb.dump()) << engine;
    }
}

TEST(Trajectory, NothingUnderTheFinalNameBeforeCommit) {
    const auto dir = fresh_dir("commit");
    Snapshot<2> s;
    s.time = 0.5;
    s.position = {Vec<2>{{1e-3, 2e-3}}};
    s.velocity = {Vec<2>{{0.0, 0.0}}};
    s.diameter = {1e-3};
    s.mass = {1e-6};
    TrajectoryInfo info;
    info.edges = {8e-3, 0.0, 0.0};
    for (const auto& f : trajectory_format_names()) {
        auto w = make_trajectory_writer<2>(f, dir.string(), info);
        w->write(s, 0);
        EXPECT_FALSE(fs::exists(dir / trajectory_file_name(f))) << f;
        w->commit();
        EXPECT_TRUE(fs::exists(dir / trajectory_file_name(f))) << f;
    }
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
    // An abandoned writer (a failed run) leaves only its temporary.
    const auto dir2 = fresh_dir("abandoned");
    {
        auto w = make_trajectory_writer<2>("h5md", dir2.string(), info);
        w->write(s, 0);
    }
    EXPECT_FALSE(fs::exists(dir2 / "trajectory.h5"));
    EXPECT_TRUE(fs::exists(dir2 / "trajectory.h5.tmp"));
    EXPECT_THROW((void)make_trajectory_writer<2>("pdb", dir2.string(), info), InputError);
    if (!HasFailure()) {
        fs::remove_all(dir);
        fs::remove_all(dir2);
    }
}

TEST(Trajectory, RunCommandWritesTheChosenFormat) {
    const auto dir = fresh_dir("cli");
    std::ofstream(dir / "bed.toml") << kBed;
    auto run = [&](const std::string& args) {
        const auto err = dir / "stderr.txt";
        const int raw = std::system((std::string(VIBROBED_CLI) + " run " + (dir / "bed.toml").string() +
                                     " --quiet " + args + " >/dev/null 2>" + err.string()).c_str());
        return std::make_pair(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(err));
    };
    for (const auto& format : trajectory_format_names()) {
        const auto out = dir / format;
        const auto [status, err] = run("--set output.trajectory='\"" + format + "\"' --out " + out.string());
        ASSERT_EQ(status, 0) << err;
        EXPECT_TRUE(fs::exists(out / trajectory_file_name(format))) << format;
        for (const auto& e : fs::directory_iterator(out))
            EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
        // Only the chosen format is written.
        for (const auto& other : trajectory_format_names())
            if (other != format) EXPECT_FALSE(fs::exists(out / trajectory_file_name(other))) << other;
    }
    EXPECT_EQ(slurp(dir / "h5md" / "trajectory.h5").substr(0, 4), "\x89HDF");
    EXPECT_TRUE(fs::is_directory(dir / "vtk" / "trajectory"));
    const auto [status, err] = run("--set output.trajectory='\"pdb\"' --out " + (dir / "bad").string());
    EXPECT_EQ(status, 2);
    EXPECT_NE(err.find("output.trajectory = \"pdb\": must be one of \"xyz\", \"h5md\", \"vtk\""),
              std::string::npos)
        << err;
    EXPECT_FALSE(fs::exists(dir / "bad"));
    if (!HasFailure()) fs::remove_all(dir);
}

// Hand-made frames in every dimension: the data keep their dimension, spins are written
// when present (2D: one component; VTK: the 3D vector -omega e_y), boundaries follow the
// box.
template <class D> class TrajectoryDims : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 1>, std::integral_constant<int, 2>,
                              std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(TrajectoryDims, Dims);

TYPED_TEST(TrajectoryDims, H5mdAndVtkKeepTheDimensionSpinsAndBoundaries) {
    constexpr int Dim = TypeParam::value;
    constexpr std::size_t S = spin_components<Dim>;
    const auto dir = fresh_dir("dim" + std::to_string(Dim));
    TrajectoryInfo info;
    info.dimension = Dim;
    // Keys set one by one: assigning a braced list here leaks the object it builds
    // (LeakSanitizer, with GCC 12 and clang 14 alike, nlohmann::json 3.11.2).
    info.scenario["seed"] = 7;
    info.scenario["dimension"] = Dim;
    info.gravity = 9.81;
    // Periodic sides of width 5 mm; a lid at 9 mm.
    for (int k = 0; k + 1 < Dim; ++k) {
        info.edges[static_cast<std::size_t>(k)] = 5e-3;
        info.periodic[static_cast<std::size_t>(k)] = true;
    }
    info.edges[Dim - 1] = 9e-3;
    std::vector<Snapshot<Dim>> frames(2);
    for (std::size_t f = 0; f < frames.size(); ++f) {
        auto& s = frames[f];
        s.time = 0.25 * static_cast<double>(f + 1);
        s.plate_position = 1e-4 * static_cast<double>(f);
        s.plate_velocity = -0.3;
        for (std::size_t i = 0; i < 3; ++i) {
            Vec<Dim> r, v;
            for (int k = 0; k < Dim; ++k) {
                r[static_cast<std::size_t>(k)] = 1e-3 * static_cast<double>(i + 1) + 1e-4 * k + 1e-5 * static_cast<double>(f);
                v[static_cast<std::size_t>(k)] = 0.1 * static_cast<double>(k + 1) - 0.05 * static_cast<double>(i);
            }
            s.position.push_back(r);
            s.velocity.push_back(v);
            s.diameter.push_back(1e-3 * (1.0 + 0.1 * static_cast<double>(i)));
            s.mass.push_back(2e-6);
            if constexpr (S > 0) {
                Spin<Dim> w{};
                for (std::size_t k = 0; k < S; ++k) w[k] = 10.0 * static_cast<double>(i + 1) + static_cast<double>(k);
                s.spin.push_back(w);
            }
        }
    }
    auto write_all = [&](const char* format, const fs::path& where) {
        auto w = make_trajectory_writer<Dim>(format, where.string(), info);
        for (std::size_t f = 0; f < frames.size(); ++f) w->write(frames[f], 3 * f);
        w->commit();
    };
    for (const char* format : {"h5md", "vtk", "xyz"}) write_all(format, dir);
    // The same frames give the same bytes (no time stamps in the HDF5 objects).
    fs::create_directories(dir / "again");
    write_all("h5md", dir / "again");
    EXPECT_EQ(slurp(dir / "again" / "trajectory.h5"), slurp(dir / "trajectory.h5"));

    const json h = read_back("h5md", dir / "trajectory.h5");
    ASSERT_TRUE(h.contains("particles/all/box")) << h.dump().substr(0, 300);
    EXPECT_EQ(h["particles/all/box"]["attrs"]["dimension"], Dim);
    json boundary = json::array();
    for (int k = 0; k + 1 < Dim; ++k) boundary.push_back("periodic");
    boundary.push_back("none");
    EXPECT_EQ(h["particles/all/box"]["attrs"]["boundary"], boundary);
    EXPECT_EQ(h["particles/all/position/value"]["shape"], json::array({2, 3, Dim}));
    for (std::size_t f = 0; f < frames.size(); ++f) {
        EXPECT_EQ(flatten(h["particles/all/position/value"]["values"][f]), flat(frames[f].position));
        EXPECT_EQ(flatten(h["particles/all/velocity/value"]["values"][f]), flat(frames[f].velocity));
        EXPECT_EQ(h["particles/all/position/step"]["values"][f], 3 * f);
        std::vector<double> e(Dim, 5e-3);
        e[Dim - 1] = 9e-3; // the lid, not the beads' top
        EXPECT_EQ(flatten(h["particles/all/box/edges/value"]["values"][f]), e);
    }
    if constexpr (S == 0) {
        EXPECT_FALSE(h.contains("particles/all/spin"));
    } else {
        const json shape = S == 1 ? json::array({2, 3}) : json::array({2, 3, S});
        EXPECT_EQ(h["particles/all/spin/value"]["shape"], shape);
        EXPECT_EQ(h["particles/all/spin/value"]["attrs"]["unit"], "s-1");
        std::vector<double> w;
        for (const auto& x : frames[1].spin) w.insert(w.end(), x.begin(), x.end());
        EXPECT_EQ(flatten(h["particles/all/spin/value"]["values"][1]), w);
    }

    const json v = read_back("vtk", dir / "trajectory.pvd");
    ASSERT_EQ(v["frames"].size(), 2u);
    const auto& p = v["frames"][1]["frame"];
    std::vector<double> points, spin;
    for (std::size_t i = 0; i < 3; ++i) {
        for (double x : embedded(frames[1].position[i])) points.push_back(x);
        if constexpr (S == 1) spin.insert(spin.end(), {0.0, -frames[1].spin[i][0], 0.0});
        if constexpr (S == 3) spin.insert(spin.end(), frames[1].spin[i].begin(), frames[1].spin[i].end());
    }
    EXPECT_EQ(p["points"]["values"].get<std::vector<double>>(), points);
    if constexpr (S == 0) EXPECT_FALSE(p["point_data"].contains("spin"));
    else EXPECT_EQ(p["point_data"]["spin"]["values"].get<std::vector<double>>(), spin);

    // Extended XYZ: two frames of 3 beads, positions embedded as in VTK, the cell periodic
    // along the periodic axes.
    const std::string xyz = slurp(dir / "snapshots.xyz");
    EXPECT_EQ(std::count(xyz.begin(), xyz.end(), '\n'), 2 * (3 + 2));
    const std::string pbc = Dim == 1 ? "pbc=\"F F F\"" : Dim == 2 ? "pbc=\"T F F\"" : "pbc=\"T T F\"";
    EXPECT_NE(xyz.find(pbc), std::string::npos) << xyz.substr(0, 300);
    if (!this->HasFailure()) fs::remove_all(dir);
}

// Scenario geometry keys in 1D, 2D and 3D: dimension, [box] width/depth/sides/shape/radius,
// particles.stacking; what is refused (one line naming key, value and rule), the resolved
// JSON (2D unchanged, 3D round trip) and the extended-XYZ cell.
#include "vibrobed/core/error.hpp"
#include "vibrobed/analysis/run_id.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/trajectory.hpp"
#include "vibrobed/observe/resting_height.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <unistd.h>

using namespace vibrobed;

namespace {

const char* kBed2 = R"(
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
)";

std::string bed3(const std::string& box) {
    return "dimension = 3\n[particles]\ncount = 200\ndiameter = 1e-3\n[box]\n" + box +
           "\n[drive]\nfrequency = 40.0\nacceleration = 10.0\n[contact]\nrestitution = 0.92\n"
           "contact_time = 7e-5\n";
}
const char* kColumn = R"(
dimension = 1
[particles]
count = 20
diameter = 1e-3
[drive]
frequency = 40.0
acceleration = 10.0
[contact]
restitution = 0.9975
contact_time = 7e-5
)";

/// The InputError of parsing the text with the overrides (its key and one-line message).
struct Refusal {
    std::string key;
    std::string message;
};
Refusal refusal(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
        (void)parse_scenario(text, ".", sets);
    } catch (const InputError& e) {
        return {e.key().value_or(""), e.what()};
    }
    return {"", ""};
}

} // namespace

TEST(ScenarioGeometry, ThreeDimensionalBoxDefaultsToASquareFloor) {
    const auto c = parse_scenario(bed3("width = 8e-3"));
    EXPECT_EQ(c.scenario.dim, 3);
    EXPECT_FALSE(c.scenario.box.cylinder());
    EXPECT_EQ(c.scenario.box.depth, 8e-3);
    EXPECT_EQ(c.scenario.box.extent(1), 8e-3);
    EXPECT_EQ(c.scenario.box.floor_area(), 64e-6);
    EXPECT_EQ(c.scenario.particles.stacking, Stacking::hcp);
    const auto d = parse_scenario(bed3("width = 8e-3\ndepth = 5e-3\nsides = \"periodic\""), ".",
                                  {"particles.stacking=\"fcc\""});
    EXPECT_EQ(d.scenario.box.extent(0), 8e-3);
    EXPECT_EQ(d.scenario.box.extent(1), 5e-3);
    EXPECT_TRUE(d.scenario.box.periodic_sides());
    EXPECT_EQ(d.scenario.particles.stacking, Stacking::fcc);
}

TEST(ScenarioGeometry, CylinderHasARadiusInsteadOfWidthAndDepth) {
    const auto c =
        parse_scenario(bed3("shape = \"cylinder\"\nradius = 6e-3\ntop = \"wall\"\nheight = 0.05"));
    const Box& b = c.scenario.box;
    EXPECT_TRUE(b.cylinder());
    EXPECT_EQ(b.radius, 6e-3);
    EXPECT_EQ(b.axis(), 6e-3);
    EXPECT_EQ(b.extent(0), 12e-3);
    EXPECT_EQ(b.extent(1), 12e-3);
    EXPECT_NEAR(b.floor_area(), 3.141592653589793 * 36e-6, 1e-18);
    EXPECT_FALSE(b.periodic_sides());
    EXPECT_TRUE(b.has_lid());
}

TEST(ScenarioGeometry, ColumnHasNoBox) {
    const auto c = parse_scenario(kColumn);
    EXPECT_EQ(c.scenario.dim, 1);
    EXPECT_TRUE(c.scenario.box.has_plate());
    EXPECT_TRUE(c.scenario.box.open_top());
    const auto st = build_initial_state<1>(c.scenario);
    EXPECT_EQ(st.size(), 20u);
}

TEST(ScenarioGeometry, BadGeometryIsRefusedNamingTheKey) {
    struct Case {
        std::string text;
        std::vector<std::string> sets;
        std::string key;
    };
    const std::vector<Case> cases = {
        {kBed2, {"box.depth=5e-3"}, "box.depth"},                      // depth in 2D
        {kBed2, {"box.radius=5e-3"}, "box.radius"},                    // radius in 2D
        {kBed2, {"box.shape=\"cylinder\""}, "box.shape"},              // cylinder in 2D
        {kBed2, {"particles.stacking=\"fcc\""}, "particles.stacking"}, // stacking in 2D
        {kColumn, {"box.width=5e-3"}, "box"},                          // a [box] table in 1D
        {bed3("width = 8e-3"), {"box.radius=3e-3"}, "box.radius"},     // radius with a box
        {bed3("width = 8e-3"), {"box.depth=0"}, "box.depth"},
        {bed3("width = 8e-3"), {"box.depth=0.5e-3"}, "box.depth"}, // shallower than a bead
        {bed3("width = 8e-3"), {"box.shape=\"sphere\""}, "box.shape"},
        {bed3("width = 8e-3"), {"particles.stacking=\"abab\""}, "particles.stacking"},
        {bed3("shape = \"cylinder\"\nradius = 0.4e-3"), {}, "box.radius"}, // narrower than a bead
        {bed3("shape = \"cylinder\"\nradius = 6e-3\nwidth = 12e-3"), {}, "box.width"},
        {bed3("shape = \"cylinder\"\nradius = 6e-3\ndepth = 12e-3"), {}, "box.depth"},
        {bed3("shape = \"cylinder\"\nradius = 6e-3\nsides = \"periodic\""), {}, "box.sides"},
        {bed3("shape = \"cylinder\"\nradius = 6e-3\nsides = \"walls\""), {}, "box.sides"},
        {bed3("shape = \"cylinder\""), {}, "box.radius"}, // no radius
        {bed3("depth = 5e-3"), {}, "box.width"},          // no width
        // Floors that hold no hexagonal layer (n_b of h_cm0 zero or meaningless).
        {bed3("shape = \"cylinder\"\nradius = 0.6e-3"), {}, "box.radius"},
        {bed3("width = 1.5e-3"), {}, "box.width"},
        {bed3("width = 8e-3\ndepth = 1.2e-3"), {}, "box.depth"},
        {kBed2, {"dimension=4"}, "dimension"},
    };
    for (const auto& c : cases) {
        const Refusal r = refusal(c.text, c.sets);
        const std::string what = c.sets.empty() ? c.text : c.sets.front();
        EXPECT_NE(r.message.find(c.key), std::string::npos) << what << " -> " << r.message;
        EXPECT_EQ(r.message.find('\n'), std::string::npos) << r.message;
        EXPECT_FALSE(r.message.empty()) << what;
    }
    // The structured fields: key, value and rule of a cylinder narrower than a bead.
    try {
        (void)parse_scenario(bed3("shape = \"cylinder\"\nradius = 0.4e-3"));
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("box.radius = 0.0004"), std::string::npos) << e.what();
    }
}

TEST(ScenarioGeometry, ValidationOfProgrammaticScenarios) {
    // The same rules hold for scenarios built in code (Scenario::problems).
    Scenario s;
    s.dim = 2;
    s.particles.count = 10;
    s.box.width = 10e-3;
    s.box.depth = 5e-3;
    s.contact = ContactSpec::linear(0.9, 0.95, 1e-5);
    ASSERT_FALSE(s.problems().empty());
    EXPECT_NE(std::string(s.problems().front().what()).find("box.depth"), std::string::npos);
    s.dim = 3;
    EXPECT_TRUE(s.problems().empty());
    s.box.shape = BoxShape::cylinder;
    EXPECT_FALSE(s.problems().empty()); // width and depth with a cylinder
    s.box.width = s.box.depth = 0.0;
    s.box.radius = 0.3e-3;
    ASSERT_EQ(s.problems().size(), 1u);
    EXPECT_NE(std::string(s.problems().front().what()).find("box.radius"), std::string::npos);
    s.box.radius = 3e-3;
    EXPECT_TRUE(s.problems().empty());
    s.dim = 1;
    EXPECT_FALSE(s.problems().empty());
    s.box = Box{};
    EXPECT_TRUE(s.problems().empty());
}

TEST(ScenarioGeometry, LatticeThatDoesNotFitUnderALidIsRefused) {
    // 3D box 5 d x 5 d, lid at 3 d: three layers of HCP (23 + 22 + 23 = 68 beads) fit.
    const auto c = parse_scenario(bed3("width = 5e-3\ntop = \"wall\"\nheight = 3e-3"), ".",
                                  {"particles.count=100"});
    try {
        (void)build_initial_state<3>(c.scenario);
        FAIL() << "100 beads under a lid at 3 d";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "particles.count");
        EXPECT_NE(std::string(e.what()).find("at most 68"), std::string::npos) << e.what();
    }
}

TEST(ScenarioGeometry, ResolvedJson2DIsUnchanged) {
    // The resolved scenario of a 2D file: no 3D key appears, and an open top has no height;
    // the run id hashes it as it did before either (height 0 with an open top).
    const auto j = resolved_json(parse_scenario(kBed2));
    EXPECT_EQ(j["box"].dump(), R"({"bottom":"plate","sides":"walls","top":"open","width":0.013})");
    EXPECT_EQ(run_id_scenario(j)["box"].dump(),
              R"({"bottom":"plate","height":0.0,"sides":"walls","top":"open","width":0.013})");
    EXPECT_FALSE(j["particles"].contains("stacking"));
    EXPECT_EQ(j["dimension"], 2);
}

TEST(ScenarioGeometry, ResolvedJson3DAnd1DRoundTrip) {
    for (const std::string& text :
         {bed3("width = 8e-3\ndepth = 5e-3"), bed3("width = 8e-3\nsides = \"periodic\""),
          bed3("shape = \"cylinder\"\nradius = 6e-3"), std::string(kColumn)}) {
        const auto c = parse_scenario(text);
        const auto j = resolved_json(c);
        std::vector<std::string> sets{"dimension=" + j["dimension"].dump()};
        for (const auto& [table, body] : j.items()) {
            if (!body.is_object()) continue;
            for (const auto& [k, v] : body.items()) {
                // An open top's resolved height is 0, a key the file may not give.
                if (table == "box" && k == "height" && body["top"] == "open") continue;
                sets.push_back(table + "." + k + "=" + v.dump());
            }
        }
        const auto c2 = parse_scenario("", ".", sets);
        EXPECT_EQ(resolved_json(c2), j) << text;
    }
    const auto cyl = resolved_json(parse_scenario(bed3("shape = \"cylinder\"\nradius = 6e-3")));
    EXPECT_EQ(cyl["box"]["shape"], "cylinder");
    EXPECT_FALSE(cyl["box"].contains("width"));
    EXPECT_FALSE(cyl["box"].contains("sides"));
    EXPECT_FALSE(resolved_json(parse_scenario(kColumn)).contains("box"));
}

namespace {
/// The comment line of the first frame of an XYZ trajectory of the scenario.
template <int Dim> std::string xyz_comment(const RunConfig& c, const Snapshot<Dim>& snapshot) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("vibrobed_xyz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    auto w = make_trajectory_writer<Dim>("xyz", dir.string(), trajectory_info(c));
    w->write(snapshot, 0);
    w->commit();
    std::ifstream in(dir / trajectory_file_name("xyz"));
    std::string count, comment;
    std::getline(in, count);
    std::getline(in, comment);
    std::filesystem::remove_all(dir);
    return comment;
}
} // namespace

TEST(ScenarioGeometry, TrajectoryCellIsTheContainer) {
    // The cell of a 3D box is width x depth, of a cylinder its bounding box 2R x 2R (origin
    // 0, axis at x = y = R); the height is the top of the highest bead under an open top.
    Snapshot<3> s3;
    s3.position = {Vec<3>{{1e-3, 2e-3, 4e-3}}};
    s3.velocity = {Vec<3>{}};
    s3.diameter = {1e-3};
    s3.mass = {1e-6};
    const auto box = parse_scenario(bed3("width = 8e-3\ndepth = 5e-3"));
    const auto info = trajectory_info(box);
    EXPECT_EQ(info.edges[0], 8e-3);
    EXPECT_EQ(info.edges[1], 5e-3);
    EXPECT_NE(xyz_comment(box, s3).find("Lattice=\"0.008 0 0 0 0.005 0 0 0 0.0045\""),
              std::string::npos);
    const auto per = parse_scenario(bed3("width = 8e-3\nsides = \"periodic\""));
    EXPECT_NE(xyz_comment(per, s3).find("pbc=\"T T F\""), std::string::npos);
    const auto cyl = parse_scenario(bed3("shape = \"cylinder\"\nradius = 6e-3"));
    EXPECT_EQ(trajectory_info(cyl).edges[1], 12e-3);
    EXPECT_NE(xyz_comment(cyl, s3).find("Lattice=\"0.012 0 0 0 0.012 0 0 0 0.0045\""),
              std::string::npos);
    EXPECT_NE(xyz_comment(cyl, s3).find("pbc=\"F F F\""), std::string::npos);
    // 2D: width, one diameter, height.
    Snapshot<2> s2;
    s2.position = {Vec<2>{{1e-3, 4e-3}}};
    s2.velocity = {Vec<2>{}};
    s2.diameter = {1e-3};
    s2.mass = {1e-6};
    EXPECT_NE(
        xyz_comment(parse_scenario(kBed2), s2).find("Lattice=\"0.013 0 0 0 0.001 0 0 0 0.0045\""),
        std::string::npos);
}

TEST(ScenarioGeometry, ThreeDimensionalExamplesParseAndPack) {
    // examples/3d: the layers and X stated in their headers, and a lattice that fits (the
    // test of every example runs them, tests/regression/test_cli.cpp).
    struct Example {
        const char* file;
        double layers; // N / n_b
        double h_cm0;  // [m]
    };
    for (const Example& e : {Example{"box_fig5_in_3d.toml", 4.0, 1.725e-3},
                             Example{"cylinder_huan2004.toml", 3.0, 2.632e-3}}) {
        const auto c =
            load_scenario_file(std::string(VIBROBED_SOURCE_DIR) + "/examples/3d/" + e.file);
        const Scenario& s = c.scenario;
        ASSERT_EQ(s.dim, 3) << e.file;
        const Floor f = floor_of(s.box, 3);
        const double n = static_cast<double>(s.particles.count);
        EXPECT_NEAR(n / beads_per_layer(f, s.particles.diameter), e.layers, 0.01) << e.file;
        EXPECT_NEAR(resting_com_height(f, n, s.particles.diameter), e.h_cm0, 0.0005e-3) << e.file;
        const auto st = build_initial_state<3>(s);
        EXPECT_EQ(st.size(), s.particles.count) << e.file;
    }
}

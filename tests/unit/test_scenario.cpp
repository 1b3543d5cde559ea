// Scenario: Eq. 14, the lattice initial condition, random placement, and TOML parsing rules.
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

using namespace vibrobed;

namespace {
Scenario paper_bed(std::size_t n = 50) {
    Scenario s;
    s.particles.count = n;
    s.particles.diameter = 1e-3;
    s.box.width = 13e-3;
    s.contact = ContactSpec::linear(0.92, 0.96, 7e-5);
    s.drive = {1.55e-3, 40.0};
    return s;
}
double mean_height(const ParticleState<2>& st) {
    double h = 0.0;
    for (const auto& r : st.position) h += r.z();
    return h / static_cast<double>(st.size());
}
const char* kMinimal = R"(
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
} // namespace

TEST(RestingHeight, Eq14PaperValue) {
    // N = 50, L = 13 d0 between walls: n_b = 12.5, n_h = 4, n_0 = 0,
    // h_cm0 = d0/2 (1 + 3 sqrt(3)/2) = 1.79904e-3 m (paper: 1.8e-3 m).
    const double nb = beads_per_layer(13e-3, 1e-3, false);
    EXPECT_DOUBLE_EQ(nb, 12.5);
    const double h0 = resting_com_height(50, nb, 1e-3);
    EXPECT_NEAR(h0, 1.79904e-3, 1e-8);
    EXPECT_NEAR(h0, 0.5e-3 * (1.0 + 1.5 * std::sqrt(3.0)), 1e-15);
    EXPECT_DOUBLE_EQ(beads_per_layer(14e-3, 1e-3, true), 14.0);
}

TEST(RestingHeight, PartialLastLayer) {
    // N = 30, n_b = 12.5: n_h = 2, n_0 = 5; direct sum of Eq. 14's two terms.
    const double s3 = std::sqrt(3.0);
    const double expect = 12.5e-3 / 60.0 * ((1 - s3 / 2) * 2 + s3 / 2 * 4) + 5e-3 / 60.0 * (1 + s3 * 2);
    EXPECT_NEAR(resting_com_height(30, 12.5, 1e-3), expect, 1e-15);
}

TEST(InitialState, LatticeMatchesEq14) {
    const Scenario s = paper_bed();
    const auto st = build_initial_state<2>(s);
    ASSERT_EQ(st.size(), 50u);
    // Rows alternate 13 and 12 beads; Eq. 14 is the mean of the two stackings.
    EXPECT_NEAR(mean_height(st), 1.79904e-3, 2e-5);
    int bottom = 0;
    for (const auto& r : st.position) bottom += std::abs(r.z() - 0.5e-3) < 1e-12;
    EXPECT_EQ(bottom, 13);
    // No overlaps, all inside the walls.
    for (std::size_t i = 0; i < st.size(); ++i) {
        EXPECT_GE(st.position[i][0], 0.5e-3 - 1e-15);
        EXPECT_LE(st.position[i][0], 12.5e-3 + 1e-15);
        for (std::size_t j = i + 1; j < st.size(); ++j)
            EXPECT_GE(norm(st.position[i] - st.position[j]), 1e-3 * (1 - 1e-12));
    }
}

TEST(InitialState, RandomPlacementDoesNotOverlapAndIsSeeded) {
    Scenario s = paper_bed();
    s.particles.initial = InitialPlacement::random;
    s.particles.polydispersity = 0.05;
    s.particles.initial_velocity = InitialVelocity::random;
    s.particles.initial_speed = 0.3;
    const auto a = build_initial_state<2>(s);
    const auto b = build_initial_state<2>(s);
    ASSERT_EQ(a.size(), 50u);
    double v2 = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a.position[i], b.position[i]);
        EXPECT_GE(a.diameter[i], 0.975e-3);
        EXPECT_LE(a.diameter[i], 1.025e-3);
        EXPECT_GE(a.position[i].z(), 0.5 * a.diameter[i]);
        v2 += norm2(a.velocity[i]);
        for (std::size_t j = i + 1; j < a.size(); ++j)
            EXPECT_GE(norm(a.position[i] - a.position[j]), 0.5 * (a.diameter[i] + a.diameter[j]));
    }
    EXPECT_NEAR(std::sqrt(v2 / 50.0), 0.3, 1e-12);
    s.seed = 2;
    EXPECT_NE(build_initial_state<2>(s).position[0], a.position[0]);
}

TEST(InitialState, TooManyBeadsForALidIsAnInputError) {
    Scenario s = paper_bed(200);
    s.box.top = TopBoundary::wall;
    s.box.height = 5e-3;
    EXPECT_THROW((void)build_initial_state<2>(s), InputError);
}

TEST(ScenarioToml, MinimalFileResolvesDrive) {
    const auto c = parse_scenario(kMinimal);
    EXPECT_EQ(c.engine, EngineKind::md);
    EXPECT_NEAR(c.scenario.drive.dimensionless_accel(9.81), 10.0, 1e-12);
    const double w = 2 * std::numbers::pi * 40.0;
    EXPECT_NEAR(c.scenario.drive.amplitude, 10.0 * 9.81 / (w * w), 1e-15);
    // Default epsilon_w: 1 - eps_w = (1 - eps)/2.
    EXPECT_DOUBLE_EQ(c.scenario.contact.wall_restitution, 0.96);
    EXPECT_DOUBLE_EQ(c.period(), 1.0 / 40.0);
}

// acceleration = 0 with a frequency is a resting plate, as amplitude = 0 is.
TEST(ScenarioToml, ZeroAccelerationIsARestingPlate) {
    const auto c = parse_scenario(kMinimal, ".", {"drive.acceleration=0.0"});
    EXPECT_EQ(c.scenario.drive.amplitude, 0.0);
    EXPECT_EQ(c.scenario.drive.frequency, 40.0);
    EXPECT_FALSE(c.scenario.drive.moving());
    EXPECT_DOUBLE_EQ(c.period(), 1.0 / 40.0);
}

TEST(ScenarioToml, StiffnessFormResolvesToEpsilonAndContactTime) {
    std::string t = kMinimal;
    t.replace(t.find("restitution = 0.92\ncontact_time = 7e-5"),
              std::string("restitution = 0.92\ncontact_time = 7e-5").size(),
              "stiffness_per_mass = 2e9\ndamping = 2e3");
    const auto c = parse_scenario(t);
    EXPECT_NEAR(c.scenario.contact.contact_time, 7.032e-5, 0.001e-5);
    EXPECT_NEAR(c.scenario.contact.restitution, 0.869, 0.0005);
}

TEST(ScenarioToml, ResolvedJsonRoundTrips) {
    const auto c = parse_scenario(kMinimal);
    const auto j = resolved_json(c);
    // Render as TOML-compatible text through the override mechanism: reparse key by key.
    std::vector<std::string> sets;
    for (const auto& [table, body] : j.items()) {
        if (!body.is_object()) continue;
        for (const auto& [k, v] : body.items()) {
            // With an open top the resolved height is 0 (unused; kept for stable run ids), a
            // key the file may not give.
            if (table == "box" && k == "height" && body["top"] == "open") continue;
            sets.push_back(table + "." + k + "=" + v.dump());
        }
    }
    const auto c2 = parse_scenario("", ".", sets);
    EXPECT_EQ(resolved_json(c2), j);
}

namespace {
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
        (void)parse_scenario(text, ".", sets);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}
} // namespace

TEST(ScenarioToml, BadInputNamesTheKey) {
    struct Case {
        std::string set;
        std::string key;
    };
    const std::vector<Case> cases = {
        {"particles.colour=\"red\"", "particles.colour"},
        {"particles.diameter=-1e-3", "particles.diameter"},
        {"particles.diameter=\"big\"", "particles.diameter"},
        {"particles.count=1.5", "particles.count"},
        {"contact.restitution=1.2", "contact.restitution"},
        {"contact.restitution=0", "contact.restitution"},
        {"box.width=0.5e-3", "box.width"},
        {"box.sides=\"round\"", "box.sides"},
        {"md.timestep=1e-5", "md.timestep"},
        {"drive.amplitude=1e-3", "drive.acceleration"},
        {"contact.damping=2e3", "contact.damping"},
        {"engine=\"lbm\"", "engine"},
        {"run.measure_cycles=0", "run.measure_cycles"},
        {"gravity.g=-9.81", "gravity.g"},
        {"box.top=\"wall\"", "box.height"},
    };
    for (const auto& c : cases) {
        const std::string msg = error_of(kMinimal, {c.set});
        EXPECT_NE(msg.find(c.key), std::string::npos) << c.set << " -> " << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
    EXPECT_NE(error_of("[particles]\ncount = 3\n").find("box.width"), std::string::npos);
    EXPECT_NE(error_of("x = [1,\n").find("line"), std::string::npos);
}

// The [contact], [particles] and [ed] keys of the contact laws: resolved values, round trips,
// and bad input refused naming the key (exit 2 in the CLI).
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace vibrobed;

namespace {
const char* kBed = R"(
[particles]
count = 20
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

/// The message of the InputError a scenario with these overrides raises ("" if none); when
/// the error carries a key, it must be the one the message starts with.
std::string error_of(std::vector<std::string> sets) {
    try {
        (void)parse_scenario(kBed, ".", sets);
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos);
        if (e.key()) EXPECT_EQ(msg.rfind(*e.key(), 0), 0u) << msg;
        return msg;
    }
    return "";
}
} // namespace

TEST(ContactInput, PaperScenarioResolvesAsBefore) {
    // No new key appears in the resolved scenario of a frictionless linear bed, so its run
    // id is what it was.
    const auto j = resolved_json(parse_scenario(kBed));
    EXPECT_EQ(j["contact"].size(), 3u);
    EXPECT_FALSE(j["particles"].contains("inertia_factor"));
    EXPECT_FALSE(j["ed"].contains("tangential_restitution"));
}

TEST(ContactInput, FrictionAndHertzRoundTrip) {
    try {
    const auto c = parse_scenario(kBed, ".", {"contact.friction=0.5", "contact.wall_friction=0.3",
                                              "contact.tangential_damping=10.0",
                                              "particles.inertia_factor=0.5"});
    EXPECT_EQ(c.scenario.contact.friction, 0.5);
    EXPECT_EQ(c.scenario.contact.wall_friction_value(), 0.3);
    EXPECT_NEAR(c.scenario.contact.tangential_stiffness_ratio_value(), 2.0 / 7.0, 1e-15);
    const auto j = resolved_json(c);
    EXPECT_EQ(j["contact"]["tangential_stiffness_ratio"], 2.0 / 7.0);
    EXPECT_EQ(j["particles"]["inertia_factor"], 0.5);
    const auto h = parse_scenario(kBed, ".", {"contact.model=\"hertz\"", "contact.contact_time=1e-5",
                                              "contact.reference_speed=0.5"});
    EXPECT_EQ(h.scenario.contact.model, NormalLaw::hertz);
    EXPECT_EQ(resolved_json(h)["contact"]["reference_speed"], 0.5);
    const auto e = parse_scenario(kBed, ".", {"contact.model=\"hertz\"", "contact.contact_time=0",
                                              "contact.youngs_modulus=2e11", "contact.poisson_ratio=0.3"});
    EXPECT_FALSE(resolved_json(e)["contact"].contains("contact_time"));
    } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
    }
}

TEST(ContactInput, BadValuesAreRefusedNamingTheKey) {
    struct Case {
        std::vector<std::string> sets;
        std::string key;
    };
    const std::vector<Case> cases = {
        {{"contact.friction=-0.1"}, "contact.friction"},
        {{"contact.wall_friction=-1"}, "contact.wall_friction"},
        {{"contact.friction=0.5", "contact.tangential_stiffness_ratio=0"}, "contact.tangential_stiffness_ratio"},
        {{"contact.tangential_stiffness_ratio=0.3"}, "contact.tangential_stiffness_ratio"},
        {{"contact.tangential_damping=5.0"}, "contact.tangential_damping"},
        {{"contact.model=\"hertz\"", "contact.youngs_modulus=2e11", "contact.poisson_ratio=0.3"},
         "contact.youngs_modulus"}, // both E and contact_time
        {{"contact.model=\"hertz\"", "contact.contact_time=0", "contact.youngs_modulus=2e11",
          "contact.poisson_ratio=0.5"},
         "contact.poisson_ratio"},
        {{"contact.model=\"hertz\"", "contact.contact_time=0", "contact.youngs_modulus=2e11",
          "contact.poisson_ratio=-1.0"},
         "contact.poisson_ratio"},
        {{"contact.model=\"hertz\"", "contact.contact_time=0", "contact.youngs_modulus=2e11"},
         "contact.poisson_ratio"},
        {{"contact.youngs_modulus=2e11"}, "contact.youngs_modulus"}, // linear law
        {{"contact.reference_speed=1.0"}, "contact.reference_speed"},
        {{"contact.model=\"cubic\""}, "contact.model"},
        {{"contact.model=\"hertz\"", "contact.wall_youngs_modulus=1e11"}, "contact.wall_poisson_ratio"},
        {{"contact.model=\"hertz\"", "contact.friction=0.3"}, "contact.poisson_ratio"},
        {{"particles.inertia_factor=0"}, "particles.inertia_factor"},
        {{"particles.inertia_factor=1.5"}, "particles.inertia_factor"},
        {{"ed.tangential_restitution=1.5"}, "ed.tangential_restitution"},
        {{"ed.tangential_restitution=-1.01"}, "ed.tangential_restitution"},
        {{"ed.wall_tangential_restitution=2"}, "ed.wall_tangential_restitution"},
        // ED with friction needs a tangential restitution above -1 (both keys named).
        {{"engine=\"ed\"", "contact.friction=0.5"}, "ed.tangential_restitution"},
        {{"engine=\"ed\"", "contact.wall_friction=0.5", "ed.tangential_restitution=0.5",
          "ed.wall_tangential_restitution=-1"},
         "ed.wall_tangential_restitution"},
    };
    for (const auto& c : cases) {
        std::string joined;
        for (const auto& x : c.sets) joined += x + " ";
        const std::string msg = error_of(c.sets);
        EXPECT_EQ(msg.rfind(c.key, 0), 0u) << joined << " -> " << msg;
    }
    // The ED rule names both keys in its message; an MD run ignores the ed keys.
    try {
        (void)parse_scenario(kBed, ".", {"engine=\"ed\"", "contact.friction=0.5"});
        ADD_FAILURE();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("contact.friction"), std::string::npos);
    }
    EXPECT_EQ(error_of({"engine=\"md\"", "contact.friction=0.5"}), "");
}

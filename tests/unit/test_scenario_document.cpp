// ScenarioDocument (io/scenario_document.hpp): a scenario as keys and values, from TOML,
// a file or JSON, set key by key, back to TOML; interpreted by the same parser as the CLI.
// And the profile table read back from profile.csv (io/profile_table.hpp).
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/profile_table.hpp"
#include "vibrobed/io/scenario_document.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/writers.hpp"

#include <filesystem>
#include <gtest/gtest.h>

using namespace vibrobed;
namespace fs = std::filesystem;

namespace {
std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}
} // namespace

TEST(ScenarioDocument, TomlRoundTripGivesTheSameScenarioForEveryExample) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(fs::path(VIBROBED_SOURCE_DIR) / "examples")) {
        if (e.path().extension() != ".toml") continue;
        const auto doc = ScenarioDocument::from_file(e.path().string());
        const auto direct = resolved_json(load_scenario_file(e.path().string()));
        EXPECT_EQ(resolved_json(doc.config()), direct) << e.path();
        const auto again = ScenarioDocument::from_toml(doc.to_toml(), doc.base_dir());
        EXPECT_EQ(resolved_json(again.config()), direct) << e.path();
        EXPECT_EQ(again.to_toml(), doc.to_toml());
        // The resolved scenario is itself a document of the same run.
        EXPECT_EQ(resolved_json(ScenarioDocument::from_json(direct).config()), direct) << e.path();
        ++n;
    }
    EXPECT_GE(n, 5);
}

TEST(ScenarioDocument, SetGetUnsetFollowDottedKeys) {
    auto doc = ScenarioDocument::from_file(std::string(VIBROBED_SOURCE_DIR) +
                                           "/examples/fig5_n50_f40_alpha10.toml");
    doc.set("drive.acceleration", 20);
    EXPECT_EQ(doc.get("drive.acceleration"), 20);
    const auto c = doc.config();
    EXPECT_NEAR(c.scenario.drive.dimensionless_accel(c.scenario.gravity), 20.0, 1e-12);
    // The same as the CLI's --set.
    EXPECT_EQ(resolved_json(c), resolved_json(load_scenario_file(
                                    std::string(VIBROBED_SOURCE_DIR) + "/examples/fig5_n50_f40_alpha10.toml",
                                    {"drive.acceleration=20"})));
    doc.set("output.snapshot_interval", 5); // a new table
    EXPECT_NE(doc.to_toml().find("[output]\nsnapshot_interval = 5\n"), std::string::npos);
    EXPECT_TRUE(doc.unset("output.snapshot_interval"));
    EXPECT_EQ(doc.to_toml().find("[output]"), std::string::npos) << "emptied tables go too";
    EXPECT_FALSE(doc.unset("output.snapshot_interval"));
    doc.set("md.timestep", nullptr); // null removes
    EXPECT_TRUE(doc.get("md.timestep").is_null());
    // A key below a value, and an empty key, are errors naming the key.
    EXPECT_EQ(message_of([&] { doc.set("seed.x", 1); }), "seed.x = 1: seed is a value, not a table");
    EXPECT_EQ(message_of([&] { doc.set("drive..x", 1); }), "drive..x: empty key in the path");
    // Interpretation errors are the CLI's.
    doc.set("contact.restitution", 1.5);
    EXPECT_EQ(message_of([&] { (void)doc.config(); }),
              message_of([&] {
                  (void)load_scenario_file(std::string(VIBROBED_SOURCE_DIR) +
                                               "/examples/fig5_n50_f40_alpha10.toml",
                                           {"contact.restitution=1.5"});
              }));
    EXPECT_EQ(message_of([] { (void)ScenarioDocument::from_toml("[particles\ncount = 3\n"); })
                  .rfind("scenario line 1 column", 0),
              0u);
    EXPECT_EQ(message_of([] { (void)ScenarioDocument::from_file("/nonexistent/x.toml"); }),
              "scenario file \"/nonexistent/x.toml\": cannot be read");
    EXPECT_THROW((void)ScenarioDocument::from_json(nlohmann::json::array()), InputError);
}

TEST(ScenarioDocument, TomlValuesKeepTheirTypesAndDigits) {
    ScenarioDocument doc;
    doc.set("a", 40.0);
    doc.set("b", 7e-5);
    doc.set("c", 3);
    doc.set("d", "it's \"quoted\"");
    doc.set("e", true);
    doc.set("t.list", nlohmann::json::array({1.5, 2.0}));
    doc.set("t.x", 0.1 + 0.2);
    const auto back = ScenarioDocument::from_toml(doc.to_toml());
    EXPECT_EQ(back.to_json(), doc.to_json()) << doc.to_toml();
    EXPECT_TRUE(back.get("a").is_number_float());
    EXPECT_TRUE(back.get("c").is_number_integer());
    EXPECT_EQ(back.get("t.x").get<double>(), 0.1 + 0.2);
    EXPECT_EQ(toml_float(40.0), "40.0");
    EXPECT_EQ(toml_float(7e-5), "7e-05");
    EXPECT_EQ(toml_float(0.30000000000000004), "0.30000000000000004");
}

TEST(ProfileTable, ReadsBackWhatProfileCsvWrites) {
    Measurement m;
    m.profile = DensityProfile(4, 0.004, true);
    Snapshot<2> s;
    for (double h : {0.0005, 0.0015, 0.0016, 0.0035}) {
        s.position.push_back(Vec<2>{{0.0, h}});
        s.velocity.push_back(Vec<2>{{10.0 * h, -h}});
        s.mass.push_back(2.0);
    }
    m.profile.add(s);
    m.com_height_phase0.mean = 0.0018;
    const std::string csv = profile_csv(m, nlohmann::json{{"engine", "md"}, {"seed", 1}});
    const ProfileTable exact = profile_table(m);
    const ProfileTable read = parse_profile_csv(csv);
    ASSERT_EQ(read.size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_NEAR(read.h[k], exact.h[k], 1e-9 * exact.h[k]);
        EXPECT_NEAR(read.rho[k], exact.rho[k], 1e-8 * (exact.rho[k] + 1));
        EXPECT_NEAR(read.rho_over_rho0[k], exact.rho_over_rho0[k], 1e-8);
    }
    // rho integrates to 1 (sum rho dh), as docs/FORMATS.md states.
    double sum = 0.0;
    for (double r : exact.rho) sum += r * 0.001;
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_THROW((void)parse_profile_csv("# c\nx,y\n1,2\n"), InputError);
    EXPECT_THROW((void)parse_profile_csv("h,rho,h_over_hcm,rho_over_rho0\n1,2,3\n"), InputError);
    EXPECT_THROW((void)parse_profile_csv("h,rho,h_over_hcm,rho_over_rho0\n1,2,3,x\n"), InputError);
    // Temperatures: only bin 1 holds two beads; the other bins' cells are empty and read back
    // unknown.
    for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_EQ(read.T_z[k].has_value(), k == 1) << k;
        EXPECT_EQ(read.T_h[k].has_value(), k == 1) << k;
    }
    // (v_z = -h: 2 ((0.0015 - u)^2 + (0.0016 - u)^2) / 1 with u their mean)
    EXPECT_NEAR(*read.T_z[1], 2.0 * 2.0 * 0.00005 * 0.00005, 1e-15);
    EXPECT_NEAR(*read.T[1], 0.5 * (*read.T_h[1] + *read.T_z[1]), 1e-15);
    // Profiles written before the temperatures (four columns) are read with them unknown.
    const ProfileTable old = parse_profile_csv("# c\nh,rho,h_over_hcm,rho_over_rho0\n1,2,3,4\n");
    ASSERT_EQ(old.size(), 1u);
    EXPECT_FALSE(old.T[0].has_value());
    const ProfileTable seven =
        parse_profile_csv("h,rho,h_over_hcm,rho_over_rho0,T,T_h,T_z\n1,2,3,4,5,,7\n");
    EXPECT_DOUBLE_EQ(*seven.T[0], 5.0);
    EXPECT_FALSE(seven.T_h[0].has_value());
    EXPECT_DOUBLE_EQ(*seven.T_z[0], 7.0);
    EXPECT_THROW((void)parse_profile_csv("h,rho,h_over_hcm,rho_over_rho0,T,T_h,T_z\n1,2,3,4,5,6\n"),
                 InputError);
    EXPECT_THROW((void)parse_profile_csv("h,rho,h_over_hcm,rho_over_rho0,T,T_h,T_z\n1,2,3,4,x,,7\n"),
                 InputError);
    EXPECT_THROW((void)parse_profile_csv("h,rho,h_over_hcm,rho_over_rho0,T,T_h,T_z\n1,2,,4,,,\n"),
                 InputError);
}

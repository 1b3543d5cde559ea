// summary.json as a typed value (io/summary.hpp): the schema's names, unknown errors as
// null, and a lossless round trip JSON -> Summary -> JSON.
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/summary.hpp"

#include <gtest/gtest.h>
#include <set>

using namespace vibrobed;

namespace {

Summary full_md_summary() {
    Summary s;
    auto& o = s.observables;
    o.h_cm_phase0 = 0.0183;
    o.h_cm_phase0_error = 1.6e-4;
    o.h_cm_mean = 0.0179;
    o.h_cm_mean_error = 1.1e-4;
    o.h_cm0 = 0.0018;
    o.delta_h = o.h_cm_phase0 - o.h_cm0;
    o.delta_h_error = o.h_cm_phase0_error;
    o.delta_h_mean = o.h_cm_mean - o.h_cm0;
    o.n_b = 12.5;
    o.X = 0.32;
    o.A0_omega = 0.39;
    o.alpha = 10.0;
    o.t_ev = 5.3e-3;
    o.sigma = 75.8;
    o.sigma_paper_estimate = 118.0;
    o.max_overlap = 5.8e-5;
    o.max_overlap_over_d = 0.058;
    o.kinetic_energy = 1e-6;
    o.potential_energy = 3e-6;
    o.elastic_energy = 1e-9;
    o.mean_square_speed = 0.01;
    o.collisions = {10, 20, 30};
    o.measured_time = 50.0;
    o.samples = 16001;
    s.engine = EngineKind::md;
    s.version = "0.1.0";
    s.scenario = {{"engine", "md"}, {"seed", 1}};
    auto& d = s.derived;
    d.bead_mass = 4.1e-6;
    d.restitution = 0.92;
    d.wall_restitution = 0.96;
    d.contact_time = 7e-5;
    d.spring = SpringParameters{2e9, 4e3, 1.2e3, 2e9, 583.0, 2.1e-5, 7e-5};
    d.period = 0.025;
    d.angular_frequency = 251.3;
    d.amplitude = 1.55e-3;
    d.frequency = 40.0;
    d.alpha = 10.0;
    d.A0_omega = 0.39;
    d.n_b = 12.5;
    d.h_cm0 = 1.8e-3;
    d.X = 0.32;
    d.sample_interval = 1.5625e-3;
    d.md = MdStepping{1e-6, 0.0143, 25008, 5e-4};
    s.diagnostics.engine = EngineKind::md;
    s.diagnostics.counters = {{"steps", 1e6}, {"neighbour_list_builds", 1234.0}, {"neighbour_pairs", 99.0}};
    s.diagnostics.collisions_total_run = {11, 22, 33};
    s.diagnostics.transient_max_overlap = 6e-5;
    s.diagnostics.profile_outside_fraction = 0.0;
    s.warnings = {"a warning"};
    s.wall_seconds = 10.7;
    return s;
}

std::set<std::string> keys(const nlohmann::json& j) {
    std::set<std::string> k;
    for (const auto& [name, v] : j.items()) k.insert(name);
    return k;
}

} // namespace

TEST(Summary, TopLevelNamesAreTheSchemaOfFormatsMd) {
    const nlohmann::json j = summary_to_json(full_md_summary());
    // docs/FORMATS.md, summary.json table (events_per_wall_second is ED only).
    const std::set<std::string> schema = {
        "h_cm_phase0", "h_cm_phase0_error", "h_cm_mean", "h_cm_mean_error", "h_cm0", "delta_h",
        "delta_h_error", "delta_h_mean", "n_b", "X", "A0_omega", "alpha", "t_ev", "sigma",
        "sigma_paper_estimate", "max_overlap", "max_overlap_over_d", "kinetic_energy",
        "potential_energy", "elastic_energy", "mean_square_speed", "rotational_energy",
        "translational_temperature", "rotational_temperature", "temperature_ratio", "mean_spin",
        "spin_rms", "collisions", "measured_time",
        "samples", "engine", "version", "scenario", "derived", "diagnostics", "warnings",
        "wall_seconds"};
    EXPECT_EQ(keys(j), schema);
    EXPECT_EQ(keys(j["collisions"]), (std::set<std::string>{"pair", "wall", "plate", "total"}));
    EXPECT_EQ(j["collisions"]["total"], 60);
    EXPECT_EQ(keys(j["derived"]).size(), 4u + 7u + 10u + 4u);
    EXPECT_TRUE(j["derived"]["steps_per_cycle"].is_number_integer());
    EXPECT_EQ(keys(j["diagnostics"]),
              (std::set<std::string>{"steps", "neighbour_list_builds", "neighbour_pairs",
                                     "collisions_total_run", "transient_max_overlap",
                                     "profile_outside_fraction"}));
}

TEST(Summary, RoundTripIsLossless) {
    Summary s = full_md_summary();
    const nlohmann::json j = summary_to_json(s);
    const Summary back = summary_from_json(j);
    EXPECT_EQ(summary_to_json(back).dump(), j.dump());
    EXPECT_EQ(back.observables.delta_h_error, s.observables.delta_h_error);
    EXPECT_EQ(back.derived.md->steps_per_cycle, 25008);
    EXPECT_EQ(back.diagnostics.engine, EngineKind::md);
    EXPECT_EQ(back.diagnostics.counters.size(), 3u);
    // ED: no springs without t_c, no MD stepping, events per second present.
    s.engine = EngineKind::ed;
    s.derived.spring.reset();
    s.derived.md.reset();
    s.derived.contact_time = 0.0;
    s.events_per_wall_second = 1.5e6;
    s.observables.sigma.reset();
    const nlohmann::json je = summary_to_json(s);
    EXPECT_FALSE(je["derived"].contains("stiffness"));
    EXPECT_FALSE(je["derived"].contains("timestep"));
    EXPECT_TRUE(je["sigma"].is_null());
    EXPECT_EQ(je["events_per_wall_second"], 1.5e6);
    const Summary be = summary_from_json(je);
    EXPECT_EQ(be.engine, EngineKind::ed);
    EXPECT_FALSE(be.derived.spring.has_value());
    EXPECT_FALSE(be.observables.sigma.has_value());
    EXPECT_EQ(summary_to_json(be).dump(), je.dump());
}

TEST(Summary, UnknownErrorsAreNullNeverZero) {
    Summary s = full_md_summary();
    s.observables.h_cm_phase0_error.reset();
    s.observables.h_cm_mean_error.reset();
    s.observables.delta_h_error.reset();
    const nlohmann::json j = summary_to_json(s);
    EXPECT_TRUE(j["delta_h_error"].is_null());
    EXPECT_TRUE(j["h_cm_phase0_error"].is_null());
    EXPECT_TRUE(j["h_cm_mean_error"].is_null());
    EXPECT_FALSE(summary_from_json(j).observables.delta_h_error.has_value());
    // A summary of an earlier version, without the optional field at all, reads as unknown.
    nlohmann::json old = j;
    old.erase("t_ev");
    EXPECT_FALSE(summary_from_json(old).observables.t_ev.has_value());
}

TEST(Summary, MalformedSummaryNamesTheField) {
    nlohmann::json j = summary_to_json(full_md_summary());
    j.erase("delta_h");
    try {
        (void)summary_from_json(j);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("summary.delta_h"), std::string::npos) << e.what();
    }
    j = summary_to_json(full_md_summary());
    j["derived"]["timestep"] = "fast";
    EXPECT_THROW((void)summary_from_json(j), InputError);
    j = summary_to_json(full_md_summary());
    j["engine"] = "dynamo";
    EXPECT_THROW((void)summary_from_json(j), InputError);
}

TEST(Summary, DerivedRowsCarrySymbolsAndUnits) {
    const auto rows = derived_rows(full_md_summary().derived);
    EXPECT_EQ(rows.size(), 25u);
    std::set<std::string> names;
    for (const auto& r : rows) {
        names.insert(r.name);
        EXPECT_GT(std::string(r.symbol).size(), 0u) << r.name;
        EXPECT_GT(std::string(r.unit).size(), 0u) << r.name;
        EXPECT_TRUE(r.value.has_value()) << r.name;
    }
    // Every row is a field of the "derived" JSON, and every field has a row.
    EXPECT_EQ(names, keys(summary_to_json(full_md_summary())["derived"]));
    // 4 significant digits, integers as integers.
    EXPECT_EQ(format_quantity(1.79898e-3), "0.001799");
    EXPECT_EQ(format_quantity(2.0158e9), "2.016e+09");
    EXPECT_EQ(format_quantity(25008.0, true), "25008");
    EXPECT_EQ(format_quantity(0.92), "0.92");
}

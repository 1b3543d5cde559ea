// Every numeric scenario key given the values that break naive code: NaN, +-inf, +-0,
// +-1e308, +-1e-308 and INT64_MAX, on a base bed that runs in a fraction of a second, with
// both engines. The promise (docs/reliability.md): an InputError naming the key (exit 2),
// or a run with finite results. Never another exception (exit 1), a signal, or a NaN or
// infinity in summary.json or profile.csv.
#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/runner/preflight.hpp"
#include "vibrobed/runner/run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <gtest/gtest.h>
#include <string>
#include <vector>

namespace {

using namespace vibrobed;

// 6 beads, 4 cycles: well under a second with either engine.
constexpr const char* kBase = R"(
seed = 2
[particles]
count = 6
diameter = 1.0e-3
initial = "lattice"
[box]
width = 4.5e-3
[drive]
frequency = 40.0
acceleration = 3.0
[contact]
restitution = 0.9
contact_time = 1.0e-4
[run]
transient_cycles = 1
measure_cycles = 3
samples_per_cycle = 8
[output]
profile_bins = 20
)";

const std::vector<std::string> kKeys = {
    "seed", "dimension",
    "particles.count", "particles.diameter", "particles.polydispersity", "particles.density",
    "particles.random_height_factor", "particles.initial_speed", "particles.inertia_factor",
    "box.width", "box.depth", "box.radius", "box.height",
    "gravity.g",
    "drive.amplitude", "drive.frequency", "drive.acceleration",
    "contact.restitution", "contact.wall_restitution", "contact.contact_time",
    "contact.stiffness_per_mass", "contact.damping", "contact.youngs_modulus",
    "contact.poisson_ratio", "contact.wall_youngs_modulus", "contact.wall_poisson_ratio",
    "contact.reference_speed", "contact.friction", "contact.wall_friction",
    "contact.tangential_stiffness_ratio", "contact.tangential_damping",
    "md.timestep", "md.skin",
    "ed.tc_min_interval", "ed.max_events_per_bead_per_cycle", "ed.resting_speed",
    "ed.grid_height", "ed.tc_warning_fraction", "ed.tangential_restitution",
    "ed.wall_tangential_restitution",
    "run.transient_cycles", "run.measure_cycles", "run.samples_per_cycle", "run.cycle_period",
    "output.profile_bins", "output.snapshot_interval",
};

// TOML spellings.
const std::vector<std::string> kValues = {"nan",    "inf",     "-inf",   "0.0",
                                          "-0.0",   "1e308",   "-1e308", "1e-308",
                                          "-1e-308", "9223372036854775807"};

/// Every number in j is finite (nlohmann keeps a NaN as a double; dump() would write null).
bool all_finite(const nlohmann::json& j, std::string& where, const std::string& path = "") {
    if (j.is_number_float() && !std::isfinite(j.get<double>())) {
        where = path;
        return false;
    }
    if (j.is_object())
        for (const auto& [k, v] : j.items())
            if (!all_finite(v, where, path + "." + k)) return false;
    if (j.is_array())
        for (std::size_t i = 0; i < j.size(); ++i)
            if (!all_finite(j[i], where, path + "[" + std::to_string(i) + "]")) return false;
    return true;
}

class ExtremeValues : public ::testing::TestWithParam<std::string> {};

TEST_P(ExtremeValues, InputErrorNamingTheKeyOrFiniteResults) {
    const std::string& key = GetParam();
    for (const std::string engine : {"md", "ed"})
        for (const auto& value : kValues) {
            SCOPED_TRACE(engine + ": " + key + " = " + value);
            // The base gives the drive as frequency and acceleration; amplitude replaces the
            // acceleration (all three are refused).
            std::string base = kBase;
            if (key == "drive.amplitude") base.replace(base.find("acceleration = 3.0"), 18, "");
            try {
                const RunConfig c =
                    parse_scenario(base, ".", {"engine=\"" + engine + "\"", key + "=" + value});
                (void)preflight(c);
                const RunResult r = run_scenario(c);
                const auto summary = summary_json(c, r);
                std::string where;
                EXPECT_TRUE(all_finite(summary, where)) << "non-finite summary.json" << where;
                const std::string profile = profile_csv(r.measurement, resolved_json(c));
                EXPECT_EQ(profile.find("nan"), std::string::npos);
                EXPECT_EQ(profile.find("inf"), std::string::npos);
            } catch (const InputError& e) {
                const std::string msg = e.what();
                // The key the error names is one the scenario gave (the amplitude the
                // acceleration, frequency and g give is not named for them).
                const bool named = (e.key() && *e.key() == key) || msg.find(key) != std::string::npos;
                EXPECT_TRUE(named) << "the error does not name " << key << ": " << msg;
                if (key != "drive.amplitude")
                    EXPECT_FALSE(e.key() && *e.key() == "drive.amplitude")
                        << "the error names drive.amplitude, which the scenario did not give: " << msg;
            } catch (const SimulationError& e) {
                // The one breakdown allowed: ED finding beads that rest on each other (a
                // regime hard spheres cannot represent, docs/ed.md), stopped with the advice
                // to use MD.
                const std::string msg = e.what();
                if (!(engine == "ed" && msg.find("use the MD engine") != std::string::npos))
                    ADD_FAILURE() << "a run started and broke down (exit 3): " << msg;
            } catch (const std::exception& e) {
                ADD_FAILURE() << "not an input error (exit 1): " << e.what();
            }
        }
}

INSTANTIATE_TEST_SUITE_P(EveryNumericKey, ExtremeValues, ::testing::ValuesIn(kKeys),
                         [](const auto& info) {
                             std::string n = info.param;
                             for (char& ch : n)
                                 if (ch == '.') ch = '_';
                             return n;
                         });

} // namespace

namespace {

// Regression: the ED lattice lost its play when the initial state moved into preflight,
// and a bed in a box commensurate with the lattice (L = 4 d0, rows of 3 beads) stopped at
// t = 1e-18 s as "resting" (all its beads touching). ED gets gaps of order ed_lattice_play d0;
// MD keeps the touching lattice.
TEST(EdLattice, CommensurateBoxRunsFromTheLatticeWithItsPlay) {
    std::string base = kBase;
    base.replace(base.find("width = 4.5e-3"), 14, "width = 4.0e-3");
    auto gaps = [](const ParticleState<2>& s) {
        double g = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < s.size(); ++i) {
            g = std::min(g, s.position[i][1] - 0.5 * s.diameter[i]); // the plate at z = 0
            for (std::size_t j = i + 1; j < s.size(); ++j) {
                const double dx = s.position[i][0] - s.position[j][0];
                const double dz = s.position[i][1] - s.position[j][1];
                g = std::min(g, std::sqrt(dx * dx + dz * dz) -
                                    0.5 * (s.diameter[i] + s.diameter[j]));
            }
        }
        return g / 1e-3; // in d0
    };
    const RunConfig ed = parse_scenario(base, ".", {"engine=\"ed\""});
    const RunConfig md = parse_scenario(base, ".", {"engine=\"md\""});
    // (the bottom row stands p d0 / 2 above the plate)
    EXPECT_GT(gaps(initial_state<2>(ed)), 0.4 * ed_lattice_play);
    EXPECT_LT(std::abs(gaps(initial_state<2>(md))), 1e-12);
    (void)preflight(ed);
    const RunResult r = run_scenario(ed);
    EXPECT_TRUE(std::isfinite(r.observables.delta_h));
}

} // namespace

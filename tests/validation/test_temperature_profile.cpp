// The granular temperature profile T_a(h) (profile.csv) against exact statistical mechanics
// and against the other engine.
//
// (1) An elastic hard-disk atmosphere in equilibrium: N = 200 disks (d = 1 mm) on an elastic
// resting plate, periodic sides 1 m wide, gravity, no drive. Equilibrium is canonical to
// O(1/N): the velocities are Maxwellian at every height with one temperature T, so T_h(h) =
// T_z(h) = T (isothermal, equipartition), and the density is barometric,
// rho ~ exp(-m g h / T), with the same T. Corrections, all below the tolerances: the total
// horizontal momentum is conserved, so the horizontal fluctuations about the bin's mean hold
// (N - 1)/N of T (T_z/T_h = 1.005); a finite microcanonical system cools with height by
// m g h / E = (h/H)/(2N) (E = 2 N T in 2D: 1% at 4 scale heights H = T/(m g)); the excluded
// volume flattens the density at the floor (area fraction 0.03 there; above H, where the
// slope is fitted, below 0.012: Z - 1 = 2 phi g(sigma), under 2.5%).
// Measured (seed 1): T_z/T_h 1.009-1.011 in the four slabs of one H below 4H, the slabs'
// T within 0.8% of their mean, the fitted slope 0.977 m g / T (the excluded volume's 2%).
//
// (2) The paper's bed of Fig. 2(b) at alpha = 10 (as in test_md_ed_agreement): MD and ED
// give the same temperature profile where the bed is, at phase zero, T_h and T_z in slabs of
// 2 mm holding at least 5% of the beads (measured: within 6%; tolerance 12%, a margin on
// estimates without error bars from 1000 phase-zero samples, whose density profiles differ
// by up to 30% slab by slab), and near the plate T_z about twice T_h in both.
#include "vibrobed/io/profile_table.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/runner/run.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>
#include <vector>

using namespace vibrobed;

namespace {

/// Count-weighted slab averages of a profile: the fraction of observations and T_h, T_z [J]
/// in [lo, hi) [m].
struct Slab {
    double fraction = 0.0, T_h = 0.0, T_z = 0.0;
};
Slab slab(const ProfileTable& t, double lo, double hi) {
    Slab s;
    double w = 0.0;
    const double dh = t.h[1] - t.h[0];
    for (std::size_t k = 0; k < t.size(); ++k) {
        if (t.h[k] < lo || t.h[k] >= hi || !t.T_h[k] || !t.T_z[k]) continue;
        w += t.rho[k];
        s.T_h += t.rho[k] * *t.T_h[k];
        s.T_z += t.rho[k] * *t.T_z[k];
    }
    s.fraction = w * dh;
    if (w > 0.0) {
        s.T_h /= w;
        s.T_z /= w;
    }
    return s;
}

} // namespace

TEST(TemperatureProfile, ElasticAtmosphereIsIsothermalEquipartitionedAndBarometric) {
    const std::string toml = R"(
engine = "ed"
seed = 1
[particles]
count = 200
diameter = 1.0e-3
initial = "random"
initial_velocity = "random"
initial_speed = 0.4
[box]
width = 1.0
sides = "periodic"
[gravity]
g = 9.81
[contact]
restitution = 1.0
wall_restitution = 1.0
contact_time = 1.0e-6
[ed]
tc_model = false
[run]
cycle_period = 0.01
transient_cycles = 200
measure_cycles = 30000
samples_per_cycle = 4
[output]
profile_phases = "all"
profile_bins = 100
)";
    const RunResult r = run_scenario(parse_scenario(toml));
    const ProfileTable t = profile_table(r.measurement);
    const double m = r.derived.bead_mass, g = 9.81;
    const double T = r.observables.translational_temperature;
    const double H = T / (m * g); // scale height [m], about 4.7 mm
    std::printf("T = %.4e J, H = %.3f mm\n", T, H * 1e3);
    ASSERT_GT(H, 3e-3);
    // Isothermal and equipartitioned, slab by slab (slabs of one H from the floor's r = d/2).
    std::vector<Slab> slabs;
    for (int k = 0; k < 4; ++k) slabs.push_back(slab(t, 0.5e-3 + k * H, 0.5e-3 + (k + 1) * H));
    double mean = 0.0, w = 0.0;
    for (const auto& s : slabs) {
        mean += s.fraction * 0.5 * (s.T_h + s.T_z);
        w += s.fraction;
    }
    mean /= w;
    EXPECT_GT(w, 0.95); // the four slabs hold nearly every observation
    for (std::size_t k = 0; k < slabs.size(); ++k) {
        const auto& s = slabs[k];
        std::printf("slab %zu: %.4f of the beads, T_h %.4e, T_z %.4e J, T_z/T_h %.4f\n", k,
                    s.fraction, s.T_h, s.T_z, s.T_z / s.T_h);
        EXPECT_NEAR(s.T_z / s.T_h, 1.0, 0.02) << k;
        EXPECT_NEAR(0.5 * (s.T_h + s.T_z) / mean, 1.0, 0.03) << k;
    }
    EXPECT_NEAR(mean / T, 1.0, 0.02); // the profile's T is the summary's T_tr
    // Barometric with that T: least-squares slope of ln rho over [H, 4H] is -m g / T.
    double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
        const double z = t.h[k] - 0.5e-3;
        if (z < H || z >= 4.0 * H || !(t.rho[k] > 0.0)) continue;
        const double y = std::log(t.rho[k]);
        sx += z;
        sy += y;
        sxx += z * z;
        sxy += z * y;
        n += 1.0;
    }
    ASSERT_GE(n, 10.0);
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    std::printf("barometric: slope x T/(m g) = %.4f\n", -slope * H);
    EXPECT_NEAR(-slope * H, 1.0, 0.04);
}

TEST(TemperatureProfile, MdAndEdAgreeOnThePaperBed) {
    auto run = [](const std::string& engine) {
        std::vector<std::string> sets = {"engine=\"" + engine + "\"", "run.transient_cycles=200",
                                         "run.measure_cycles=1000", "run.samples_per_cycle=4"};
        if (engine == "ed") sets.push_back("contact.contact_time=2.2e-6");
        return profile_table(
            run_scenario(load_scenario_file(std::string(VIBROBED_SOURCE_DIR) +
                                                "/examples/fig2b_n50_f100_alpha10.toml",
                                            sets))
                .measurement);
    };
    const ProfileTable md = run("md"), ed = run("ed");
    int compared = 0;
    for (int k = 0; k < 15; ++k) {
        const double lo = 2e-3 * k, hi = lo + 2e-3;
        const Slab a = slab(md, lo, hi), b = slab(ed, lo, hi);
        if (a.fraction < 0.05 || b.fraction < 0.05) continue;
        std::printf("h in [%2.0f, %2.0f) mm: beads %.3f / %.3f, T_h %.3e / %.3e, T_z %.3e / %.3e J "
                    "(MD / ED)\n",
                    lo * 1e3, hi * 1e3, a.fraction, b.fraction, a.T_h, b.T_h, a.T_z, b.T_z);
        EXPECT_NEAR(a.T_h / b.T_h, 1.0, 0.12) << lo;
        EXPECT_NEAR(a.T_z / b.T_z, 1.0, 0.12) << lo;
        ++compared;
    }
    EXPECT_GE(compared, 4);
    // Near the vibrating plate the vertical temperature exceeds the horizontal one (energy
    // enters vertically), in both engines.
    EXPECT_GT(slab(md, 0.0, 2e-3).T_z, 1.5 * slab(md, 0.0, 2e-3).T_h);
    EXPECT_GT(slab(ed, 0.0, 2e-3).T_z, 1.5 * slab(ed, 0.0, 2e-3).T_h);
}

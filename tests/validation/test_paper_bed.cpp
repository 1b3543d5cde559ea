// The paper's Fig. 1/Fig. 5 bed (N = 50, L = 13 d0, f = 40 Hz, alpha = 10, eps = 0.92,
// t_c = 7e-5 s) run through the public API, as the README's main job does.
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/runner/run.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace vibrobed;

TEST(PaperBed, DeltaHAgreesWithEq15AndSigmaWithFig1) {
    const auto c = load_scenario_file(std::string(VIBROBED_SOURCE_DIR) +
                                          "/examples/fig5_n50_f40_alpha10.toml",
                                      {"run.transient_cycles=100", "run.measure_cycles=600"});
    const auto r = run_scenario(c);
    const auto& o = r.observables;
    // Eq. 15: delta_h ~ C (A0 omega)^{3/2} / X, C = 0.02 s^{3/2} m^{-1/2};
    // A0 omega = 0.3903 m/s, X = (50/12.5)(1 - 0.92) = 0.32 -> 1.52e-2 m. Fig. 4(b)'s
    // best fit has X^{-0.90} (1.36e-2 m) and its points scatter by about 20% about the
    // lines, so the paper implies 1.1e-2 m to 1.9e-2 m here.
    const double eq15 = 0.02 * std::pow(0.390327, 1.5) / 0.32;
    EXPECT_NEAR(eq15, 1.52e-2, 0.01e-2);
    const double dh = o.delta_h;
    EXPECT_GT(dh, 0.75 * eq15);
    EXPECT_LT(dh, 1.25 * eq15);
    EXPECT_LT(o.delta_h_error.value(), 0.05 * dh);
    // Fig. 1: the paper's estimate sigma = l/(v_bar t_c) is 120 at alpha = 10.
    EXPECT_NEAR(o.sigma_paper_estimate.value(), 120.0, 30.0);
    // sigma > 2 (the paper's condition), and the measured value exceeds it by far.
    EXPECT_GT(o.sigma.value(), 20.0);
    // Steady-state penetration stays a few percent of d0 (x_max ~ v/omega0, Eq. 11).
    EXPECT_LT(o.max_overlap_over_d.value(), 0.1);
    // The time-averaged height exceeds h_cm0 as well and is close to the phase-zero one.
    EXPECT_NEAR(o.h_cm_mean, o.h_cm_phase0, 0.1 * dh);
}

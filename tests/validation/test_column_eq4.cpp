// The 1D column against the paper's Eq. 4 (its refs. 23-24): in the fluidised regime
// h_cm - h_cm0 ~ 4/(3g) (A0 omega)^2 / X with X = N(1 - eps), exponent -1 of X for X < 0.1.
// Column: examples/column_eq4.toml (N = 10, eps = eps_w = 0.995, X = 0.05, f = 50 Hz,
// t_c = 5e-5 s). Both engines: phase-zero h_cm - h_cm0 within 30% of Eq. 4 at two
// accelerations (A0 omega = 0.05 and 0.2 m/s, alpha = 1.6 and 6.4), and the exponent of
// A0 omega, fitted over A0 omega = 0.05 ... 0.2 m/s (MD) or 0.05 ... 0.4 m/s (ED), within
// 2 +- 0.4. Between the two the ratio dips (0.75-0.86 at alpha = 3.2, A0 omega = 0.1; it is
// printed, and docs/physics.md reports it). The column's h_cm is correlated over 100-200
// cycles, so the runs are long: 8000 measured cycles (MD), 20000 (ED, cheap: ten beads).
#include "vibrobed/analysis/fit.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/observe/resting_height.hpp"
#include "vibrobed/runner/run.hpp"

#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <numbers>

using namespace vibrobed;

namespace {

constexpr double kFrequency = 50.0; // f [Hz] of the example

Observables run_column(const std::string& engine, double plate_speed) {
    const double amplitude = plate_speed / (2.0 * std::numbers::pi * kFrequency);
    std::vector<std::string> sets = {"engine=\"" + engine + "\"",
                                     fmt::format("drive.amplitude={}", amplitude)};
    if (engine == "ed") sets.push_back("run.measure_cycles=20000");
    const auto c =
        load_scenario_file(std::string(VIBROBED_SOURCE_DIR) + "/examples/column_eq4.toml", sets);
    return run_scenario(c).observables;
}

class ColumnEq4 : public ::testing::TestWithParam<const char*> {};

TEST_P(ColumnEq4, RiseFollowsEq4AndScalesWithTheSquareOfThePlateSpeed) {
    const std::string engine = GetParam();
    const std::vector<double> speeds = engine == "ed" ? std::vector<double>{0.05, 0.1, 0.2, 0.4}
                                                      : std::vector<double>{0.05, 0.1, 0.2};
    std::vector<double> speed, rise, error;
    for (double v : speeds) {
        const Observables o = run_column(engine, v);
        const double eq4 = column_rise(o.A0_omega, o.X, 9.81);
        std::printf("%s A0 omega = %.3f m/s (alpha %.2f): h_cm - h_cm0 = %.4e +- %.1e m, "
                    "Eq. 4 %.4e m, ratio %.3f, max overlap %.3g d0\n",
                    engine.c_str(), o.A0_omega, o.alpha, o.delta_h, o.delta_h_error.value(), eq4,
                    o.delta_h / eq4, o.max_overlap_over_d);
        EXPECT_NEAR(o.X, 0.05, 1e-12);
        EXPECT_DOUBLE_EQ(o.h_cm0, 5e-3); // N d0 / 2
        if (v == 0.05 || v == 0.2) EXPECT_NEAR(o.delta_h / eq4, 1.0, 0.3) << v;
        speed.push_back(o.A0_omega);
        rise.push_back(o.delta_h);
        error.push_back(o.delta_h_error.value());
    }
    const PowerLawFit f = fit_power_law(speed, rise, error);
    std::printf("%s exponent of A0 omega: %.3f +- %.3f (Eq. 4: 2)\n", engine.c_str(),
                f.exponent.value, f.exponent.error);
    EXPECT_NEAR(f.exponent.value, 2.0, 0.4);
}

INSTANTIATE_TEST_SUITE_P(BothEngines, ColumnEq4, ::testing::Values("md", "ed"),
                         [](const auto& info) { return std::string(info.param); });

} // namespace

// Power-law and collapse fits (analysis/fit.hpp) on synthetic data with known exponents:
// exact data is fitted exactly, noisy data is recovered within the reported standard error
// as often as Gaussian statistics say, and the errors grow with run-to-run scatter.
#include "vibrobed/analysis/fit.hpp"
#include "vibrobed/analysis/results_store.hpp"
#include "vibrobed/analysis/store_fit.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/rng.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <vector>

using namespace vibrobed;

namespace {

/// Log-spaced abscissae from lo to hi (n >= 2).
std::vector<double> log_space(double lo, double hi, std::size_t n) {
    std::vector<double> x;
    for (std::size_t k = 0; k < n; ++k)
        x.push_back(lo * std::pow(hi / lo, static_cast<double>(k) / static_cast<double>(n - 1)));
    return x;
}

/// Synthetic power law: y = C x^a exp(s_i z_i) with stated errors y_err = (s_i / inflate) y,
/// s_i between 2% and 10% (heteroscedastic, as block-averaged errors of runs are).
struct Synthetic {
    std::vector<double> x, y, err;
};
Synthetic power_law_data(double a, double c, std::uint64_t seed, double inflate = 1.0) {
    Rng rng(seed, RngStream::initial_velocities);
    Synthetic d;
    d.x = log_space(0.1, 1.0, 10);
    for (std::size_t i = 0; i < d.x.size(); ++i) {
        const double s = 0.02 + 0.08 * static_cast<double>(i % 4) / 3.0;
        const double y = c * std::pow(d.x[i], a) * std::exp(s * rng.normal());
        d.y.push_back(y);
        d.err.push_back(s / inflate * y);
    }
    return d;
}

// Coverage expected for a weighted fit with dof = 8 whose covariance is scaled by
// max(1, chi2/dof): P(|z| < max(1, sqrt(chi2_8/8))) = 0.716 (one sigma) and 0.998
// (three sigma), by Monte Carlo over the chi2 distribution; with 200 fits the one-sigma
// fraction has a binomial spread of 0.032, so [0.62, 0.81] is +-3 spreads.
constexpr int kSeeds = 200;

} // namespace

TEST(PowerLawFit, ExactDataGivesExactExponentAndPrefactor) {
    const auto x = log_space(0.05, 2.0, 8);
    std::vector<double> y, err;
    for (const double v : x) {
        y.push_back(0.1 * std::pow(v, 1.5));
        err.push_back(0.05 * y.back());
    }
    const PowerLawFit f = fit_power_law(x, y, err);
    EXPECT_NEAR(f.exponent.value, 1.5, 1e-12);
    EXPECT_NEAR(f.prefactor.value, 0.1, 1e-13);
    EXPECT_NEAR(f.quality.chi2, 0.0, 1e-20);
    EXPECT_EQ(f.quality.n, 8u);
    EXPECT_EQ(f.quality.dof, 6u);
    EXPECT_FALSE(f.quality.errors_scaled); // chi2/dof < 1: errors from the error bars alone
    EXPECT_GT(f.exponent.error, 0.0);
    // Equal relative errors s: the slope error of a weighted fit is s / sqrt(sum (ln x - mean)^2).
    double mean = 0.0, ss = 0.0;
    for (const double v : x) mean += std::log(v) / 8.0;
    for (const double v : x) ss += (std::log(v) - mean) * (std::log(v) - mean);
    EXPECT_NEAR(f.exponent.error, 0.05 / std::sqrt(ss), 1e-12);
}

TEST(PowerLawFit, RecoversKnownExponentWithinReportedErrorAsOftenAsGaussianStatistics) {
    const double a_true = 1.5, c_true = 0.05;
    int within1 = 0, within3 = 0, c_within1 = 0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
        const auto d = power_law_data(a_true, c_true, static_cast<std::uint64_t>(seed));
        const PowerLawFit f = fit_power_law(d.x, d.y, d.err);
        const double dev = std::abs(f.exponent.value - a_true) / f.exponent.error;
        if (seed <= 20) EXPECT_LT(dev, 3.0) << "seed " << seed;
        within1 += dev < 1.0;
        within3 += dev < 3.0;
        c_within1 += std::abs(f.log_prefactor.value - std::log(c_true)) < f.log_prefactor.error;
        EXPECT_TRUE(f.quality.weighted);
        EXPECT_EQ(f.quality.dof, 8u);
    }
    EXPECT_GE(within1, 0.62 * kSeeds);
    EXPECT_LE(within1, 0.81 * kSeeds);
    EXPECT_GE(within3, kSeeds - 3);
    EXPECT_GE(c_within1, 0.62 * kSeeds);
    EXPECT_LE(c_within1, 0.81 * kSeeds);
}

TEST(PowerLawFit, ScatterBeyondErrorBarsIsReflectedByScalingWithReducedChi2) {
    // Stated errors three times too small: unscaled errors would cover the truth in only
    // P(|z| < 1/3) = 26% of fits; scaling by chi2/dof restores 65% (Monte Carlo, dof = 8).
    const double a_true = -0.75;
    int within1 = 0, scaled = 0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
        const auto d = power_law_data(a_true, 2.0, 1000 + static_cast<std::uint64_t>(seed), 3.0);
        const PowerLawFit f = fit_power_law(d.x, d.y, d.err);
        within1 += std::abs(f.exponent.value - a_true) < f.exponent.error;
        scaled += f.quality.errors_scaled;
        EXPECT_GT(f.quality.reduced_chi2, 0.0);
    }
    EXPECT_GE(scaled, 0.97 * kSeeds);
    EXPECT_GE(within1, 0.55 * kSeeds);
    EXPECT_LE(within1, 0.75 * kSeeds);
}

TEST(PowerLawFit, UnweightedFitTakesItsErrorsFromTheScatter) {
    const auto d = power_law_data(2.0, 1.0, 7);
    const PowerLawFit f = fit_power_law(d.x, d.y);
    EXPECT_FALSE(f.quality.weighted);
    EXPECT_TRUE(f.quality.errors_scaled);
    EXPECT_LT(std::abs(f.exponent.value - 2.0), 3.0 * f.exponent.error);
}

TEST(PowerLawFit, RejectsUnusableData) {
    const std::vector<double> x = {1, 2, 3}, y = {1, 4, 9}, err = {0.1, 0.1, 0.1};
    EXPECT_THROW((void)fit_power_law(std::vector<double>{1, 2}, std::vector<double>{1, 4}), InputError);
    EXPECT_THROW((void)fit_power_law(x, std::vector<double>{1, -4, 9}, err), InputError);
    EXPECT_THROW((void)fit_power_law(std::vector<double>{0, 2, 3}, y, err), InputError);
    EXPECT_THROW((void)fit_power_law(x, y, std::vector<double>{0.1, 0.0, 0.1}), InputError);
    EXPECT_THROW((void)fit_power_law(std::vector<double>{2, 2, 2}, y, err), InputError);
}

TEST(CollapseFit, ExactDataGivesExactExponents) {
    std::vector<double> x1, x2, y;
    for (const double a : log_space(0.1, 1.0, 5))
        for (const double b : {0.1, 0.3, 1.0}) {
            x1.push_back(a);
            x2.push_back(b);
            y.push_back(0.02 * std::pow(a, 1.5) * std::pow(b, -1.0));
        }
    const CollapseFit f = fit_collapse(x1, x2, y);
    EXPECT_NEAR(f.exponent_x1.value, 1.5, 1e-10);
    EXPECT_NEAR(f.exponent_x2.value, -1.0, 1e-10);
    EXPECT_NEAR(f.prefactor.value, 0.02, 1e-12);
    EXPECT_EQ(f.quality.dof, 12u);
}

TEST(CollapseFit, RecoversKnownExponentsAndPrefactorWithinReportedErrors) {
    // delta_h = C (A0 omega)^a X^b on a 5 x 4 grid: dof = 17, expected one-sigma coverage
    // 0.709 (same Monte Carlo as above), three-sigma 0.998.
    const double a_true = 1.5, b_true = -1.0, c_true = 0.02;
    int in_a = 0, in_b = 0, in_c = 0, out3 = 0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
        Rng rng(static_cast<std::uint64_t>(seed), RngStream::diameters);
        std::vector<double> x1, x2, y, err;
        std::size_t i = 0;
        for (const double a : log_space(0.1, 1.0, 5))
            for (const double b : {0.05, 0.1, 0.3, 1.0}) {
                const double s = 0.02 + 0.06 * static_cast<double>(i++ % 3) / 2.0;
                x1.push_back(a);
                x2.push_back(b);
                y.push_back(c_true * std::pow(a, a_true) * std::pow(b, b_true) * std::exp(s * rng.normal()));
                err.push_back(s * y.back());
            }
        const CollapseFit f = fit_collapse(x1, x2, y, err);
        const double da = std::abs(f.exponent_x1.value - a_true) / f.exponent_x1.error;
        const double db = std::abs(f.exponent_x2.value - b_true) / f.exponent_x2.error;
        const double dc = std::abs(f.log_prefactor.value - std::log(c_true)) / f.log_prefactor.error;
        if (seed <= 20) {
            EXPECT_LT(da, 3.0) << "seed " << seed;
            EXPECT_LT(db, 3.0) << "seed " << seed;
            EXPECT_LT(dc, 3.0) << "seed " << seed;
            EXPECT_LT(std::abs(f.prefactor.value - c_true), 3.0 * f.prefactor.error) << "seed " << seed;
        }
        in_a += da < 1.0;
        in_b += db < 1.0;
        in_c += dc < 1.0;
        out3 += (da >= 3.0) + (db >= 3.0) + (dc >= 3.0);
    }
    for (const int in : {in_a, in_b, in_c}) {
        EXPECT_GE(in, 0.62 * kSeeds);
        EXPECT_LE(in, 0.80 * kSeeds);
    }
    EXPECT_LE(out3, 6);
}

TEST(CollapseFit, RejectsCollinearVariables) {
    const std::vector<double> x1 = {1, 2, 4, 8}, y = {1, 2, 3, 4};
    const std::vector<double> x2 = {1, 4, 16, 64}; // x2 = x1^2: ln x2 = 2 ln x1
    EXPECT_THROW((void)fit_collapse(x1, x2, y), InputError);
    EXPECT_THROW((void)fit_collapse(x1, std::vector<double>{3, 3, 3, 3}, y), InputError);
    EXPECT_THROW((void)fit_collapse(std::vector<double>{1, 2, 4}, std::vector<double>{1, 3, 2},
                                    std::vector<double>{1, 2, 3}),
                 InputError);
}

// Axis labels of `vibrobed plot`: the SI unit of summary fields, their errors, derived
// parameters (as `vibrobed check` lists them) and scenario keys; bare names otherwise.
TEST(QuantityUnits, SummaryFieldsDerivedParametersAndScenarioKeysCarryTheirUnits) {
    for (const auto& c : store_columns) EXPECT_TRUE(quantity_unit(c.name).has_value()) << c.name;
    EXPECT_EQ(quantity_label("delta_h"), "delta_h [m]");
    EXPECT_EQ(quantity_label("delta_h_error"), "delta_h_error [m]");
    EXPECT_EQ(quantity_label("A0_omega"), "A0_omega [m/s]");
    EXPECT_EQ(quantity_label("drive.frequency"), "drive.frequency [1/s]");
    EXPECT_EQ(quantity_label("scenario.drive.frequency"), "scenario.drive.frequency [1/s]");
    EXPECT_EQ(quantity_label("derived.stiffness_per_mass"), "derived.stiffness_per_mass [1/s^2]");
    EXPECT_EQ(quantity_label("derived.bead_mass"), "derived.bead_mass [kg]");
    EXPECT_EQ(quantity_label("alpha"), "alpha");        // dimensionless
    EXPECT_EQ(quantity_unit("drive.acceleration"), "1");
    EXPECT_FALSE(quantity_unit("delta_h / X").has_value()); // an SQL expression
    EXPECT_FALSE(quantity_unit("derived.nosuch").has_value());
    EXPECT_EQ(quantity_label("diagnostics.steps"), "diagnostics.steps");
    // Counts, rates and the engines' diagnostics.
    EXPECT_EQ(quantity_unit("collisions.pair"), "1");
    EXPECT_EQ(quantity_unit("events_per_wall_second"), "1/s");
    EXPECT_EQ(quantity_unit("diagnostics.events_total"), "1");
    EXPECT_EQ(quantity_unit("diagnostics.transient_max_overlap"), "m");
    EXPECT_EQ(quantity_unit("diagnostics.grid_top"), "m");
}

// The prefactor of y = C x^a (x2^b): y's unit over x's to the fitted powers; a
// dimensionless x adds nothing; unknown when any of the three is.
TEST(QuantityUnits, PrefactorCarriesYsUnitOverXsToTheFittedPowers) {
    EXPECT_EQ(prefactor_unit("delta_h", "A0_omega"), "m (m/s)^-a");
    EXPECT_EQ(prefactor_unit("delta_h", "A0_omega", std::string("X")), "m (m/s)^-a");
    EXPECT_EQ(prefactor_unit("sigma", "X"), "1");
    EXPECT_EQ(prefactor_unit("t_ev", "drive.frequency", std::string("particles.diameter")),
              "s (1/s)^-a (m)^-b");
    EXPECT_EQ(prefactor_unit("wall_seconds", "events_per_wall_second"), "s (1/s)^-a");
    EXPECT_FALSE(prefactor_unit("delta_h / X", "A0_omega").has_value());
    EXPECT_FALSE(prefactor_unit("delta_h", "A0_omega", std::string("2 * X")).has_value());
}

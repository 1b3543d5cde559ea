// The paper's central methodological check (sections III-V): in the fluidised regime with
// sigma >> 1, MD and ED give the same h_cm - h_cm0. Points: Fig. 2(b) (N = 50, f = 100 Hz,
// eps = 0.92, eps_w = 0.96) at alpha = 10, 20, 50, and Fig. 4(b) (N = 100, eps = 0.96,
// eps_w = 0.98, alpha = 10, f = 100 Hz). MD uses t_c = 2.2e-5 s (the paper's shortest).
// The paper's ED has t_c = 0 (hard spheres, no TC model); here the TC model runs with
// t_c/10 = 2.2e-6 s as a guard against inelastic collapse only (it then makes < 0.2% of
// the collisions elastic; with the MD t_c itself it makes 1.6% elastic at N = 100 and
// raises h_cm - h_cm0 by 3%, i.e. it would model a softer material). Agreement means |dh_MD - dh_ED| < 3 sigma_comb
// with sigma_comb^2 = err_MD^2 + err_ED^2 (block-averaged standard errors over 1000
// phase-zero samples each): a two-sided test at the 0.3% level per point.
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/runner/run.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

using namespace vibrobed;

namespace {
struct Point {
    const char* example;
    double alpha;
};

Observables run(const Point& p, const std::string& engine) {
    std::vector<std::string> sets = {"engine=\"" + engine + "\"",
                                     "drive.acceleration=" + std::to_string(p.alpha),
                                     "run.transient_cycles=200", "run.measure_cycles=1000",
                                     "run.samples_per_cycle=4"};
    if (engine == "ed") sets.push_back("contact.contact_time=2.2e-6");
    const auto c = load_scenario_file(
        std::string(VIBROBED_SOURCE_DIR) + "/examples/" + p.example, sets);
    return run_scenario(c).observables;
}
} // namespace

class MdEdAgreement : public ::testing::TestWithParam<Point> {};

TEST_P(MdEdAgreement, DeltaHAgreesWithinErrors) {
    const auto md = run(GetParam(), "md");
    const auto ed = run(GetParam(), "ed");
    const double a = md.delta_h, ea = md.delta_h_error.value();
    const double b = ed.delta_h, eb = ed.delta_h_error.value();
    const double comb = std::hypot(ea, eb);
    std::printf("%s alpha=%g: MD %.4e +- %.1e m (sigma %.0f), ED %.4e +- %.1e m: %.2f sigma\n",
                GetParam().example, GetParam().alpha, a, ea, md.sigma.value(), b, eb,
                std::abs(a - b) / comb);
    EXPECT_GT(md.sigma.value(), 10.0); // the regime where the paper expects agreement
    EXPECT_GT(comb, 0.0);
    EXPECT_LT(comb, 0.05 * b); // the errors are small enough to make the test sharp
    EXPECT_LT(std::abs(a - b), 3.0 * comb);
}

INSTANTIATE_TEST_SUITE_P(PaperPoints, MdEdAgreement,
                         ::testing::Values(Point{"fig2b_n50_f100_alpha10.toml", 10.0},
                                           Point{"fig2b_n50_f100_alpha10.toml", 20.0},
                                           Point{"fig2b_n50_f100_alpha10.toml", 50.0},
                                           Point{"fig4b_n100_f100_alpha10.toml", 10.0}),
                         [](const auto& info) {
                             return std::string(info.param.example).substr(0, 5) + "_alpha" +
                                    std::to_string(static_cast<int>(info.param.alpha));
                         });

// The paper's methodological check in 3D: in the fluidised regime with sigma >> 1 MD and ED
// give the same h_cm - h_cm0 (sections III-V; the 2D check is test_md_ed_agreement.cpp).
// Beds of d0 = 1 mm beads, eps = 0.92, eps_w = 0.96, f = 100 Hz (the paper's Fig. 2(b) ED
// parameters) in a box 6 d0 x 6 d0 with walls (N = 100, n_b = 34.5, 2.9 layers) at
// alpha = 20, and in a cylinder of radius R = 3.5 d0 (N = 100, n_b = 32.6, 3.1 layers) at
// alpha = 20. MD: t_c = 2.2e-5 s (the paper's shortest); ED: the TC model with t_c/10 as a
// guard against inelastic collapse only (as in 2D). Agreement: |dh_MD - dh_ED| < 3
// sigma_comb with sigma_comb^2 = err_MD^2 + err_ED^2 (block-averaged standard errors over
// 1000 phase-zero samples each), and the same for the time-averaged rise.
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/runner/run.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

using namespace vibrobed;

namespace {

constexpr const char* kBase = R"(
dimension = 3
seed = 1
[particles]
count = 100
diameter = 1.0e-3
[drive]
frequency = 100.0
acceleration = 20.0
[contact]
restitution = 0.92
wall_restitution = 0.96
contact_time = 2.2e-5
[run]
transient_cycles = 200
measure_cycles = 1000
samples_per_cycle = 4
)";

struct Bed {
    const char* name;
    const char* box; ///< the [box] table
};

Observables run(const Bed& bed, const std::string& engine) {
    std::vector<std::string> sets = {"engine=\"" + engine + "\""};
    if (engine == "ed") sets.push_back("contact.contact_time=2.2e-6");
    return run_scenario(parse_scenario(std::string(kBase) + bed.box, ".", sets)).observables;
}

} // namespace

class MdEdAgreement3D : public ::testing::TestWithParam<Bed> {};

TEST_P(MdEdAgreement3D, DeltaHAgreesWithinErrors) {
    const auto md = run(GetParam(), "md");
    const auto ed = run(GetParam(), "ed");
    const double a = md.delta_h, ea = md.delta_h_error.value();
    const double b = ed.delta_h, eb = ed.delta_h_error.value();
    const double comb = std::hypot(ea, eb);
    const double am = md.delta_h_mean, bm = ed.delta_h_mean;
    const double comb_mean = std::hypot(md.h_cm_mean_error.value(), ed.h_cm_mean_error.value());
    std::printf("%s: MD %.4e +- %.1e m (sigma %.0f, overlap %.3f d0), ED %.4e +- %.1e m: "
                "%.2f sigma; time-averaged MD %.4e, ED %.4e: %.2f sigma\n",
                GetParam().name, a, ea, md.sigma.value(), md.max_overlap_over_d, b, eb,
                std::abs(a - b) / comb, am, bm, std::abs(am - bm) / comb_mean);
    EXPECT_GT(md.sigma.value(), 10.0); // the regime where the paper expects agreement
    EXPECT_GT(comb, 0.0);
    EXPECT_LT(comb, 0.05 * b); // the errors are small enough to make the test sharp
    EXPECT_LT(std::abs(a - b), 3.0 * comb);
    EXPECT_LT(std::abs(am - bm), 3.0 * comb_mean);
}

INSTANTIATE_TEST_SUITE_P(Beds, MdEdAgreement3D,
                         ::testing::Values(Bed{"box", "[box]\nwidth = 6.0e-3\ndepth = 6.0e-3\n"},
                                           Bed{"cylinder",
                                               "[box]\nshape = \"cylinder\"\nradius = 3.5e-3\n"}),
                         [](const auto& info) { return std::string(info.param.name); });

// Free cooling of inelastic hard disks: Haff's law with the Enskog cooling rate (issue 3,
// acceptance test (b)).
#include "support/periodic_gas.hpp"
#include "vibrobed/ed/ed_engine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace vibrobed {
namespace {

// Theory (2D, monodisperse disks of diameter sigma and mass m, number density n, granular
// temperature T = m <v^2> / 2 = E_kin / N):
//   Enskog collision frequency per disk   omega_E = 2 n sigma g(sigma) sqrt(pi T / m),
//   energy lost per collision              (1 - eps^2) m (v_12 . n)^2 / 4,
//   averaged over the collision flux       dT/dt = -(1 - eps^2) omega_E T / 2,
// so T(t) = T0 / (1 + t/t0)^2 with t0 = 4 / ((1 - eps^2) omega_E(T0)) (Haff's law; the
// 1/d = 1/2 factor is the 2D case of zeta = (1 - eps^2) omega_E / d).
// Pair correlation at contact: Henderson's g(sigma) = (1 - 7 phi/16) / (1 - phi)^2.
// Tolerance 5%: Henderson's g is within 1% of simulations at phi = 0.1; the Sonine
// (non-Gaussian) correction changes the cooling rate by (1 + 3 a2 / 16) with |a2| < 0.03 at
// eps = 0.9, i.e. < 1%; velocity correlations in the homogeneous stage and the statistical
// error of the fit (N = 2000, ~5e4 collisions) account for the rest.
TEST(EdHaff, FreeCoolingFollowsHaffsLawWithTheEnskogRate) {
    const std::size_t n_beads = 2000;
    const double phi = 0.1, eps = 0.9, sigma = 1e-3;
    const double side = test::periodic_gas_side<2>(n_beads, sigma, phi);
    const Scenario s = test::periodic_gas<2>(n_beads, sigma, phi, eps, 11);
    const auto init = build_initial_state<2>(s);
    EdOptions o;
    o.tc_model = false;
    EdEngine<2> e(s, o, init);
    const double m = init.mass[0];
    const double n = static_cast<double>(n_beads) / (side * side);
    const double g_sigma = (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi));
    auto temperature = [&] {
        const auto sn = e.snapshot();
        double ek = 0.0;
        for (std::size_t i = 0; i < sn.size(); ++i) ek += 0.5 * sn.mass[i] * norm2(sn.velocity[i]);
        return ek / static_cast<double>(sn.size());
    };
    auto haff_time = [&](double T0) {
        const double omega = 2.0 * n * sigma * g_sigma * std::sqrt(std::numbers::pi * T0 / m);
        return 4.0 / ((1.0 - eps * eps) * omega);
    };
    const double t0_initial = haff_time(temperature());
    // Skip the first 0.2 t0 (the initial Gaussian relaxes to the homogeneous cooling
    // state), then fit 1/sqrt(T) = (1 + t/t0)/sqrt(T0), linear in t, up to 3 t0.
    std::vector<double> ts, ys;
    for (int k = 1; k <= 60; ++k) {
        const double t = 0.2 * t0_initial + (3.0 - 0.2) * t0_initial * k / 60.0;
        e.advance_to(t);
        ts.push_back(t);
        ys.push_back(1.0 / std::sqrt(temperature()));
    }
    double st = 0, sy = 0, stt = 0, sty = 0;
    const double k = static_cast<double>(ts.size());
    for (std::size_t i = 0; i < ts.size(); ++i) {
        st += ts[i];
        sy += ys[i];
        stt += ts[i] * ts[i];
        sty += ts[i] * ys[i];
    }
    const double slope = (k * sty - st * sy) / (k * stt - st * st);
    const double intercept = (sy - slope * st) / k;
    const double t0_fit = intercept / slope;
    const double T0_fit = 1.0 / (intercept * intercept);
    const double t0_enskog = haff_time(T0_fit);
    EXPECT_NEAR(t0_fit / t0_enskog, 1.0, 0.05)
        << "t0 fit " << t0_fit << " s, Enskog " << t0_enskog << " s";
    // The fit describes the data: residuals below 2% of 1/sqrt(T).
    for (std::size_t i = 0; i < ts.size(); ++i)
        EXPECT_NEAR(ys[i], intercept + slope * ts[i], 0.02 * ys[i]) << i;
    EXPECT_GT(e.stats().collisions.pair, 20000u);
}

/// Collisions per bead per unit time of an elastic equilibrium gas of N beads of diameter
/// sigma at volume (2D: area) fraction phi in a periodic cube (square), no gravity, counted
/// over 100 mean free times after 20 for the structure to relax, in units of the Enskog frequency
/// omega_E = 2 n sigma g(sigma) sqrt(pi T/m) (2D) or 4 n sigma^2 g(sigma) sqrt(pi T/m) (3D)
/// with the contact value g_sigma given.
template <int Dim>
double collision_frequency_over_enskog(std::size_t n_beads, double phi, double g_sigma,
                                       std::uint64_t seed) {
    const double sigma = 1e-3;
    const double side = test::periodic_gas_side<Dim>(n_beads, sigma, phi);
    const Scenario s = test::periodic_gas<Dim>(n_beads, sigma, phi, 1.0, seed);
    const auto init = build_initial_state<Dim>(s);
    EdOptions o;
    o.tc_model = false;
    EdEngine<Dim> e(s, o, init);
    const double m = init.mass[0];
    const double n = static_cast<double>(n_beads) / std::pow(side, Dim);
    double T = 0.0; // m <v_x^2>: the kinetic energy per degree of freedom, times 2
    for (const auto& v : init.velocity) T += m * norm2(v) / Dim;
    T /= static_cast<double>(n_beads);
    const double omega = (Dim == 2 ? 2.0 * n * sigma : 4.0 * n * sigma * sigma) * g_sigma *
                         std::sqrt(std::numbers::pi * T / m);
    e.advance_to(20.0 / omega); // the random placement relaxes to the equilibrium structure
    const auto c0 = e.stats().collisions.pair;
    e.advance_to(120.0 / omega);
    const auto c1 = e.stats().collisions.pair;
    const double measured =
        2.0 * static_cast<double>(c1 - c0) / static_cast<double>(n_beads) / (100.0 / omega);
    return measured / omega;
}

TEST(EdHaff, ElasticCollisionFrequencyIsEnskogs) {
    // Equilibrium elastic disks at phi = 0.1: collisions per disk per unit time
    // omega_E = 2 n sigma g(sigma) sqrt(pi T/m) with Henderson's g(sigma) (formulas above).
    // Tolerance 2%: Henderson's g is within 1% at phi = 0.1, and ~2e5 collisions give a
    // statistical error of ~0.3%.
    const double phi = 0.1;
    const double g_sigma = (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi));
    EXPECT_NEAR(collision_frequency_over_enskog<2>(4000, phi, g_sigma, 5), 1.0, 0.02);
}

// Dense elastic gases, where a missed or spurious collision would show: the collision
// frequency is exactly omega_E with the true contact value g(sigma) of the pair correlation
// (it is the collisional part of the pressure, P = n T (1 + 2^(D-1) phi g(sigma))), so the
// measured rate tests the engine against the best equations of state. 2D, phi = 0.5:
// Luding's g(sigma) = (1 - 7 phi/16)/(1 - phi)^2 - phi^3 / (128 (1 - phi)^4) = 3.109 (Phys.
// Rev. E 63, 042201 (2001); Henderson's form alone gives 3.125, 0.5% more). 3D, phi = 0.35:
// Carnahan-Starling's g(sigma) = (1 - phi/2)/(1 - phi)^3 = 2.99 (within 0.5% of simulations
// there). Measured with N = 2000, seeds 1-5 (10^5 collisions each): 2D 0.999-1.004, 3D
// 1.002-1.008; with N = 1000 and 4000 in 2D 0.997-1.000. Tolerance 1% in 2D and 1.5% in 3D:
// the spread over seeds (0.3% in 3D about a mean 0.6% above Carnahan-Starling's, as much as
// its own error there), finite-size effects and the equations of state's own errors.
TEST(EdHaff, DenseElasticDisksCollideAtTheEnskogRateOfLudingsEquationOfState) {
    const double phi = 0.5;
    const double g_sigma = (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi)) -
                           std::pow(phi, 3) / (128.0 * std::pow(1.0 - phi, 4));
    EXPECT_NEAR(collision_frequency_over_enskog<2>(2000, phi, g_sigma, 3), 1.0, 0.01);
}

TEST(EdHaff, DenseElasticSpheresCollideAtTheEnskogRateOfCarnahanStarling) {
    const double phi = 0.35;
    const double g_sigma = (1.0 - phi / 2.0) / std::pow(1.0 - phi, 3);
    EXPECT_NEAR(collision_frequency_over_enskog<3>(2000, phi, g_sigma, 3), 1.0, 0.015);
}

} // namespace
} // namespace vibrobed

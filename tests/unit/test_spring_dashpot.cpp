// Spring-dashpot mapping (paper Eqs. 5-11) against the paper's own numbers.
#include "vibrobed/contact/spring_dashpot.hpp"
#include "vibrobed/core/error.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace vibrobed;

namespace {
// |a - b| within half a unit of the last digit the paper prints.
void expect_printed(double value, double printed, double last_digit) {
    EXPECT_NEAR(value, printed, 0.5 * last_digit) << "paper prints " << printed;
}
} // namespace

TEST(SpringDashpot, PaperTypicalParameters) {
    // Section III: K/m_red = 2e9 s^-2, gamma = 2e3 s^-1 -> t_c = 0.7e-4 s, eps = 0.87,
    // x_max = 2.09e-5 m at v0 = 1 m/s. The mass cancels; use m_red = 1 kg.
    const auto c = SpringDashpot::from_stiffness_per_mass(2e9, 2e3, 1.0);
    expect_printed(c.contact_time(1.0), 0.70e-4, 0.01e-4);
    expect_printed(c.restitution(1.0), 0.87, 0.01);
    expect_printed(c.max_overlap(1.0, 1.0), 2.09e-5, 0.01e-5);
    // Three significant digits of the exact values: 7.03e-5 s, 0.869.
    EXPECT_NEAR(c.contact_time(1.0), 7.03e-5, 0.005e-5);
    EXPECT_NEAR(c.restitution(1.0), 0.869, 0.0005);
}

TEST(SpringDashpot, SectionFourPairs) {
    // Section IV: t_c = 7e-4 s with K/m_red = 2e7, gamma = 118.7; t_c = 2.2e-5 s with
    // K/m_red = 2e10, gamma = 3752; both give eps = 0.92 (the epsilon of Fig. 2).
    const auto slow = SpringDashpot::from_stiffness_per_mass(2e7, 118.7, 1.0);
    expect_printed(slow.contact_time(1.0), 7e-4, 0.1e-4);
    expect_printed(slow.restitution(1.0), 0.920, 0.001);
    const auto fast = SpringDashpot::from_stiffness_per_mass(2e10, 3752.0, 1.0);
    expect_printed(fast.contact_time(1.0), 2.2e-5, 0.1e-5);
    expect_printed(fast.restitution(1.0), 0.920, 0.001);
}

TEST(SpringDashpot, RoundTripFromRestitutionAndContactTime) {
    for (double eps : {0.2, 0.5, 0.87, 0.92, 0.99, 1.0})
        for (double tc : {2.2e-5, 7e-5, 7e-4}) {
            const double m_red = 2.05e-6;
            const auto c = SpringDashpot::from_restitution_and_contact_time(eps, tc, m_red);
            EXPECT_NEAR(c.contact_time(m_red), tc, 1e-12 * tc);
            EXPECT_NEAR(c.restitution(m_red), eps, 1e-12);
        }
}

TEST(SpringDashpot, LowDissipationLimitIsEq11) {
    // gamma -> 0: x_max -> v0/omega0 (Eq. 11).
    const auto c = SpringDashpot::from_stiffness_per_mass(2e9, 0.0, 1.0);
    EXPECT_NEAR(c.max_overlap(1.0, 1.0), 1.0 / std::sqrt(2e9), 1e-15);
}

TEST(SpringDashpot, PreconditionsAreChecked) {
    // The scenario's ranges are checked where they are read; here they are preconditions.
    EXPECT_THROW((void)SpringDashpot::from_restitution_and_contact_time(0.0, 1e-4, 1.0),
                 std::invalid_argument);
    EXPECT_THROW((void)SpringDashpot::from_restitution_and_contact_time(1.1, 1e-4, 1.0),
                 std::invalid_argument);
    EXPECT_THROW((void)SpringDashpot::from_restitution_and_contact_time(0.9, 0.0, 1.0),
                 std::invalid_argument);
    EXPECT_THROW((void)SpringDashpot::from_stiffness_per_mass(1.0, 2.0, 1.0), std::invalid_argument);
}

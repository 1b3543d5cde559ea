// Plate root finder (ed/plate_root.hpp) against closed forms and a brute-force scan
// (issue 3, acceptance test (d)).
#include "vibrobed/core/rng.hpp"
#include "vibrobed/ed/plate_root.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace vibrobed::ed {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(PlateRoot, RestingPlateIsTheBallisticFall) {
    // z(t) = h + r - g t^2/2 reaches z = r at t = sqrt(2h/g) (exact identity).
    const double g = 9.81, r = 5e-4, h = 1e-2;
    const PlateGap p{h + r, 0.0, 0.0, r, g, 0.0, 0.0};
    EXPECT_NEAR(plate_contact_time(p, 0.0, 1.0), std::sqrt(2.0 * h / g), 1e-15);
    EXPECT_EQ(plate_contact_time(p, 0.0, 0.5 * std::sqrt(2.0 * h / g)), never);
}

TEST(PlateRoot, TouchingAndApproachingIsNow) {
    // The lattice start: bead resting on the plate at t = 0 while the plate moves up.
    const double A = 1e-4, w = 2 * kPi * 100.0;
    const PlateGap p{5e-4, 0.0, 0.0, 5e-4, 9.81, A, w};
    EXPECT_EQ(plate_contact_time(p, 0.0, 1.0), 0.0);
}

TEST(PlateRoot, TouchingAndSeparatingFindsTheReturn) {
    // Bead leaving the plate at t = 0 upward faster than the plate: no contact "now"; the
    // next contact is later and has f = 0.
    const double A = 1e-4, w = 2 * kPi * 100.0, r = 5e-4;
    const PlateGap p{r, 2.0 * A * w, 0.0, r, 9.81, A, w};
    const double t = plate_contact_time(p, 0.0, 1.0);
    ASSERT_GT(t, 0.0);
    ASSERT_LT(t, 1.0);
    EXPECT_NEAR(p.gap(t), 0.0, 1e-15);
    EXPECT_LE(p.rate(t), 0.0);
}

TEST(PlateRoot, CoMovingBeadAboveAlphaOneSeparatesAtTheInflection) {
    // Bead moving with the plate at the phase where the plate's deceleration equals g
    // (sin(w t) = 1/alpha): f = f' = f'' = 0 and f''' > 0, so the bead separates; the next
    // contact is strictly later.
    const double g = 9.81, w = 2 * kPi * 100.0, alpha = 2.0, A = alpha * g / (w * w);
    const double t0 = std::asin(1.0 / alpha) / w;
    const double r = 5e-4;
    const PlateGap p{A * std::sin(w * t0) + r, A * w * std::cos(w * t0), t0, r, g, A, w};
    const double t = plate_contact_time(p, t0, t0 + 1.0);
    EXPECT_GT(t, t0 + 0.1 / 100.0);
    EXPECT_NEAR(p.gap(t), 0.0, 1e-15);
}

struct Case {
    PlateGap p;
    double t_start = 0.0;
    double t_end = 0.0;
    std::vector<double> special; ///< times the scan must include (graze minima)
};

/// Gap at the scan points: a uniform grid of 20000 intervals plus the special times.
double first_negative(const Case& c, double tol) {
    const int n = 20000;
    double first = never;
    for (int k = 0; k <= n; ++k) {
        const double t = c.t_start + (c.t_end - c.t_start) * k / n;
        if (c.p.gap(t) < -tol) {
            first = t;
            break;
        }
    }
    for (double t : c.special)
        if (t >= c.t_start && t <= c.t_end && c.p.gap(t) < -tol) first = std::min(first, t);
    return first;
}

TEST(PlateRoot, MatchesBruteForceScanIn10000RandomCases) {
    Rng rng(20240603, RngStream::initial_positions);
    const double g = 9.81;
    int with_root = 0, grazes = 0;
    int n = 0;
    int drawn = 0;
    while (n < 10000) {
        ASSERT_LT(++drawn, 100000);
        Case c;
        const double f = rng.uniform(10.0, 200.0);
        const double w = 2 * kPi * f;
        const double alpha = rng.uniform(0.0, 40.0);
        const double A = alpha * g / (w * w);
        const double r = 5e-4;
        const double period = 1.0 / f;
        const int kind = drawn % 4;
        if (kind == 3 && alpha > 1.0) {
            // Graze: the trajectory touches the plate tangentially at t* where the plate
            // decelerates faster than g (f'' > 0, a minimum of f), then is shifted by
            // delta in height: delta > 0 misses by delta, delta < 0 makes two close roots.
            const double th1 = std::asin(1.0 / alpha);
            const double phase = rng.uniform(th1, kPi - th1);
            const double ts = (phase + 2 * kPi * std::floor(rng.uniform(0.0, 10.0))) / w;
            const double t_ref = ts - rng.uniform(0.0, 0.5) * period;
            c.t_start = t_ref + rng.uniform() * (ts - t_ref);
            c.t_end = ts + rng.uniform(0.0, 2.0) * period;
            const double delta = (rng.uniform() < 0.5 ? -1.0 : 1.0) * A *
                                 std::pow(10.0, rng.uniform(-12.0, -3.0));
            const double zs = A * std::sin(w * ts) + r + delta;
            const double vs = A * w * std::cos(w * ts);
            const double tau = ts - t_ref;
            // Back-propagate the free flight from t* to t_ref.
            c.p = PlateGap{zs - vs * tau - 0.5 * g * tau * tau, vs + g * tau, t_ref, r, g, A, w};
            c.special = {ts};
        } else {
            c.t_start = rng.uniform(0.0, 10.0 * period);
            c.t_end = c.t_start + rng.uniform(0.0, 3.0) * period;
            const double t_ref = c.t_start - rng.uniform(0.0, 0.5) * period;
            const double h0 = rng.uniform(0.0, 4.0) * A * (kind == 0 ? 10.0 : 1.0);
            const double v0 = rng.uniform(-2.0, 2.0) * A * w;
            // State given at t_start, expressed at t_ref.
            const double zt = A * std::sin(w * c.t_start) + r + h0;
            const double tau = c.t_start - t_ref;
            c.p = PlateGap{zt - v0 * tau - 0.5 * g * tau * tau, v0 + g * tau, t_ref, r, g, A, w};
        }
        // The engine only asks about beads that are not below the plate.
        if (c.p.gap(c.t_start) < 0.0) continue;
        if (!c.special.empty()) ++grazes;
        ++n;
        // Tolerance: the rounding error of evaluating f, a few ulps of each of its terms:
        // the plate height A0 with its phase omega t (relative error eps omega t), the bead
        // height, and the rate times the ulp-wide bracket the root is located in.
        const double eps = std::numeric_limits<double>::epsilon();
        const double tol = 32.0 * eps *
                           (A * (1.0 + w * c.t_end) + r + std::abs(c.p.z) +
                            (std::abs(c.p.vz) + g * (c.t_end - c.p.t_ref) + A * w) * c.t_end);
        const double found = plate_contact_time(c.p, c.t_start, c.t_end);
        const double scan = first_negative(c, tol);
        if (found != never) {
            ++with_root;
            ASSERT_GE(found, c.t_start) << n;
            ASSERT_LE(found, c.t_end) << n;
            // A contact the bead makes: the gap is zero there ...
            ASSERT_LE(c.p.gap(found), tol) << "case " << n;
            // ... and the bead is not placed below the plate (unless it started there).
            if (found > c.t_start) {
                ASSERT_GE(c.p.gap(found), -tol) << "case " << n;
            }
            // ... and it is the first: the scan saw no contact before.
            ASSERT_TRUE(!(scan < found)) << "case " << n << " scan " << scan << " found " << found;
        } else {
            // Never skip a contact the scan sees.
            ASSERT_EQ(scan, never) << "case " << n << ": missed contact at " << scan;
        }
        if (scan != never) {
            ASSERT_LE(found, scan) << n;
        }
    }
    // The sample exercises both outcomes and the grazing construction.
    EXPECT_GT(with_root, 1000);
    EXPECT_GT(grazes, 1000);
}

} // namespace
} // namespace vibrobed::ed

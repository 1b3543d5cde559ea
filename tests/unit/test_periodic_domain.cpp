// PeriodicDomain: wrapping, minimum image and the neighbour-cell loop.
#include "vibrobed/core/periodic_domain.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

using namespace vibrobed;

TEST(PeriodicDomain, WrapLandsInThePrimaryCell) {
    PeriodicDomain<2> d;
    d.periodic = {true, false};
    d.period = {3.0, 0.0};
    for (double x : {-7.5, -3.0, -1e-17, 0.0, 2.999999999, 3.0, 1e6 + 0.25}) {
        const double w = d.wrap(0, x);
        EXPECT_GE(w, 0.0);
        EXPECT_LT(w, 3.0);
        // The same point up to a whole number of periods.
        const double k = (x - w) / 3.0;
        EXPECT_NEAR(k, std::round(k), 1e-9);
    }
    EXPECT_EQ(d.wrap(1, -5.0), -5.0); // open axis untouched
}

TEST(PeriodicDomain, MinimumImageNearAgreesWithRoundingForPrimaryCellSeparations) {
    PeriodicDomain<3> d;
    d.periodic = {true, true, false};
    d.period = {2.0, 5.0, 0.0};
    const double xs[] = {0.0, 0.3, 0.999, 1.0, 1.7, 1.9999};
    for (double a : xs)
        for (double b : xs) {
            Vec<3> dr{{a - b, 2.5 * (a - b), a - b}};
            const Vec<3> m1 = d.minimum_image(dr);
            const Vec<3> m2 = d.minimum_image_near(dr);
            for (int k = 0; k < 2; ++k) {
                EXPECT_LE(std::abs(m1[k]), 0.5 * d.period[k] + 1e-15);
                EXPECT_DOUBLE_EQ(std::abs(m1[k]), std::abs(m2[k]));
            }
            EXPECT_EQ(m1[2], dr[2]);
        }
}

TEST(PeriodicDomain, NeighbourCellsOfAnInteriorCellAreAllNineOnce) {
    PeriodicDomain<2> d;
    std::set<std::pair<int, int>> cells;
    d.for_each_neighbour_cell({2, 3}, {5, 6}, [&](const std::array<int, 2>& c, const Vec<2>& s) {
        EXPECT_EQ(s[0], 0.0);
        EXPECT_EQ(s[1], 0.0);
        cells.insert({c[0], c[1]});
    });
    EXPECT_EQ(cells.size(), 9u);
}

TEST(PeriodicDomain, EdgeCellsWrapWithTheImageShiftOrAreSkippedOnOpenAxes) {
    PeriodicDomain<2> d;
    d.periodic = {true, false};
    d.period = {10.0, 0.0};
    int n = 0;
    d.for_each_neighbour_cell({0, 0}, {5, 4}, [&](const std::array<int, 2>& c, const Vec<2>& s) {
        ++n;
        EXPECT_GE(c[1], 0); // below the bottom row: skipped
        if (c[0] == 4) EXPECT_EQ(s[0], -10.0); // the left neighbour is the last column
        else EXPECT_EQ(s[0], 0.0);
    });
    EXPECT_EQ(n, 6);
}

TEST(PeriodicDomain, NarrowPeriodicAxesVisitEachCellOnce) {
    PeriodicDomain<3> d;
    d.periodic = {true, true, true};
    d.period = {1.0, 2.0, 3.0};
    std::set<std::tuple<int, int, int>> cells;
    int calls = 0;
    d.for_each_neighbour_cell({0, 1, 0}, {1, 2, 3}, [&](const std::array<int, 3>& c, const Vec<3>&) {
        ++calls;
        cells.insert({c[0], c[1], c[2]});
    });
    EXPECT_EQ(calls, 1 * 2 * 3);
    EXPECT_EQ(cells.size(), 6u);
}

TEST(PeriodicDomain, SlabIsTheCellsNewlyAdjacentAfterACrossing) {
    PeriodicDomain<3> d;
    int n = 0;
    d.for_each_neighbour_cell({3, 3, 3}, {8, 8, 8}, [&](const std::array<int, 3>& c, const Vec<3>&) {
        EXPECT_EQ(c[1], 4);
        ++n;
    }, 1, +1);
    EXPECT_EQ(n, 9);
}

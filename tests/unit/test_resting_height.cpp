// h_cm0 and n_b in 1D, 2D and 3D (observe/resting_height.hpp): the closed form against
// direct sums, n_b against the counts of the packings actually built, Eq. 4.
#include "vibrobed/observe/resting_height.hpp"
#include "vibrobed/scenario/packing.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

using namespace vibrobed;

namespace {

constexpr double kD = 1e-3;
constexpr double kRowPitch = 0.86602540378443864676; // sqrt(3)/2
const double kLayerPitch = std::sqrt(2.0 / 3.0);
const double kA1 = std::sqrt(3.0) / 2.0 * kD * kD; // floor area per bead of a hexagonal layer

Scenario box3(double w, double d, SideBoundary sides = SideBoundary::walls) {
    Scenario s;
    s.dim = 3;
    s.particles.diameter = kD;
    s.box.width = w;
    s.box.depth = d;
    s.box.sides = sides;
    return s;
}
Scenario cylinder3(double radius) {
    Scenario s;
    s.dim = 3;
    s.particles.diameter = kD;
    s.box.shape = BoxShape::cylinder;
    s.box.radius = radius;
    return s;
}
double mean(const std::vector<std::size_t>& c) {
    double m = 0.0;
    for (auto v : c) m += static_cast<double>(v);
    return m / static_cast<double>(c.size());
}
double mean_height(const std::vector<Vec<3>>& r) {
    double h = 0.0;
    for (const auto& p : r) h += p.z();
    return h / static_cast<double>(r.size());
}

} // namespace

TEST(RestingHeight, ClosedFormEqualsDirectSumOverLayers) {
    // Bead j (j = 0 .. N-1) in layer floor(j / n_b) at height d0/2 + layer c d0: the mean of
    // these heights is the closed form, for full and partial last layers and any pitch.
    for (double c : {1.0, kRowPitch, kLayerPitch})
        for (int nb : {1, 7, 24})
            for (int n = 1; n <= 3 * nb + 5; ++n) {
                double sum = 0.0;
                for (int j = 0; j < n; ++j) sum += 0.5 * kD + (j / nb) * c * kD;
                EXPECT_NEAR(layered_com_height(n, nb, kD, c), sum / n, 1e-15)
                    << c << " " << nb << " " << n;
            }
}

TEST(RestingHeight, TwoDimensionalIsEq14BitForBit) {
    for (bool periodic : {false, true})
        for (double w : {5e-3, 13e-3, 13.7e-3, 40e-3})
            for (double n : {1.0, 30.0, 50.0, 217.0}) {
                const Floor f{FloorShape::line, w, 0.0, 0.0, periodic};
                const double nb = beads_per_layer(w, kD, periodic);
                EXPECT_EQ(beads_per_layer(f, kD), nb);
                EXPECT_EQ(resting_com_height(f, n, kD), resting_com_height(n, nb, kD));
                EXPECT_NEAR(layered_com_height(n, nb, kD, kRowPitch), resting_com_height(n, nb, kD),
                            1e-15);
            }
    // The paper's value: N = 50, L = 13 d0 between walls.
    EXPECT_NEAR(resting_com_height(Floor{FloorShape::line, 13e-3, 0, 0, false}, 50, kD), 1.79904e-3,
                1e-8);
}

TEST(RestingHeight, ColumnIsHalfTheStack) {
    const Floor f{FloorShape::column};
    EXPECT_EQ(beads_per_layer(f, kD), 1.0);
    for (double n : {1.0, 2.0, 17.0, 100.0})
        EXPECT_NEAR(resting_com_height(f, n, kD), n * kD / 2, 1e-15);
}

TEST(RestingHeight, FloorOfABox) {
    Box b;
    b.width = 7e-3;
    EXPECT_EQ(floor_of(b, 1).shape, FloorShape::column);
    EXPECT_EQ(floor_of(b, 2).shape, FloorShape::line);
    const Floor sq = floor_of(b, 3);
    EXPECT_EQ(sq.shape, FloorShape::rectangle);
    EXPECT_EQ(sq.depth, 7e-3); // depth 0 = width
    b.depth = 4e-3;
    b.sides = SideBoundary::periodic;
    EXPECT_EQ(floor_of(b, 3).depth, 4e-3);
    EXPECT_TRUE(floor_of(b, 3).periodic);
    Box c;
    c.shape = BoxShape::cylinder;
    c.radius = 5e-3;
    EXPECT_EQ(floor_of(c, 3).shape, FloorShape::disc);
    EXPECT_EQ(floor_of(c, 3).radius, 5e-3);
}

TEST(BeadsPerLayer, PeriodicIsTheFloorAreaOverA1) {
    EXPECT_NEAR(beads_per_layer_rectangle(10e-3, 7e-3, kD, true), 70e-6 / kA1, 1e-12);
    // A commensurate period (W = 6 d, D = 4 sqrt(3)/2 d): the packing holds exactly n_b = 24.
    const Scenario s = box3(6 * kD, 4 * kRowPitch * kD, SideBoundary::periodic);
    EXPECT_NEAR(beads_per_layer(floor_of(s.box, 3), kD), 24.0, 1e-12);
    EXPECT_EQ(lattice_layers<3>(s).period_counts, (std::vector<std::size_t>{24, 24}));
}

TEST(BeadsPerLayer, PeriodicCountNeverExceedsNbAndFallsShortByAtMostTwoRowsAndAColumn) {
    // No lattice packing of discs of diameter d has a cell smaller than A1 (the hexagonal
    // layer is the densest), so count <= W D / A1 = n_b. The builder keeps floor(W/d) beads
    // per row (at most one fewer than W/d) and at least floor(D/p) - 1 rows (the even number
    // below D/p always fits), so n_b - count <= 2 W/d + D/p + 2.
    for (double w : {2.0, 3.0, 5.5, 10.0, 13.0, 24.7})
        for (double dpt : {2.0, 4.0, 9.3, 13.0}) {
            const Scenario s = box3(w * kD, dpt * kD, SideBoundary::periodic);
            const double nb = beads_per_layer(floor_of(s.box, 3), kD);
            for (auto c : lattice_layers<3>(s).period_counts) {
                EXPECT_LE(static_cast<double>(c), nb * (1 + 1e-12)) << w << " x " << dpt;
                EXPECT_LE(nb - static_cast<double>(c), 2 * w + dpt / kRowPitch + 2)
                    << w << " x " << dpt;
            }
        }
}

TEST(BeadsPerLayer, WallsCommensurateBoxIsExactToAQuarterBead) {
    // W = m d and D = d + (N_r - 1) p, N_r even, D > W (rows along x, the short side): layer
    // A touches all four walls, N_r rows alternating m and m - 1 beads, N_r (m - 1/2); layer B
    // in the hollows has one row fewer, N_r - 1 (odd), starting with a full row:
    // (N_r - 1)(m - 1/2) + 1/2. Their mean is (N_r - 1/2)(m - 1/2) + 1/4, and
    // n_b = (W - d/2)(D - (1 - sqrt(3)/4) d) / A1 = (m - 1/2)(N_r - 1/2).
    const std::vector<std::pair<int, int>> sizes = {{3, 4}, {4, 10}, {6, 16}, {10, 16}, {16, 24}};
    for (const auto& [m, rows] : sizes) {
        const double w = m * kD, dpt = kD + (rows - 1) * kRowPitch * kD;
        const Scenario s = box3(w, dpt);
        const auto counts = lattice_layers<3>(s).period_counts;
        ASSERT_EQ(counts.size(), 2u);
        EXPECT_EQ(counts[0], static_cast<std::size_t>(rows * (2 * m - 1) / 2)) << m << " " << rows;
        EXPECT_EQ(counts[1], static_cast<std::size_t>((rows - 1) * (2 * m - 1) / 2 + 1))
            << m << " " << rows;
        const double nb = beads_per_layer(floor_of(s.box, 3), kD);
        EXPECT_NEAR(nb, (m - 0.5) * (rows - 0.5), 1e-9);
        EXPECT_NEAR(mean(counts), nb + 0.25, 1e-9) << m << " " << rows;
    }
}

TEST(BeadsPerLayer, WallsBoxWithinOneRowAndOneColumn) {
    // Any size: each layer's count differs from the areal measure by the floor effects at the
    // walls, at most one row (L/d + 1 beads) and one column (L/p + 1 beads), L = max(W, D).
    for (double w : {2.0, 3.0, 5.5, 7.3, 13.0, 24.7, 40.0})
        for (double dpt : {2.0, 4.2, 9.3, 13.0, 40.0}) {
            const Scenario s = box3(w * kD, dpt * kD);
            const double nb = beads_per_layer(floor_of(s.box, 3), kD);
            const double L = std::max(w, dpt);
            const double c = mean(lattice_layers<3>(s).period_counts);
            EXPECT_LE(std::abs(c - nb), L + L / kRowPitch + 2) << w << " x " << dpt;
            // Relative to n_b the boundary term shrinks like 1/L.
            if (std::min(w, dpt) >= 24.0)
                EXPECT_LT(std::abs(c - nb) / nb, 0.04) << w << " x " << dpt;
        }
}

TEST(BeadsPerLayer, CylinderCountsObeyTheVoronoiBounds) {
    // Lattice sites within r' = R - d/2 of the axis: their Voronoi hexagons (area A1,
    // circumradius delta = d/sqrt(3)) are disjoint and inside the disc r' + delta, and they
    // cover the disc r' - delta, so pi (r' - delta)^2 <= count A1 <= pi (r' + delta)^2 for
    // every layer and every centring; n_b = pi r'^2 / A1 lies in between.
    const double delta = kD / std::sqrt(3.0);
    for (double radius : {1.0, 1.5, 2.3, 3.0, 5.0, 8.7, 12.0, 20.0}) {
        const Scenario s = cylinder3(radius * kD);
        const double rp = (radius - 0.5) * kD;
        const double lo = rp > delta ? std::numbers::pi * (rp - delta) * (rp - delta) / kA1 : 0.0;
        const double hi = std::numbers::pi * (rp + delta) * (rp + delta) / kA1;
        const double nb = beads_per_layer(floor_of(s.box, 3), kD);
        EXPECT_GE(nb, lo);
        EXPECT_LE(nb, hi);
        for (auto c : lattice_layers<3>(s).period_counts) {
            EXPECT_GE(static_cast<double>(c), lo * (1 - 1e-12)) << radius;
            EXPECT_LE(static_cast<double>(c), hi * (1 + 1e-12)) << radius;
        }
    }
}

TEST(BeadsPerLayer, CylinderNbIsTheCountAveragedOverTheLatticePosition) {
    // The mean number of sites of a hexagonal layer inside the disc r', over the layer's
    // translations (a 60 x 60 quadrature of the primitive cell), is pi r'^2 / A1.
    const double R = 10 * kD, rp = R - 0.5 * kD;
    const double p = kRowPitch * kD;
    double sum = 0.0;
    const int q = 60;
    for (int u = 0; u < q; ++u)
        for (int v = 0; v < q; ++v) {
            const double fu = (u + 0.5) / q, fv = (v + 0.5) / q;
            const double ox = fu * kD + fv * 0.5 * kD, oy = fv * p;
            int count = 0;
            for (int j = -15; j <= 15; ++j)
                for (int i = -25; i <= 25; ++i) {
                    const double x = ox + i * kD + j * 0.5 * kD, y = oy + j * p;
                    count += x * x + y * y <= rp * rp;
                }
            sum += count;
        }
    const double nb = beads_per_layer_disc(R, kD);
    EXPECT_NEAR(sum / (q * q), nb, 0.005 * nb);
}

TEST(RestingHeight, PeriodicPackingMatchesTheClosedFormExactly) {
    // Commensurate period: every layer holds n_b = 24 beads at heights d/2 + k sqrt(2/3) d, so
    // the built packing's mean height is the closed form for full and partial layers.
    const Scenario s = box3(6 * kD, 4 * kRowPitch * kD, SideBoundary::periodic);
    const Floor f = floor_of(s.box, 3);
    for (std::size_t n : {1u, 10u, 24u, 50u, 97u, 240u}) {
        const auto r = lattice_packing<3>(s, n);
        EXPECT_NEAR(mean_height(r), resting_com_height(f, static_cast<double>(n), kD), 1e-12 * kD)
            << n;
    }
}

TEST(RestingHeight, PackingsDifferFromTheClosedFormOnlyThroughTheirLayerCounts) {
    // h of a layered packing is d/2 + (pitch/N) sum_K (N - min(C_K, N)) with C_K its beads in
    // the lowest K layers, and h_cm0 the same sum with C_K = K n_b; so
    //   |h_packing - h_cm0| <= (pitch/N) sum_K |min(C_K, N) - min(K n_b, N)|,
    // the sum over the layers either needs. Checked for walls and cylinders of several sizes,
    // N = 4 layers' worth (2D: the paper's lattice gives 1.78 mm against Eq. 14's 1.80 mm).
    std::vector<Scenario> cases;
    for (double w : {4.0, 7.3, 13.0, 30.0}) cases.push_back(box3(w * kD, w * kD));
    cases.push_back(box3(13 * kD, 6 * kD));
    for (double radius : {2.0, 4.5, 8.0, 16.0}) cases.push_back(cylinder3(radius * kD));
    for (const Scenario& s : cases) {
        const Floor f = floor_of(s.box, 3);
        const double nb = beads_per_layer(f, kD);
        const auto n = static_cast<std::size_t>(std::round(4 * nb));
        const auto l = lattice_layers<3>(s);
        const double h = mean_height(lattice_packing<3>(s, n));
        const double h0 = resting_com_height(f, static_cast<double>(n), kD);
        double bound = 0.0;
        const double N = static_cast<double>(n);
        for (std::size_t K = 1; static_cast<double>(l.count_below(K - 1)) < N || (K - 1) * nb < N;
             ++K)
            bound +=
                std::abs(std::min(static_cast<double>(l.count_below(K)), N) - std::min(K * nb, N));
        bound *= kLayerPitch * kD / N;
        EXPECT_LE(std::abs(h - h0), bound * (1 + 1e-9) + 1e-15) << s.box.extent(0) / kD;
    }
}

TEST(ColumnLaw, Eq4) {
    // Eq. 4: 4/(3g) (A0 omega)^2 / X; A0 omega = 0.3 m/s, X = 0.05, g = 9.81 m/s^2:
    // 4 * 0.09 / (3 * 9.81 * 0.05) = 0.244648... m.
    EXPECT_NEAR(column_rise(0.3, 0.05, 9.81), 0.36 / 1.4715, 1e-15);
    // X = N(1 - eps) with n_b = 1 in 1D.
    EXPECT_NEAR(dissipation_parameter(20, beads_per_layer(Floor{FloorShape::column}, kD), 0.9975),
                0.05, 1e-12);
}

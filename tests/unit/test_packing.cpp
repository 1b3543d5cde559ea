// Packings (scenario/packing.hpp): the close packing in 1D, 2D and 3D (boxes with walls or
// periodic sides, cylinders, HCP and FCC), its play for ED, random sequential addition, and
// the capacity under a lid. Every packing is checked by brute force: no two beads overlap,
// every bead is inside the container, the bottom layer rests on the plate, the layers are
// where LatticeLayers says.
#include "vibrobed/core/error.hpp"
#include "vibrobed/observe/resting_height.hpp"
#include "vibrobed/scenario/initial_state.hpp"
#include "vibrobed/scenario/packing.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <map>

using namespace vibrobed;

namespace {

constexpr double kD = 1e-3;                          // bead diameter [m]
constexpr double kRowPitch = 0.86602540378443864676; // sqrt(3)/2
const double kLayerPitch = std::sqrt(2.0 / 3.0);     // close-packed layers

Scenario base(int dim, std::size_t n) {
    Scenario s;
    s.dim = dim;
    s.particles.count = n;
    s.particles.diameter = kD;
    s.contact = ContactSpec::linear(0.9, 0.95, 1e-5);
    return s;
}
Scenario box3(double w, double d, std::size_t n, SideBoundary sides = SideBoundary::walls,
              Stacking st = Stacking::hcp) {
    Scenario s = base(3, n);
    s.box.width = w;
    s.box.depth = d;
    s.box.sides = sides;
    s.particles.stacking = st;
    return s;
}
Scenario cylinder3(double radius, std::size_t n, Stacking st = Stacking::hcp) {
    Scenario s = base(3, n);
    s.box.shape = BoxShape::cylinder;
    s.box.radius = radius;
    s.particles.stacking = st;
    return s;
}

/// Separation r_i - r_j with the minimum image along periodic horizontal axes.
template <int Dim> Vec<Dim> separation(const Scenario& s, Vec<Dim> a, const Vec<Dim>& b) {
    Vec<Dim> d = a - b;
    for (int k = 0; k < Dim - 1; ++k)
        if (s.box.periodic_sides()) {
            const double L = s.box.extent(k);
            d[k] -= L * std::round(d[k] / L);
        }
    if (s.box.periodic_vertical()) d.z() -= s.box.height * std::round(d.z() / s.box.height);
    return d;
}

/// Smallest gap [m] between two beads, or between a bead and the walls, the plate or the lid
/// (negative: overlap), for beads of diameters d.
template <int Dim> double smallest_gap(const Scenario& s, const std::vector<Vec<Dim>>& r,
                                       const std::vector<double>& d) {
    double gap = 1e300;
    const Box& b = s.box;
    for (std::size_t i = 0; i < r.size(); ++i) {
        const double ri = 0.5 * d[i];
        if (b.has_plate()) gap = std::min(gap, r[i].z() - ri);
        if (b.has_lid()) gap = std::min(gap, b.height - ri - r[i].z());
        if constexpr (Dim == 3) {
            if (b.cylinder()) {
                const double rho = std::hypot(r[i][0] - b.axis(), r[i][1] - b.axis());
                gap = std::min(gap, b.radius - ri - rho);
            }
        }
        if (!b.cylinder() && !b.periodic_sides())
            for (int k = 0; k < Dim - 1; ++k)
                gap = std::min({gap, r[i][k] - ri, b.extent(k) - ri - r[i][k]});
        for (std::size_t j = i + 1; j < r.size(); ++j)
            gap = std::min(gap, norm(separation(s, r[i], r[j])) - 0.5 * (d[i] + d[j]));
    }
    return gap;
}

/// Beads per distinct height, bottom first.
template <int Dim> std::vector<std::size_t> per_height(const std::vector<Vec<Dim>>& r) {
    std::map<double, std::size_t> m;
    for (const auto& p : r) ++m[p.z()];
    std::vector<std::size_t> out;
    for (const auto& [z, c] : m) out.push_back(c);
    return out;
}

double mean_height(const auto& positions) {
    double h = 0.0;
    for (const auto& p : positions) h += p.z();
    return h / static_cast<double>(positions.size());
}

/// The packing's h_cm from its layer counts: h = bottom + (pitch/N) sum_{K>=1} (N - min(C_K, N)),
/// C_K the beads in the lowest K layers (each bead at height bottom + L pitch counts once for
/// every K <= L) - the identity behind the closed form of Eq. 14.
double layered_height(const LatticeLayers& l, std::size_t n) {
    double sum = 0.0;
    for (std::size_t K = 1; l.count_below(K) < n; ++K)
        sum += static_cast<double>(n - l.count_below(K));
    return l.bottom + l.pitch * sum / static_cast<double>(n);
}

/// Checks a 3D close packing of the scenario: count, no overlap, inside, bottom layer on the
/// plate, layers at bottom + k pitch holding LatticeLayers::count(k) beads (the last partial),
/// h_cm equal to the layer identity.
void check_lattice_3d(const Scenario& s, const PackingOptions& o = {}) {
    const std::size_t n = s.particles.count;
    const auto r = lattice_packing<3>(s, n, o);
    ASSERT_EQ(r.size(), n);
    const std::vector<double> d(n, kD);
    // With play every gap is at least about p d / 2 (the plate and wall gaps).
    EXPECT_GE(smallest_gap(s, r, d), o.play > 0.0 ? 0.4 * o.play * kD : -1e-12 * kD);
    const LatticeLayers l = lattice_layers<3>(s, o);
    const double a = kD * (1.0 + o.play);
    EXPECT_DOUBLE_EQ(l.bottom, 0.5 * a);
    if (!s.box.periodic_sides()) EXPECT_NEAR(l.pitch, kLayerPitch * a, 1e-15 * a);
    // Beads per height against the layer counts (in boxes narrower than about 2 d a layer
    // kind can be empty, like the 2D rows of a box narrower than 2 d).
    const auto counts = per_height(r);
    const std::size_t layers = l.layers_for(n);
    std::vector<std::size_t> expect;
    for (std::size_t k = 0; k < layers; ++k)
        if (l.count(k) > 0) expect.push_back(k + 1 < layers ? l.count(k) : n - l.count_below(k));
    EXPECT_EQ(counts, expect);
    // Every height is a layer height; the lowest rests on the plate (z = a/2).
    for (const auto& p : r) {
        const double k = (p.z() - l.bottom) / l.pitch;
        EXPECT_NEAR(k, std::round(k), 1e-9);
    }
    EXPECT_EQ(std::count_if(r.begin(), r.end(), [&](const Vec<3>& p) { return p.z() == 0.5 * a; }),
              static_cast<long>(std::min(n, l.count(0))));
    EXPECT_NEAR(mean_height(r), layered_height(l, n), 1e-12 * kD);
}

} // namespace

// ---------------------------------------------------------------------------------------
// 1D and 2D

TEST(Packing, ColumnOfTouchingBeads) {
    // z_k = d/2 + k d: every neighbour touches, the lowest the plate; h_cm = N d/2.
    Scenario s = base(1, 20);
    const auto st = build_initial_state<1>(s);
    ASSERT_EQ(st.size(), 20u);
    for (std::size_t k = 0; k < st.size(); ++k)
        EXPECT_DOUBLE_EQ(st.position[k].z(), 0.5 * kD + static_cast<double>(k) * kD);
    EXPECT_NEAR(smallest_gap(s, st.position, st.diameter), 0.0, 1e-15);
    EXPECT_NEAR(mean_height(st.position), 20 * kD / 2, 1e-15);
    EXPECT_NEAR(mean_height(st.position), resting_com_height(Floor{FloorShape::column}, 20, kD),
                1e-15);
    const auto l = lattice_layers<1>(s);
    EXPECT_EQ(l.period_counts, std::vector<std::size_t>{1});
    EXPECT_DOUBLE_EQ(l.pitch, kD);
}

TEST(Packing, ColumnWithPlayHasGaps) {
    Scenario s = base(1, 10);
    const PackingOptions ed{.play = ed_lattice_play};
    const auto r = lattice_packing<1>(s, 10, ed);
    const double gap = smallest_gap(s, r, std::vector<double>(10, kD));
    EXPECT_GT(gap, 0.4 * ed_lattice_play * kD);
    EXPECT_LT(gap, 0.6 * ed_lattice_play * kD); // the plate gap: a/2 - d/2 = play d/2
}

TEST(Packing, Lattice2DIsThePaperTriangularPacking) {
    // Rows at z = a/2 + k sqrt(3)/2 a of 13 and 12 beads between walls L = 13 d, left-aligned,
    // odd rows shifted by a/2: the positions of the lattice used for every 2D MD run so far.
    Scenario s = base(2, 50);
    s.box.width = 13 * kD;
    const auto r = lattice_packing<2>(s, 50);
    ASSERT_EQ(r.size(), 50u);
    std::size_t i = 0;
    for (std::size_t row = 0; i < 50; ++row)
        for (std::size_t c = 0; c < (row % 2 ? 12u : 13u) && i < 50; ++c, ++i) {
            // To 4 ulp: the expected value is computed here, in code compiled with other flags
            // than the library (a fused multiply-add may round it differently).
            EXPECT_DOUBLE_EQ(r[i][0],
                             0.5 * kD + (row % 2 ? 0.5 * kD : 0.0) + static_cast<double>(c) * kD);
            EXPECT_DOUBLE_EQ(r[i].z(), 0.5 * kD + static_cast<double>(row) * kRowPitch * kD);
        }
    const auto l = lattice_layers<2>(s);
    EXPECT_EQ(l.period_counts, (std::vector<std::size_t>{13, 12}));
    EXPECT_NEAR(mean_height(r), layered_height(l, 50), 1e-15);
}

TEST(Packing, Lattice2DWithPlayHasOneBeadFewerPerRowInACommensurateBox) {
    Scenario s = base(2, 50);
    s.box.width = 13 * kD;
    const PackingOptions ed{.play = ed_lattice_play};
    EXPECT_EQ(lattice_layers<2>(s, ed).period_counts, (std::vector<std::size_t>{12, 11}));
    const auto r = lattice_packing<2>(s, 50, ed);
    EXPECT_GT(smallest_gap(s, r, std::vector<double>(50, kD)), 0.4 * ed_lattice_play * kD);
    s.box.sides = SideBoundary::periodic;
    const auto rp = lattice_packing<2>(s, 50, ed);
    EXPECT_GT(smallest_gap(s, rp, std::vector<double>(50, kD)), 0.4 * ed_lattice_play * kD);
}

// ---------------------------------------------------------------------------------------
// 3D close packing

TEST(Packing, HexagonalLayersInBoxesWithWalls) {
    for (Stacking st : {Stacking::hcp, Stacking::fcc})
        for (double w : {1.0, 1.5, 2.0, 3.0, 5.0, 7.3, 10.0})
            for (double dpt : {1.0, 4.2, 10.0}) {
                SCOPED_TRACE(testing::Message()
                             << w << " x " << dpt << " fcc " << (st == Stacking::fcc));
                check_lattice_3d(box3(w * kD, dpt * kD, 400, SideBoundary::walls, st));
            }
}

TEST(Packing, HexagonalLayersWithPeriodicSides) {
    for (Stacking st : {Stacking::hcp, Stacking::fcc})
        for (double w : {1.0, 1.5, 2.0, 3.0, 6.0, 10.0})
            for (double dpt : {1.0, 2.5, 7.0, 10.0}) {
                SCOPED_TRACE(testing::Message()
                             << w << " x " << dpt << " fcc " << (st == Stacking::fcc));
                check_lattice_3d(box3(w * kD, dpt * kD, 300, SideBoundary::periodic, st));
            }
}

TEST(Packing, HexagonalLayersInCylinders) {
    for (Stacking st : {Stacking::hcp, Stacking::fcc})
        for (double radius : {0.5, 0.75, 1.0, 1.5, 2.3, 5.0, 8.0}) {
            SCOPED_TRACE(testing::Message()
                         << "R = " << radius << " d, fcc " << (st == Stacking::fcc));
            check_lattice_3d(cylinder3(radius * kD, 300, st));
        }
}

TEST(Packing, CommensuratePeriodicLayerIsTheRegularHexagonalLayer) {
    // W = 6 d, D = 4 (sqrt(3)/2) d: 4 rows of 6 beads at spacing d, layers sqrt(2/3) d apart,
    // every layer full: 24 = W D / (sqrt(3) d^2 / 2) = n_b.
    const Scenario s = box3(6 * kD, 4 * kRowPitch * kD, 120, SideBoundary::periodic);
    const auto l = lattice_layers<3>(s);
    EXPECT_EQ(l.period_counts, (std::vector<std::size_t>{24, 24}));
    EXPECT_NEAR(l.pitch, kLayerPitch * kD, 1e-12 * kD);
    EXPECT_NEAR(beads_per_layer(floor_of(s.box, 3), kD), 24.0, 1e-12);
    const auto r = lattice_packing<3>(s, 24);
    for (std::size_t i = 0; i < r.size(); ++i)
        for (std::size_t j = i + 1; j < r.size(); ++j)
            EXPECT_GE(norm(separation(s, r[i], r[j])), kD * (1 - 1e-12));
    // Each bead has six neighbours at distance d in its layer.
    for (std::size_t i = 0; i < r.size(); ++i) {
        int touching = 0;
        for (std::size_t j = 0; j < r.size(); ++j)
            touching += j != i && std::abs(norm(separation(s, r[i], r[j])) - kD) < 1e-12 * kD;
        EXPECT_EQ(touching, 6) << i;
    }
}

TEST(Packing, StackingsDifferInTheLayerAboveTheNext) {
    // HCP: layer 2 exactly above layer 0; FCC: layer 3 above layer 0, layer 2 elsewhere.
    for (Stacking st : {Stacking::hcp, Stacking::fcc}) {
        const Scenario s = box3(6 * kD, 4 * kRowPitch * kD, 96, SideBoundary::periodic, st);
        const auto r = lattice_packing<3>(s, 96);
        auto horizontal = [&](std::size_t layer) {
            std::vector<std::pair<double, double>> xy;
            for (std::size_t i = 24 * layer; i < 24 * (layer + 1); ++i)
                xy.emplace_back(r[i][0], r[i][1]);
            std::sort(xy.begin(), xy.end());
            return xy;
        };
        const auto l0 = horizontal(0), l2 = horizontal(2), l3 = horizontal(3);
        auto same = [](const auto& a, const auto& b) {
            for (std::size_t i = 0; i < a.size(); ++i)
                if (std::abs(a[i].first - b[i].first) > 1e-12 ||
                    std::abs(a[i].second - b[i].second) > 1e-12)
                    return false;
            return true;
        };
        EXPECT_EQ(same(l0, l2), st == Stacking::hcp);
        EXPECT_EQ(same(l0, l3), st == Stacking::fcc);
    }
}

TEST(Packing, EveryUpperBeadRestsOnTheLayerBelow) {
    // Walls and cylinders: the regular lattice, so each bead above the bottom touches at least
    // one bead of the layer below (distance exactly d).
    for (const Scenario& s : {box3(7.3 * kD, 4.2 * kD, 200),
                              box3(5 * kD, 5 * kD, 200, SideBoundary::walls, Stacking::fcc),
                              cylinder3(2.3 * kD, 200), cylinder3(4 * kD, 300, Stacking::fcc)}) {
        const auto r = lattice_packing<3>(s, s.particles.count);
        for (std::size_t i = 0; i < r.size(); ++i) {
            if (r[i].z() == 0.5 * kD) continue;
            bool supported = false;
            for (std::size_t j = 0; j < r.size() && !supported; ++j)
                supported = r[j].z() < r[i].z() && std::abs(norm(r[i] - r[j]) - kD) < 1e-12 * kD;
            EXPECT_TRUE(supported) << i;
        }
    }
}

TEST(Packing, DensestOrientationAndCentring) {
    // A box 3 d x 10 d holds more with the rows along the short side: 1 + floor(9 d / p) = 11
    // rows (p = sqrt(3)/2 d) of 3 and 2 beads, A = 6*3 + 5*2 = 28, and 11 rows in the hollows,
    // B = 6*2 + 5*3 = 27; along the long side only 3 rows (29) and 2 rows (19) fit. Either
    // way round.
    const std::vector<std::size_t> expect{28, 27};
    EXPECT_EQ(lattice_layers<3>(box3(3 * kD, 10 * kD, 1)).period_counts, expect);
    EXPECT_EQ(lattice_layers<3>(box3(10 * kD, 3 * kD, 1)).period_counts, expect);
    // A cylinder of radius 1.5 d: centres within 1 d of the axis; a site on the axis holds the
    // centre and its six neighbours (7), the layer above in the hollows holds 3.
    EXPECT_EQ(lattice_layers<3>(cylinder3(1.5 * kD, 1)).period_counts,
              (std::vector<std::size_t>{7, 3}));
    // Radius d: two beads side by side (bond midpoint on the axis) in every layer beat one on
    // the axis.
    EXPECT_EQ(lattice_layers<3>(cylinder3(1.0 * kD, 1)).period_counts,
              (std::vector<std::size_t>{2, 1}));
}

TEST(Packing, EdPlaySeparatesEveryContact) {
    const PackingOptions ed{.play = ed_lattice_play};
    check_lattice_3d(box3(10 * kD, 10 * kD, 300), ed);
    check_lattice_3d(box3(10 * kD, 10 * kD, 300, SideBoundary::periodic), ed);
    check_lattice_3d(cylinder3(5 * kD, 300), ed);
    // The MD lattice (no play) of the same box touches.
    const Scenario s = box3(10 * kD, 10 * kD, 300);
    EXPECT_NEAR(smallest_gap(s, lattice_packing<3>(s, 300), std::vector<double>(300, kD)), 0.0,
                1e-12 * kD);
}

TEST(Packing, LidCapacityIsEnforced) {
    // 3D box 5 d x 5 d with a lid at 3 d: layers at d/2, d/2 + 0.816 d, d/2 + 1.633 d, d/2 +
    // 2.449 d > 3 d - d/2: three layers.
    Scenario s = box3(5 * kD, 5 * kD, 1);
    s.box.top = TopBoundary::wall;
    s.box.height = 3 * kD;
    const auto l = lattice_layers<3>(s);
    const std::size_t cap = lattice_capacity(s);
    EXPECT_EQ(cap, l.count_below(3));
    s.particles.count = cap;
    const auto r = lattice_packing<3>(s, cap);
    EXPECT_GE(smallest_gap(s, r, std::vector<double>(cap, kD)), -1e-12 * kD);
    s.particles.count = cap + 1;
    EXPECT_THROW((void)build_initial_state<3>(s), InputError);
    // The same in a cylinder and in 1D.
    Scenario c = cylinder3(3 * kD, 1);
    c.box.top = TopBoundary::wall;
    c.box.height = 3 * kD;
    c.particles.count = lattice_capacity(c) + 1;
    EXPECT_THROW((void)build_initial_state<3>(c), InputError);
    try {
        (void)build_initial_state<3>(c);
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "particles.count");
    }
}

// ---------------------------------------------------------------------------------------
// Random sequential addition

template <int Dim> void check_random(Scenario s) {
    s.particles.initial = InitialPlacement::random;
    s.particles.polydispersity = 0.1;
    const auto a = build_initial_state<Dim>(s);
    const auto b = build_initial_state<Dim>(s);
    ASSERT_EQ(a.size(), s.particles.count);
    EXPECT_GE(smallest_gap(s, a.position, a.diameter), 0.0);
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.position[i], b.position[i]);
    if (s.box.open_top()) {
        // Inside the region random_height_factor dense heights high.
        const LatticeLayers l = lattice_layers<Dim>(s);
        const double top =
            s.particles.random_height_factor *
            (s.max_diameter() + static_cast<double>(l.layers_for(s.particles.count) - 1) * l.pitch);
        for (std::size_t i = 0; i < a.size(); ++i)
            EXPECT_LE(a.position[i].z() + 0.5 * a.diameter[i], top * (1 + 1e-12));
    }
    s.seed += 1;
    EXPECT_NE(build_initial_state<Dim>(s).position[0], a.position[0]);
}

TEST(Packing, RandomSequentialAddition) {
    check_random<1>(base(1, 30));
    Scenario s2 = base(2, 60);
    s2.box.width = 13 * kD;
    check_random<2>(s2);
    s2.box.sides = SideBoundary::periodic;
    check_random<2>(s2);
    check_random<3>(box3(6 * kD, 4 * kD, 200));
    check_random<3>(box3(6 * kD, 4 * kD, 200, SideBoundary::periodic));
    check_random<3>(cylinder3(3 * kD, 200));
    Scenario lid = cylinder3(3 * kD, 60);
    lid.box.top = TopBoundary::wall;
    lid.box.height = 6 * kD;
    check_random<3>(lid);
    Scenario gas = box3(8 * kD, 8 * kD, 100, SideBoundary::periodic);
    gas.box.bottom = BottomBoundary::periodic;
    gas.box.top = TopBoundary::periodic;
    gas.box.height = 8 * kD;
    check_random<3>(gas);
}

TEST(Packing, RandomPlacementThatCannotFitIsAnInputError) {
    Scenario s = cylinder3(1.0 * kD, 100);
    s.particles.initial = InitialPlacement::random;
    s.box.top = TopBoundary::wall;
    s.box.height = 2 * kD;
    try {
        (void)build_initial_state<3>(s);
        FAIL() << "100 beads in a cylinder 2 d wide and 2 d high";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "particles.count");
    }
}

TEST(Packing, AbabIsNeverLessDenseThanAbc) {
    // The reason HCP is the default: per layer, ABAB holds at least as many beads as ABC
    // between walls (the layer touching the walls is the fullest, and ABAB repeats it every
    // second layer, ABC every third) and in cylinders (ABAB uses the best two of the three
    // position sets, ABC all three); with periodic sides both fill every layer alike.
    auto mean = [](const LatticeLayers& l) {
        double m = 0.0;
        for (auto c : l.period_counts) m += static_cast<double>(c);
        return m / static_cast<double>(l.period_counts.size());
    };
    std::vector<std::pair<Scenario, Scenario>> cases;
    for (double w : {2.0, 3.0, 5.0, 7.3, 10.0, 13.0})
        for (double dpt : {2.5, 6.0, 13.0})
            cases.emplace_back(box3(w * kD, dpt * kD, 1),
                               box3(w * kD, dpt * kD, 1, SideBoundary::walls, Stacking::fcc));
    for (double radius : {1.0, 1.5, 2.0, 2.3, 3.0, 4.4, 7.5, 10.0})
        cases.emplace_back(cylinder3(radius * kD, 1), cylinder3(radius * kD, 1, Stacking::fcc));
    for (const auto& [hcp, fcc] : cases)
        EXPECT_GE(mean(lattice_layers<3>(hcp)), mean(lattice_layers<3>(fcc)))
            << hcp.box.extent(0) / kD << " x " << hcp.box.extent(1) / kD;
    const Scenario p = box3(7 * kD, 5 * kD, 1, SideBoundary::periodic);
    Scenario pf = p;
    pf.particles.stacking = Stacking::fcc;
    EXPECT_EQ(mean(lattice_layers<3>(p)), mean(lattice_layers<3>(pf)));
}

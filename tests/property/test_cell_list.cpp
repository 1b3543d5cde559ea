// Cell list against all pairs, with walls and periodic axes, in 2D and 3D.
#include "vibrobed/core/rng.hpp"
#include "vibrobed/md/cell_list.hpp"

#include <gtest/gtest.h>
#include <set>

using namespace vibrobed;

template <class T> class CellListTest : public ::testing::Test {};
template <int D> struct DimTag {
    static constexpr int value = D;
};
using Dims = ::testing::Types<DimTag<1>, DimTag<2>, DimTag<3>>;
TYPED_TEST_SUITE(CellListTest, Dims);

TYPED_TEST(CellListTest, MatchesBruteForce) {
    constexpr int Dim = TypeParam::value;
    for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
        for (bool periodic : {false, true}) {
            Rng rng(seed, RngStream::initial_positions);
            const std::size_t n = 300;
            const double L = 20e-3;
            PeriodicDomain<Dim> dom;
            for (int k = 0; k < Dim; ++k) {
                dom.periodic[k] = periodic && k < Dim - 1;
                dom.period[k] = L;
            }
            std::vector<Vec<Dim>> r(n);
            std::vector<double> d(n);
            for (std::size_t i = 0; i < n; ++i) {
                for (int k = 0; k < Dim; ++k) r[i][k] = rng.uniform(0.0, L);
                r[i].z() = rng.uniform(0.0, seed == 4 ? 0.5 : 10e-3); // seed 4: tall, sparse
                d[i] = rng.uniform(0.9e-3, 1.1e-3);
            }
            const double skin = 0.2e-3;
            CellList<Dim> cl;
            std::vector<NeighbourPair<Dim>> pairs;
            cl.find_pairs(r, d, skin, dom, pairs);
            std::set<std::pair<std::uint32_t, std::uint32_t>> got, want;
            for (const auto& p : pairs) {
                EXPECT_LT(p.i, p.j);
                got.insert({p.i, p.j});
                Vec<Dim> dr = r[p.i] - r[p.j] + p.shift;
                EXPECT_LT(norm(dr), 0.5 * (d[p.i] + d[p.j]) + skin);
            }
            for (std::size_t i = 0; i < n; ++i)
                for (std::size_t j = i + 1; j < n; ++j) {
                    Vec<Dim> dr = r[i] - r[j];
                    for (int k = 0; k < Dim; ++k)
                        if (dom.periodic[k]) dr[k] -= L * std::round(dr[k] / L);
                    if (norm(dr) < 0.5 * (d[i] + d[j]) + skin)
                        want.insert({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
                }
            EXPECT_EQ(got, want) << "seed " << seed << " periodic " << periodic;
            EXPECT_EQ(got.size(), pairs.size()) << "duplicates";
        }
    }
}

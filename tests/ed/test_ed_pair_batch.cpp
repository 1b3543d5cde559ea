// The four-at-a-time pair search (ed/pair_batch.hpp) and the culled pair time
// (pair_collision_time_within, ed/kinematics.hpp) against the one-by-one scan they replace.
#include "vibrobed/ed/ed_engine.hpp"
#include "vibrobed/ed/kinematics.hpp"
#include "vibrobed/ed/pair_batch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace vibrobed::ed {
namespace {

/// The one-by-one scan: bead j flown to t, pair_collision_time, strict "earlier", first
/// in order on ties; the periodic last partner gets never where it still touches.
template <int Dim>
std::pair<double, std::int32_t>
scalar_best(const std::vector<EdBead<Dim>>& beads, const std::vector<std::int32_t>& order,
            const std::vector<bool>& last, double t, const Vec<Dim>& ri, const Vec<Dim>& vi,
            double radius_i, double g, double best_time) {
    std::int32_t best_j = -1;
    for (std::size_t m = 0; m < order.size(); ++m) {
        const auto& bj = beads[static_cast<std::size_t>(order[m])];
        const double tau = t - bj.t;
        const Vec<Dim> rj = flight_position(bj.pos, bj.vel, g, tau);
        const Vec<Dim> vj = flight_velocity(bj.vel, g, tau);
        const Vec<Dim> dr = ri - rj;
        const Vec<Dim> dv = vi - vj;
        const double sigma = radius_i + bj.radius;
        const double tp = last[m] && norm2(dr) <= sigma * sigma * (1.0 + 1e-6)
                              ? never
                              : pair_collision_time(dr, dv, sigma);
        if (t + tp < best_time) {
            best_time = t + tp;
            best_j = order[m];
        }
    }
    return {best_time, best_j};
}

/// Adds `order` to the batch, by add() or (with_cells) as cell slots of zero to four
/// beads, -1 padded, with the beads `self` and `skipped` (both to be left out by add_cell)
/// mixed in now and then.
template <int Dim>
void add_all(PairBatch<Dim, EdBead<Dim>>& batch, const std::vector<std::int32_t>& order,
             bool with_cells, std::int32_t self, std::int32_t skipped, std::mt19937_64& rng) {
    if (!with_cells) {
        for (const std::int32_t j : order) batch.add(j);
        return;
    }
    std::uniform_int_distribution<int> fill(0, kCellSlots);
    std::size_t m = 0;
    while (m < order.size()) {
        CellSlots cell;
        const int k = fill(rng);
        int used = 0;
        if (k > 0 && rng() % 3 == 0) cell.bead[static_cast<std::size_t>(used++)] = self;
        while (used < k && m < order.size()) {
            if (used < k - 1 && rng() % 5 == 0) cell.bead[static_cast<std::size_t>(used++)] = skipped;
            cell.bead[static_cast<std::size_t>(used++)] = order[m++];
        }
        batch.add_cell(cell, self, skipped);
        if (used == kCellSlots && m < order.size() && rng() % 2 == 0) batch.add(order[m++]);
    }
}

template <int Dim> void compare_with_scalar(double g, unsigned seed, int max_candidates = 11) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_int_distribution<int> count(0, max_candidates);
    int found = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        const double t = 10.0 + 0.01 * u(rng);
        const double radius_i = 0.5e-3 * (1.0 + 0.2 * u(rng));
        Vec<Dim> ri;
        Vec<Dim> vi;
        for (int k = 0; k < Dim; ++k) {
            ri[k] = 1e-3 * u(rng);
            vi[k] = 0.3 * u(rng);
        }
        const int n = count(rng);
        // Bead n is bead i itself and bead n + 1 one that would hit it now (a last partner
        // still touching); add_cell leaves both out.
        std::vector<EdBead<Dim>> beads(static_cast<std::size_t>(n) + 2);
        beads[static_cast<std::size_t>(n)].pos = ri;
        beads[static_cast<std::size_t>(n)].vel = vi;
        beads[static_cast<std::size_t>(n)].t = t;
        beads[static_cast<std::size_t>(n)].radius = radius_i;
        std::vector<std::int32_t> order;
        std::vector<bool> last;
        for (int j = 0; j < n; ++j) {
            auto& b = beads[static_cast<std::size_t>(j)];
            b.radius = 0.5e-3 * (1.0 + 0.2 * u(rng));
            b.t = t - 1e-3 * (1.0 + u(rng));
            for (int k = 0; k < Dim; ++k) {
                b.pos[k] = 2.5e-3 * u(rng);
                b.vel[k] = 0.3 * u(rng);
            }
            order.push_back(j);
            last.push_back(trial % 7 == 0 && j == 0);
        }
        // Now and then two equal candidates (a tie), a bead touching i and approaching
        // (time 0), and a touching last partner (never).
        auto touch = [&](EdBead<Dim>& b) {
            b.t = t;
            b.pos = ri;
            b.pos[0] += radius_i + b.radius - 1e-12;
            b.vel = vi;
            b.vel[0] -= 0.1;
        };
        touch(beads[static_cast<std::size_t>(n) + 1]);
        if (n >= 2 && trial % 5 == 0) beads[1] = beads[0];
        if (n >= 1 && trial % 11 == 0) touch(beads[static_cast<std::size_t>(n - 1)]);
        if (n >= 1 && trial % 7 == 0) touch(beads[0]);
        // A best event known before the search: none, or one at a random time.
        const double before = trial % 3 == 0 ? never : t + 4e-3 * (1.0 + u(rng));
        const auto [want_time, want_j] =
            scalar_best<Dim>(beads, order, last, t, ri, vi, radius_i, g, before);
        PairBatch<Dim, EdBead<Dim>> batch(beads.data(), t, ri, vi, radius_i, g, before,
                                          n >= 1 && last[0] ? 0 : -1);
        add_all<Dim>(batch, order, trial % 2 == 1, n, n + 1, rng);
        batch.finish();
        ASSERT_EQ(batch.best_j(), want_j) << "trial " << trial;
        if (want_j >= 0) {
            ++found;
            // The same quadratic; the last bits may differ by fused multiply-adds.
            ASSERT_NEAR(batch.best_time(), want_time, 1e-12 * (want_time - t) + 4e-15)
                << "trial " << trial;
        } else {
            ASSERT_EQ(batch.best_time(), before);
        }
    }
    EXPECT_GT(found, 2000); // the comparison is not vacuous
}

TEST(PairBatch, SameBestPartnerAsOneByOneDisksNoGravity) { compare_with_scalar<2>(0.0, 1); }
TEST(PairBatch, SameBestPartnerAsOneByOneDisksGravity) { compare_with_scalar<2>(9.81, 2); }
TEST(PairBatch, SameBestPartnerAsOneByOneSpheres) { compare_with_scalar<3>(9.81, 3); }
// More candidates than the batch holds at once (a crowded overflow row).
TEST(PairBatch, SameBestPartnerWithManyCandidates) { compare_with_scalar<2>(9.81, 4, 300); }

TEST(PairBatch, TiesGoToTheFirstInScanOrder) {
    // Four identical beads approaching head-on, one group plus one: the first wins, and a
    // later group with an equal time does not replace it.
    std::vector<EdBead<2>> beads(6);
    for (auto& b : beads) {
        b.pos = Vec<2>{{3e-3, 0.0}};
        b.vel = Vec<2>{{-1.0, 0.0}};
        b.radius = 0.5e-3;
    }
    const Vec<2> ri{{0.0, 0.0}};
    const Vec<2> vi{{0.0, 0.0}};
    PairBatch<2, EdBead<2>> batch(beads.data(), 0.0, ri, vi, 0.5e-3, 0.0, never);
    for (std::int32_t j : {3, 1, 4, 0, 5, 2}) batch.add(j);
    batch.finish();
    EXPECT_EQ(batch.best_j(), 3);
    EXPECT_DOUBLE_EQ(batch.best_time(), 2e-3);
}

TEST(PairBatch, NothingBeatsAnEarlierKnownEvent) {
    std::vector<EdBead<2>> beads(1);
    beads[0].pos = Vec<2>{{3e-3, 0.0}};
    beads[0].vel = Vec<2>{{-1.0, 0.0}};
    beads[0].radius = 0.5e-3;
    PairBatch<2, EdBead<2>> batch(beads.data(), 0.0, Vec<2>{}, Vec<2>{}, 0.5e-3, 0.0, 1e-3);
    batch.add(0);
    batch.finish();
    EXPECT_EQ(batch.best_j(), -1);
    EXPECT_EQ(batch.best_time(), 1e-3);
}

TEST(PairTimeWithin, RejectsOnlyWhatCannotBeatTheHorizon) {
    // Returns exactly pair_collision_time or never, and never only where t + tau would not
    // have been earlier than t + h.
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int rejected = 0;
    int kept = 0;
    for (int trial = 0; trial < 400000; ++trial) {
        const Vec<2> dr{{2e-3 * u(rng), 2e-3 * u(rng)}};
        const Vec<2> dv{{u(rng), u(rng)}};
        const double sigma = 1e-3;
        // As in the engine: the best event so far at `best`, the horizon best - t.
        const double t = 5.0 + u(rng);
        const double best = trial % 4 == 0 ? never : t + 2e-3 * (1.0 + u(rng));
        const double full = pair_collision_time(dr, dv, sigma);
        const double within = pair_collision_time_within(dr, dv, sigma, best - t);
        if (within == full) {
            if (full != never) ++kept;
            continue;
        }
        ASSERT_EQ(within, never) << trial;
        ASSERT_FALSE(t + full < best) << trial;
        ++rejected;
    }
    EXPECT_GT(rejected, 10000);
    EXPECT_GT(kept, 10000);
}

} // namespace
} // namespace vibrobed::ed

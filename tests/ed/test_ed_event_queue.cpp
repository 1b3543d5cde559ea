// Event queue (ed/event_queue.hpp) against a plain reference, the minimum of a std::vector
// (issue 3, acceptance test (f); cf. DynamO event_sorters_test.cpp).
#include "vibrobed/core/rng.hpp"
#include "vibrobed/ed/event_queue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace vibrobed::ed {
namespace {

/// Reference: the minimum of every (time, index) pair.
std::pair<double, std::size_t> reference_min(const std::vector<double>& keys) {
    // The smallest key, ties to the smallest index (a linear scan; strict < keeps the first).
    std::pair<double, std::size_t> best{keys.front(), 0};
    for (std::size_t i = 1; i < keys.size(); ++i)
        if (keys[i] < best.first) best = {keys[i], i};
    return best;
}

TEST(EventQueue, EmptyAndSingle) {
    EventQueue q0(0);
    EXPECT_EQ(q0.size(), 0u);
    EXPECT_EQ(q0.top_time(), std::numeric_limits<double>::infinity());
    EventQueue q1(1);
    EXPECT_EQ(q1.top_time(), std::numeric_limits<double>::infinity());
    q1.update(0, 2.5);
    EXPECT_EQ(q1.top(), 0u);
    EXPECT_EQ(q1.top_time(), 2.5);
}

/// The random-update check against the sorted reference, for one of the queue's two
/// implementations of update() (the build's and the portable one).
template <class Update> void check_random_updates(Update update) {
    Rng rng(7, RngStream::initial_positions);
    for (std::size_t n : {1u, 2u, 3u, 5u, 17u, 64u, 100u, 1000u}) {
        EventQueue q(n);
        std::vector<double> keys(n, std::numeric_limits<double>::infinity());
        double now = 0.0;
        for (int step = 0; step < 20000; ++step) {
            const double u = rng.uniform();
            if (u < 0.45) {
                // The engine's pattern: pop the minimum, reschedule it later.
                const auto [t, i] = reference_min(keys);
                ASSERT_EQ(q.top(), i);
                ASSERT_EQ(q.top_time(), t);
                if (t != std::numeric_limits<double>::infinity()) now = t;
                const double nt = now + rng.uniform();
                update(q, i, nt);
                keys[i] = nt;
            } else {
                // Arbitrary key changes, ties (coarse times) and +infinity included.
                const auto i = static_cast<std::size_t>(rng.uniform() * static_cast<double>(n));
                double nt = now + std::floor(rng.uniform() * 8.0) * 0.125;
                if (rng.uniform() < 0.05) nt = std::numeric_limits<double>::infinity();
                update(q, i, nt);
                keys[i] = nt;
            }
            const auto [t, i] = reference_min(keys);
            ASSERT_EQ(q.top_time(), t) << "n=" << n << " step=" << step;
            if (t != std::numeric_limits<double>::infinity()) {
                // Ties go to the smallest index, like the sorted reference.
                ASSERT_EQ(q.top(), i) << "n=" << n << " step=" << step;
            }
            ASSERT_EQ(q.time(i), keys[i]);
        }
    }
}

TEST(EventQueue, MatchesSortedVectorUnderRandomUpdates) {
    check_random_updates([](EventQueue& q, std::size_t i, double t) { q.update(i, t); });
}

TEST(EventQueue, PortableUpdateMatchesSortedVectorUnderRandomUpdates) {
    // The plain C++ update() of builds without SSE4.1, tested in every build.
    check_random_updates([](EventQueue& q, std::size_t i, double t) { q.update_portable(i, t); });
}

TEST(EventQueue, BothUpdatesGiveTheSameQueue) {
    // In lockstep under the engine's pattern and arbitrary changes with ties: the same
    // winner, time and guess at the next bead after every step.
    Rng rng(11, RngStream::initial_positions);
    for (std::size_t n : {2u, 4u, 5u, 16u, 17u, 257u, 5000u}) {
        EventQueue a(n), b(n);
        double now = 0.0;
        for (int step = 0; step < 20000; ++step) {
            std::size_t i = a.top();
            double nt = now + rng.uniform();
            if (rng.uniform() < 0.5) {
                i = static_cast<std::size_t>(rng.uniform() * static_cast<double>(n));
                nt = now + std::floor(rng.uniform() * 4.0) * 0.25;
                if (rng.uniform() < 0.05) nt = std::numeric_limits<double>::infinity();
            } else if (a.top_time() != std::numeric_limits<double>::infinity()) {
                now = a.top_time();
            }
            a.update(i, nt);
            b.update_portable(i, nt);
            ASSERT_EQ(a.top(), b.top()) << "n=" << n << " step=" << step;
            ASSERT_EQ(a.top_time(), b.top_time()) << "n=" << n << " step=" << step;
            ASSERT_EQ(a.likely_next(), b.likely_next()) << "n=" << n << " step=" << step;
        }
        for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(a.time(k), b.time(k));
    }
}

TEST(EventQueue, LikelyNextIsTheEarliestOutsideTheWinnersSubtree) {
    // likely_next() is the earliest bead outside the subtree of the root's winner at depth
    // kGuessLevels: the exact second-earliest for trees of at most 4^kGuessLevels leaves.
    EXPECT_EQ(EventQueue(0).likely_next(), 0u);
    EXPECT_EQ(EventQueue(1).likely_next(), 1u);
    {
        EventQueue q(5);
        q.update(3, 1.0);
        EXPECT_EQ(q.likely_next(), 5u) << "every other time is +infinity";
    }
    Rng rng(11, RngStream::initial_positions);
    for (std::size_t n : {2u, 3u, 4u, 5u, 16u, 17u, 64u, 65u, 300u, 5000u}) {
        std::size_t leaves = 1, depth = 0;
        while (leaves < n) {
            leaves *= 4;
            ++depth;
        }
        std::size_t subtree = leaves;
        for (std::size_t k = 0; k < std::min<std::size_t>(depth, EventQueue::kGuessLevels); ++k)
            subtree /= 4;
        EventQueue q(n);
        std::vector<double> keys(n);
        for (std::size_t i = 0; i < n; ++i) q.update(i, keys[i] = rng.uniform());
        for (int step = 0; step < 2000; ++step) {
            const auto [t, w] = reference_min(keys);
            double best = std::numeric_limits<double>::infinity();
            std::size_t expect = n, second = n;
            double second_t = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < n; ++i) {
                if (i == w) continue;
                if (keys[i] < second_t) {
                    second_t = keys[i];
                    second = i;
                }
                if (i / subtree != w / subtree && keys[i] < best) {
                    best = keys[i];
                    expect = i;
                }
            }
            ASSERT_EQ(q.likely_next(), expect) << "n=" << n << " step=" << step;
            if (depth <= static_cast<std::size_t>(EventQueue::kGuessLevels)) {
                ASSERT_EQ(q.likely_next(), second) << "n=" << n;
            }
            // The engine's pattern: the winner is rescheduled later.
            keys[w] = t + rng.uniform();
            q.update(w, keys[w]);
        }
    }
}

TEST(EventQueue, EventsDoNotStraddleCacheLines) {
    static_assert(sizeof(Event) == 32 && alignof(Event) == 32);
    std::vector<Event> v(5);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % 32, 0u);
}

} // namespace
} // namespace vibrobed::ed

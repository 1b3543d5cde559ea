#pragma once
// The common engine interface is a concept, not a base class (docs/ARCHITECTURE.md).
#include "vibrobed/observe/snapshot.hpp"

#include <concepts>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace vibrobed {

/// Collisions counted by an engine since it started. In MD a collision is the start of a
/// contact (overlap turning positive); in ED it is a collision event.
struct CollisionCounts {
    std::uint64_t pair = 0;  ///< bead-bead
    std::uint64_t wall = 0;  ///< bead-side wall or bead-lid
    std::uint64_t plate = 0; ///< bead-plate
    [[nodiscard]] std::uint64_t total() const { return pair + wall + plate; }
    /// Collisions per bead: each pair collision counts for both beads.
    [[nodiscard]] std::uint64_t bead_collisions() const { return 2 * pair + wall + plate; }
    friend CollisionCounts operator-(CollisionCounts a, const CollisionCounts& b) {
        return {a.pair - b.pair, a.wall - b.wall, a.plate - b.plate};
    }
    /// The fields for checkpoints (io/checkpoint.hpp).
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("pair", s.pair);
        f("wall", s.wall);
        f("plate", s.plate);
    }
};

/// Running diagnostics of an engine (cumulative since construction).
struct EngineStats {
    CollisionCounts collisions;
    /// Largest penetration seen [m] (MD), or the largest round-off overlap (ED).
    double max_overlap = 0.0;
    /// Engine-specific counters, in a fixed order (e.g. events by type, TC firings).
    std::vector<std::pair<std::string, double>> extra;
    /// Physics warnings raised while running.
    std::vector<std::string> warnings;
};

template <class E>
concept Engine = requires(E e, const E ce, double t) {
    { E::dim } -> std::convertible_to<int>;
    e.advance_to(t);
    { ce.time() } -> std::convertible_to<double>;
    { ce.snapshot() } -> std::same_as<Snapshot<E::dim>>;
    { ce.stats() } -> std::convertible_to<EngineStats>;
};

} // namespace vibrobed

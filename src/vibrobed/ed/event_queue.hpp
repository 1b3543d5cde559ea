#pragma once
// Events and the priority queue of the event-driven engine (Lubachevsky, J. Comput. Phys.
// 94, 255 (1991); paper II.B: "store the event times in an ordered heap tree").
//
// Every bead owns exactly one entry, the earliest event predicted for it, so the queue has
// a fixed size N and "schedule" is "change the key of leaf i". It is a complete 4-ary
// tournament tree: leaf i holds bead i's event time, every inner node the earliest of its
// four children (time and index), the root the bead with the earliest event. Changing a key
// recomputes the nodes above the leaf (at most log4(N), fewer when the winner stops
// changing); reading the minimum is O(1). There are no data-dependent swaps as in a
// binary heap, and the four children of a node are adjacent in memory and share one 64-byte
// cache line (the storage is 64-byte aligned and shifted by three nodes); four children
// halve the levels of the binary tree for fewer instructions per update (measurements in
// docs/ed.md).
// Ties are broken towards the smaller bead index, so the order is deterministic.
#include "vibrobed/core/assert.hpp"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <new>
#include <utility>
#include <vector>
#if defined(__SSE4_1__)
#include <immintrin.h>
#endif

namespace vibrobed::ed {

/// What an event is. Sampling is not an event kind: advance_to(t) stops the event loop at
/// t and snapshots are computed by free flight, which leaves the event sequence untouched.
enum class EventKind : std::uint8_t {
    Pair,    ///< bead i hits bead j
    Wall,    ///< bead i hits a side wall or the lid (j = face index)
    Plate,   ///< bead i hits the moving plate
    Cell,    ///< bead i's centre leaves its cell (j = face index)
    Recheck, ///< nothing found up to the search horizon: predict bead i again
    None,    ///< nothing will ever happen
};

/// Allocator of storage aligned to `Align` bytes (cache lines).
template <class T, std::size_t Align> struct AlignedAllocator {
    using value_type = T;
    template <class U> struct rebind {
        using other = AlignedAllocator<U, Align>;
    };
    AlignedAllocator() = default;
    template <class U> AlignedAllocator(const AlignedAllocator<U, Align>&) noexcept {}
    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{Align}));
    }
    void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{Align}); }
    friend bool operator==(const AlignedAllocator&, const AlignedAllocator&) { return true; }
};

/// One predicted event of bead i. stamp_j is bead j's collision counter when the event was
/// predicted; the event is stale (bead j has changed course since) when they differ. Bead
/// i's own stamp is not needed: a bead's entry is replaced whenever its course changes.
/// 32 bytes, aligned so that no event straddles two cache lines.
struct alignas(32) Event {
    double time = std::numeric_limits<double>::infinity(); ///< event time [s]
    EventKind kind = EventKind::None;
    std::int32_t i = -1;
    std::int32_t j = -1;
    std::uint64_t stamp_j = 0;
    /// The fields for checkpoints (io/checkpoint.hpp).
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("time", s.time);
        f("kind", s.kind);
        f("i", s.i);
        f("j", s.j);
        f("stamp_j", s.stamp_j);
    }
};

/// A bead's two predicted events: its best interaction (pair, wall, lid, plate or Recheck)
/// and its next cell crossing; its queue entry is the earlier of the two. Both are read
/// for every event the bead takes part in, so they share one 64-byte cache line.
struct alignas(64) BeadEvents {
    Event inter; ///< best pair/wall/plate/recheck event
    Event cross; ///< next cell crossing (kind Cell, j = face)
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("inter", s.inter);
        f("cross", s.cross);
    }
};
static_assert(sizeof(BeadEvents) == 64, "a bead's events are one cache line");

/// Indexed min-priority queue of one time [s] per bead (a 4-ary tournament tree).
class EventQueue {
  public:
    EventQueue() = default;
    /// n beads, every key +infinity.
    explicit EventQueue(std::size_t n) { reset(n); }

    void reset(std::size_t n) {
        n_ = n;
        std::size_t leaves = 1;
        while (leaves < n) leaves *= 4;
        // Node p's children are 4p+1 .. 4p+4 (root 0); the leaves are the last level.
        // Node p is stored at tree_[p + kShift], so the children of p start at
        // tree_[4 (p + 1)], a multiple of four nodes (64 bytes) from the aligned start.
        first_leaf_ = (leaves - 1) / 3;
        // Unused leaves hold the sentinel index n with key +infinity.
        tree_.assign(kShift + first_leaf_ + leaves,
                     Node{std::numeric_limits<double>::infinity(), static_cast<std::uint32_t>(n)});
        for (std::size_t i = 0; i < n; ++i)
            node(first_leaf_ + i).index = static_cast<std::uint32_t>(i);
        for (std::size_t p = first_leaf_; p-- > 0;) node(p) = winner(p);
    }

    [[nodiscard]] std::size_t size() const { return n_; }
    /// Bead with the earliest time (the smallest index among equal times); size() if empty
    /// or if every time is +infinity and n is 0.
    [[nodiscard]] std::size_t top() const { return n_ ? node(0).index : 0; }
    /// Earliest time [s] (+infinity if none).
    [[nodiscard]] double top_time() const {
        return n_ ? node(0).time : std::numeric_limits<double>::infinity();
    }
    /// Bead i's time [s].
    [[nodiscard]] double time(std::size_t i) const { return node(first_leaf_ + i).time; }

    /// Sets bead i's time [s] and restores the tree above its leaf: O(log4 N), stopping
    /// early once a node's winner is unchanged and is not bead i.
    ///
    /// Going up, w is the new winner of the node just left. At a node whose winner was
    /// bead i, the winner is recomputed from the four children, unless w is bead i with a
    /// time no later than before (then it still wins). At a node won by another bead,
    /// only that winner and w compete (its other children are unchanged and lost to it
    /// before), so no sibling is read; if w loses, nothing above changes. The tree is
    /// the same, node for node, as if every node on the path were recomputed.
    void update(std::size_t i, double t) {
#if defined(__SSE4_1__)
        update_blend(i, t);
#else
        update_portable(i, t);
#endif
    }

    /// update() in plain C++: what builds without SSE4.1 use; the same tree, node for node.
    void update_portable(std::size_t i, double t) {
        VIBROBED_ASSERT(i < n_, "event queue index out of range");
        const auto idx = static_cast<std::uint32_t>(i);
        std::size_t p = first_leaf_ + i;
        Node w{t, idx};
        node(p) = w;
        while (p > 0) {
            p = (p - 1) >> 2;
            Node& cur = node(p);
            if (cur.index == idx) {
                if (w.index == idx && !(cur.time < w.time)) cur.time = w.time;
                else cur = winner(p);
            } else if (w.time < cur.time || (w.time == cur.time && w.index < cur.index)) {
                cur = w;
            } else {
                break;
            }
            w = cur;
        }
    }

#if defined(__SSE4_1__)
    /// update() with the new winner carried in a register (time in the low lane, index in
    /// the high lane) and the recomputation by blends: from level to level the chain is
    /// compares and blends, with no stored node reloaded and no branch on which child wins
    /// (the siblings' loads do not depend on it). 9-15% faster than update_portable() on
    /// the queue alone, 3-5% on the engine (docs/ed.md, "Tenth pass").
    void update_blend(std::size_t i, double t) {
        VIBROBED_ASSERT(i < n_, "event queue index out of range");
        const auto idx = static_cast<std::uint32_t>(i);
        std::size_t p = first_leaf_ + i;
        __m128d w = make(t, idx);
        store(node(p), w);
        while (p > 0) {
            const std::size_t k = (p - 1) & 3;
            p = (p - 1) >> 2;
            Node& cur = node(p);
            const double wt = _mm_cvtsd_f64(w);
            if (cur.index == idx) {
                if (index_of(w) == idx && !(cur.time < wt)) cur.time = wt;
                else {
                    w = winner(p, k, w);
                    store(cur, w);
                }
            } else if (wt < cur.time || (wt == cur.time && index_of(w) < cur.index)) {
                store(cur, w);
            } else {
                break;
            }
        }
    }
#endif

    /// A guess at the bead of the event after the earliest, for prefetching its memory:
    /// the earliest of the children that lost to the root's winner on the top kGuessLevels
    /// levels of its path, i.e. the earliest bead outside the winner's subtree at depth
    /// kGuessLevels (1/16 of the leaves). It is the true second-earliest unless that one
    /// lies in the same subtree (probability about 1/16 for random times); size() when every
    /// other bead's time is +infinity. Reads two cache lines near the root, which stay in
    /// L1. Without side effects: the trajectory does not depend on it.
    [[nodiscard]] std::size_t likely_next() const {
        if (n_ < 2) return n_;
        const std::uint32_t w = node(0).index;
        Node best{std::numeric_limits<double>::infinity(), static_cast<std::uint32_t>(n_)};
        std::size_t p = 0;
        for (int level = 0; level < kGuessLevels && p < first_leaf_; ++level) {
            const Node* c = &tree_[4 * p + 1 + kShift];
            std::size_t next = 0;
            for (std::size_t k = 0; k < 4; ++k) {
                // Selects rather than branches: which child won is not predictable.
                const bool won = c[k].index == w;
                next = won ? 4 * p + 1 + k : next;
                best = !won && c[k].time < best.time ? c[k] : best;
            }
            p = next;
        }
        return best.index;
    }
    /// Levels of the winner's path that likely_next() reads.
    static constexpr int kGuessLevels = 2;
    /// The tree's storage: address and size [bytes].
    [[nodiscard]] std::pair<const void*, std::size_t> storage() const {
        return {tree_.data(), tree_.size() * sizeof(Node)};
    }
    /// Address of bead i's leaf (for prefetching).
    [[nodiscard]] const void* leaf_address(std::size_t i) const { return &node(first_leaf_ + i); }

  private:
    /// Keys are stored in the nodes, so a comparison reads adjacent nodes and no
    /// indirection.
    struct Node {
        double time;
        std::uint32_t index;
    };
    /// Earliest of the four children of `node`; ties go to the leftmost (children are in
    /// index order and the sentinel index n is the largest). The pairwise tournament picks
    /// the child by index arithmetic, so the compiler can avoid branches.
    [[nodiscard]] Node winner(std::size_t p) const {
        const Node* c = &tree_[4 * p + 1 + kShift];
        const std::size_t a = c[1].time < c[0].time ? 1 : 0;
        const std::size_t b = c[3].time < c[2].time ? 3 : 2;
        return c[c[b].time < c[a].time ? b : a];
    }

#if defined(__SSE4_1__)
    // A node in a register: the time in the low lane, the index (zero-extended) in the high.
    static __m128d make(double t, std::uint32_t index) {
        return _mm_castsi128_pd(
            _mm_set_epi64x(static_cast<long long>(index), std::bit_cast<long long>(t)));
    }
    static __m128d load(const Node& n) { return _mm_load_pd(reinterpret_cast<const double*>(&n)); }
    static void store(Node& n, __m128d v) { _mm_store_pd(reinterpret_cast<double*>(&n), v); }
    static std::uint32_t index_of(__m128d v) {
        return static_cast<std::uint32_t>(_mm_extract_epi32(_mm_castpd_si128(v), 2));
    }
    /// b if b's time is earlier than a's, else a (ties to a, the left one).
    static __m128d earlier(__m128d a, __m128d b) {
        return _mm_blendv_pd(a, b, _mm_cmplt_pd(_mm_movedup_pd(b), _mm_movedup_pd(a)));
    }
    /// Earliest of the four children of node p, child k being w (not read from memory);
    /// the same node as winner(p) once w is stored in child k.
    [[nodiscard]] __m128d winner(std::size_t p, std::size_t k, __m128d w) const {
        const Node* c = &tree_[4 * p + 1 + kShift];
        alignas(16) static constexpr std::int64_t kSlot[4][4][2] = {
            {{-1, -1}, {0, 0}, {0, 0}, {0, 0}},
            {{0, 0}, {-1, -1}, {0, 0}, {0, 0}},
            {{0, 0}, {0, 0}, {-1, -1}, {0, 0}},
            {{0, 0}, {0, 0}, {0, 0}, {-1, -1}}};
        const auto slot = [&](std::size_t m) {
            const __m128d mask = _mm_load_pd(reinterpret_cast<const double*>(kSlot[k][m]));
            return _mm_blendv_pd(load(c[m]), w, mask);
        };
        return earlier(earlier(slot(0), slot(1)), earlier(slot(2), slot(3)));
    }
#endif

    static constexpr std::size_t kShift = 3;
    [[nodiscard]] Node& node(std::size_t p) { return tree_[p + kShift]; }
    [[nodiscard]] const Node& node(std::size_t p) const { return tree_[p + kShift]; }

    std::size_t n_ = 0;
    std::size_t first_leaf_ = 0;
    std::vector<Node, AlignedAllocator<Node, 64>> tree_;
};

} // namespace vibrobed::ed

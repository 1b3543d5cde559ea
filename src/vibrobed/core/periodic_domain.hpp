#pragma once
// PeriodicDomain<Dim>: the one place that knows periodic boundaries. Wrapping a position into
// the primary cell, the minimum image of a separation, and the loop over the 3^Dim cells
// around a cell of a regular grid (with the image shift of each neighbour across a periodic
// face) are written here once and used by the MD cell list, the ED engine and the packing
// builders.
#include "vibrobed/core/vec.hpp"

#include <array>
#include <cmath>
#include <cstdint>

namespace vibrobed {

template <int Dim> struct PeriodicDomain {
    /// Whether axis k is periodic.
    std::array<bool, Dim> periodic{};
    /// Period [m] of each periodic axis (ignored elsewhere).
    std::array<double, Dim> period{};

    [[nodiscard]] bool any_periodic() const {
        for (bool p : periodic)
            if (p) return true;
        return false;
    }

    /// x wrapped into [0, P) along axis k (unchanged on open axes). Works for any finite x;
    /// the result is < P even where x - P floor(x/P) rounds up to P.
    [[nodiscard]] double wrap(int k, double x) const {
        if (!periodic[k]) return x;
        const double P = period[k];
        x -= P * std::floor(x / P);
        if (x >= P) x -= P;
        return x;
    }
    /// Position wrapped into the primary cell.
    [[nodiscard]] Vec<Dim> wrap(Vec<Dim> r) const {
        for (int k = 0; k < Dim; ++k) r[k] = wrap(k, r[k]);
        return r;
    }

    /// The image shift s with |dr + s| smallest along every periodic axis (0 on open
    /// axes), for any separation dr [m].
    [[nodiscard]] Vec<Dim> image_shift(const Vec<Dim>& dr) const {
        Vec<Dim> s{};
        for (int k = 0; k < Dim; ++k)
            if (periodic[k]) s[k] = -period[k] * std::round(dr[k] / period[k]);
        return s;
    }
    /// Minimum image dr + image_shift(dr) of a separation.
    [[nodiscard]] Vec<Dim> minimum_image(const Vec<Dim>& dr) const {
        return dr + image_shift(dr);
    }
    /// Minimum image of a separation of two positions that both lie in the primary cell
    /// (|dr_k| < P): one comparison per axis instead of a rounding, with the same result
    /// to the bit as minimum_image for such separations.
    [[nodiscard]] Vec<Dim> minimum_image_near(Vec<Dim> dr) const {
        for (int k = 0; k < Dim; ++k) {
            if (!periodic[k]) continue;
            const double q = dr[k] / period[k];
            if (q >= 0.5) dr[k] -= period[k];
            else if (q <= -0.5) dr[k] += period[k];
        }
        return dr;
    }

    /// Calls f(neighbour, shift) for each cell of {c + o : o in {-1, 0, 1}^Dim} of a grid
    /// with `count` cells per axis. Along a periodic axis the neighbour index wraps and
    /// shift[k] = -+period (the translation to add to positions in the neighbour cell to
    /// bring them next to cell c); along an open axis neighbours outside the grid are
    /// skipped. Each neighbour cell is visited once even when a periodic axis has fewer
    /// than three cells. With axis >= 0 only the slab o[axis] == dir is visited (the cells
    /// newly adjacent after crossing a face in direction dir). Offsets are enumerated with
    /// the first axis fastest, in a fixed order.
    template <class F>
    void for_each_neighbour_cell(const std::array<int, Dim>& c, const std::array<int, Dim>& count,
                                 F&& f, int axis = -1, int dir = 0) const {
        constexpr int n_offsets = Dim == 1 ? 3 : Dim == 2 ? 9 : 27;
        std::array<std::int64_t, n_offsets> seen{};
        int n_seen = 0;
        bool may_repeat = false;
        for (int k = 0; k < Dim; ++k) may_repeat = may_repeat || (periodic[k] && count[k] < 3);
        for (int m = 0; m < n_offsets; ++m) {
            std::array<int, Dim> nb{};
            Vec<Dim> shift{};
            bool inside = true;
            int rest = m;
            for (int k = 0; k < Dim; ++k) {
                const int o = rest % 3 - 1;
                rest /= 3;
                if (axis == k && o != dir) {
                    inside = false;
                    break;
                }
                int x = c[k] + o;
                if (x < 0 || x >= count[k]) {
                    if (!periodic[k]) {
                        inside = false;
                        break;
                    }
                    shift[k] = x < 0 ? -period[k] : period[k];
                    x = x < 0 ? x + count[k] : x - count[k];
                }
                nb[k] = x;
            }
            if (!inside) continue;
            if (may_repeat) {
                std::int64_t flat = 0;
                for (int k = Dim - 1; k >= 0; --k) flat = flat * count[k] + nb[k];
                bool dup = false;
                for (int s = 0; s < n_seen; ++s) dup = dup || seen[static_cast<std::size_t>(s)] == flat;
                if (dup) continue;
                seen[static_cast<std::size_t>(n_seen++)] = flat;
            }
            f(nb, shift);
        }
    }
};

} // namespace vibrobed

#pragma once
// The cell grid of the event-driven engine: a regular grid of cells at least one largest
// bead diameter wide, so a bead can only hit beads in its own and the 3^Dim - 1 adjacent
// cells, and a bead's centre leaving its cell is an event (Lubachevsky 1991). Geometry
// only; the engine keeps the per-cell bead lists.
//
// Horizontal axes cover [0, L) with n = floor(L / a) cells (a = cell size wanted); they are
// periodic or end at the side walls. The vertical axis covers
//   * periodic bottom and top: [0, H) periodic;
//   * plate and lid: [-A0, H), the lowest plate surface to the lid;
//   * plate and open top: [-A0, -A0 + grid_height) in regular rows, and the top row is an
//     "overflow" row that extends to +infinity: it has no upper face, so beads flying
//     arbitrarily high stay in it (a bead there is checked against every bead in the
//     adjacent overflow and top-regular cells, which is cheap because few beads get there).
#include "vibrobed/core/vec.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace vibrobed::ed {

/// The first kCellSlots beads of a cell's list in list order, -1 where the list is
/// shorter (16 bytes, one vector load; the engine keeps one per cell beside the lists).
inline constexpr int kCellSlots = 4;
struct alignas(16) CellSlots {
    std::array<std::int32_t, kCellSlots> bead{-1, -1, -1, -1};
};

template <int Dim> struct CellGrid {
    std::array<int, Dim> count{};    ///< cells per axis (dimensionless)
    std::array<double, Dim> origin{}; ///< lower edge of cell 0 [m]
    std::array<double, Dim> size{};   ///< cell edge length [m]
    std::array<double, Dim> period{}; ///< period [m] of periodic axes (0 otherwise)
    std::array<bool, Dim> periodic{};
    /// The top row is unbounded (open top).
    bool overflow_top = false;

    [[nodiscard]] std::int32_t cells() const {
        std::int32_t n = 1;
        for (int k = 0; k < Dim; ++k) n *= count[k];
        return n;
    }
    /// Flat index of cell coordinates c (x fastest, z slowest).
    [[nodiscard]] std::int32_t flat(const std::array<int, Dim>& c) const {
        std::int32_t f = c[Dim - 1];
        for (int k = Dim - 2; k >= 0; --k) f = f * count[k] + c[k];
        return f;
    }
    /// Coordinates of the cell holding position r [m], clamped into the grid (the overflow
    /// row takes everything above the regular rows).
    [[nodiscard]] std::array<int, Dim> coords(const Vec<Dim>& r) const {
        std::array<int, Dim> c{};
        for (int k = 0; k < Dim; ++k) {
            const double u = std::floor((r[k] - origin[k]) / size[k]);
            const double cl = std::fmin(std::fmax(u, 0.0), static_cast<double>(count[k] - 1));
            c[k] = static_cast<int>(cl);
        }
        return c;
    }
    /// Lower face [m] of cell c along axis k; -infinity if it is not crossable (a wall,
    /// the plate: nothing crosses it).
    [[nodiscard]] double lower_face(int k, int c) const {
        if (c == 0 && !periodic[k]) return -std::numeric_limits<double>::infinity();
        return origin[k] + c * size[k];
    }
    /// Upper face [m] of cell c along axis k; +infinity if not crossable (wall, lid,
    /// overflow row).
    [[nodiscard]] double upper_face(int k, int c) const {
        if (c == count[k] - 1 && !periodic[k]) return std::numeric_limits<double>::infinity();
        return origin[k] + (c + 1) * size[k];
    }
};

} // namespace vibrobed::ed

#pragma once
// CellList: finds all pairs closer than (d_i + d_j)/2 + skin in O(N), for the Verlet
// neighbour list of the MD engine, and sorts beads into the order of its cells (the engine
// keeps beads in that order so that neighbours are neighbours in memory). Periodic axes wrap
// (core/periodic_domain.hpp); open axes use the particles' bounding box, so a bead flying far
// above the bed costs empty cells, never missed pairs. Cell counts are computed in floating
// point and capped before any conversion to an integer, so no position, however far away,
// can produce an out-of-range cell index (positions must be finite: the engine checks).
//
// The list is a half list in compressed rows: bead i's partners j > i, in increasing j, are
// partner[start[i] .. start[i+1]), and image[q] codes the periodic image of pair q
// (image_shifts). The search runs on several threads; its result does not depend on their
// number.
#include "vibrobed/core/periodic_domain.hpp"
#include "vibrobed/core/vec.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace vibrobed {

/// Number of periodic image codes in Dim dimensions (3^Dim).
template <int Dim> inline constexpr int image_codes = Dim == 1 ? 3 : Dim == 2 ? 9 : 27;

/// The translation [m] of each image code: code = sum_k c_k 3^k with c_k = 0 (no shift),
/// 1 (+period_k) or 2 (-period_k). Code 0 is no shift. r_i - r_j + shift[code] is the
/// separation of a pair.
template <int Dim>
[[nodiscard]] std::array<Vec<Dim>, image_codes<Dim>> image_shifts(const PeriodicDomain<Dim>& dom) {
    std::array<Vec<Dim>, image_codes<Dim>> out{};
    for (int code = 0; code < image_codes<Dim>; ++code) {
        int rest = code;
        for (int k = 0; k < Dim; ++k) {
            const int c = rest % 3;
            rest /= 3;
            out[static_cast<std::size_t>(code)][k] =
                c == 0 ? 0.0 : (c == 1 ? dom.period[k] : -dom.period[k]);
        }
    }
    return out;
}

/// A neighbour pair i < j; r_i - r_j + shift is the separation to use (the periodic image
/// fixed at build time, valid while every bead moves less than half a period).
template <int Dim> struct NeighbourPair {
    std::uint32_t i = 0;
    std::uint32_t j = 0;
    Vec<Dim> shift{};
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("i", s.i);
        f("j", s.j);
        f("shift", s.shift);
    }
};

template <int Dim> class CellList {
  public:
    /// Fills the rows (start has n + 1 entries) with every pair i < j of the n beads at flat
    /// positions pos (bead i's coordinates at pos[i * Dim + k]) with |r_i - r_j + shift| <
    /// (d_i + d_j)/2 + skin, the shift being the minimum image. Positions must be finite, and
    /// within [0, period) along periodic axes. threads: how many to use (>= 1).
    void find_rows(const double* pos, std::size_t n, const double* diameter, double skin,
                   const PeriodicDomain<Dim>& dom, std::size_t threads,
                   std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& partner,
                   std::vector<std::uint8_t>& image);

    /// The permutation that sorts the beads by the cell of this grid (reach = d_max + skin)
    /// they lie in, the longest axis (most cells) varying slowest and, among equals, the
    /// vertical axis fastest; within a cell by index. order[k] is the bead placed at k. In a
    /// wide bed the beads then come in columns, and a bead's neighbours lie within the next
    /// two columns of cells in memory.
    void cell_order(const double* pos, std::size_t n, double reach,
                    const PeriodicDomain<Dim>& dom, std::vector<std::uint32_t>& order);

    /// All pairs as a list sorted by (i, j) (find_rows in another form, for tests and tools).
    void find_pairs(const std::vector<Vec<Dim>>& r, const std::vector<double>& diameter,
                    double skin, const PeriodicDomain<Dim>& dom,
                    std::vector<NeighbourPair<Dim>>& out);

  private:
    /// The grid for positions pos with cells at least `reach` wide.
    void make_grid(const double* pos, std::size_t n, double reach, const PeriodicDomain<Dim>& dom);
    [[nodiscard]] std::array<int, Dim> coords_of(const double* x) const;
    /// The cell index of cell coordinates c of the search grid (first axis fastest).
    [[nodiscard]] std::size_t flat_index(const std::array<int, Dim>& c) const;

    std::array<double, Dim> lo_{}, size_{}, count_{};
    std::array<int, Dim> nc_{};
    std::size_t cells_ = 0;
    std::vector<std::uint32_t> cell_of_;
    std::vector<std::uint32_t> head_, fill_;
    std::vector<std::uint32_t> members_;
    /// Per block of beads: the rows found (partners, codes) and the row lengths.
    struct Block {
        std::vector<std::uint32_t> partner;
        std::vector<std::uint8_t> image;
        std::vector<std::uint32_t> length;
    };
    std::vector<Block> blocks_;
};

extern template class CellList<1>;
extern template class CellList<2>;
extern template class CellList<3>;

} // namespace vibrobed

#pragma once
// CellList: finds all pairs closer than (d_i + d_j)/2 + skin in O(N), for the Verlet
// neighbour list of the MD engine. Periodic axes wrap (core/periodic_domain.hpp); open axes
// use the particles' bounding box, so a bead flying far above the bed costs empty cells,
// never missed pairs. Cell counts are computed in floating point and capped before any
// conversion to an integer, so no position, however far away, can produce an out-of-range
// cell index (positions must be finite: the engine checks).
#include "vibrobed/core/periodic_domain.hpp"
#include "vibrobed/core/vec.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace vibrobed {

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
    /// Appends to out every pair (i<j) with |r_i - r_j| < (d_i + d_j)/2 + skin, sorted by
    /// (i, j). Positions must be finite, and within [0, period) along periodic axes.
    void find_pairs(const std::vector<Vec<Dim>>& r, const std::vector<double>& diameter,
                    double skin, const PeriodicDomain<Dim>& dom,
                    std::vector<NeighbourPair<Dim>>& out) {
        out.clear();
        const std::size_t n = r.size();
        if (n < 2) return;
        const double dmax = *std::max_element(diameter.begin(), diameter.end());
        const double reach = dmax + skin;
        // Extent and cell count per axis, in double until capped.
        std::array<double, Dim> lo{}, size{}, count{};
        double ncell = 1.0;
        for (int k = 0; k < Dim; ++k) {
            if (dom.periodic[k]) {
                lo[k] = 0.0;
                count[k] = std::max(1.0, std::floor(dom.period[k] / reach));
                size[k] = dom.period[k] / count[k];
            } else {
                double mn = r[0][k], mx = r[0][k];
                for (const auto& p : r) {
                    mn = std::min(mn, p[k]);
                    mx = std::max(mx, p[k]);
                }
                lo[k] = mn;
                count[k] = std::floor((mx - mn) / reach) + 1.0;
                size[k] = reach;
            }
            ncell *= count[k];
        }
        // Cap the cell count (a few beads far from the rest): coarsen the largest open axis.
        const double cap = static_cast<double>(std::max<std::size_t>(1024, 8 * n));
        while (ncell > cap) {
            int kk = -1;
            for (int k = 0; k < Dim; ++k)
                if (!dom.periodic[k] && count[k] > 1.0 && (kk < 0 || count[k] > count[kk])) kk = k;
            if (kk < 0) break;
            ncell /= count[kk];
            count[kk] = std::ceil(0.5 * count[kk]);
            size[kk] *= 2.0;
            ncell *= count[kk];
        }
        std::array<int, Dim> nc{};
        std::size_t cells = 1;
        for (int k = 0; k < Dim; ++k) {
            nc[k] = static_cast<int>(count[k]);
            cells *= static_cast<std::size_t>(nc[k]);
        }
        // Counting sort of particles into cells.
        coords_.resize(n);
        cell_of_.resize(n);
        head_.assign(cells + 1, 0);
        for (std::size_t i = 0; i < n; ++i) {
            std::size_t f = 0;
            for (int k = Dim - 1; k >= 0; --k) {
                const double u = std::floor((r[i][k] - lo[k]) / size[k]);
                const int c = static_cast<int>(std::clamp(u, 0.0, count[k] - 1.0));
                coords_[i][k] = c;
                f = f * static_cast<std::size_t>(nc[k]) + static_cast<std::size_t>(c);
            }
            cell_of_[i] = static_cast<std::uint32_t>(f);
            ++head_[f + 1];
        }
        for (std::size_t c = 0; c < cells; ++c) head_[c + 1] += head_[c];
        members_.resize(n);
        fill_ = head_;
        for (std::size_t i = 0; i < n; ++i)
            members_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);

        std::vector<NeighbourPair<Dim>>& mine = scratch_;
        for (std::size_t i = 0; i < n; ++i) {
            mine.clear();
            dom.for_each_neighbour_cell(coords_[i], nc, [&](const std::array<int, Dim>& cc,
                                                            const Vec<Dim>&) {
                std::size_t g = 0;
                for (int k = Dim - 1; k >= 0; --k)
                    g = g * static_cast<std::size_t>(nc[k]) + static_cast<std::size_t>(cc[k]);
                for (std::size_t m = head_[g]; m < head_[g + 1]; ++m) {
                    const std::uint32_t j = members_[m];
                    if (j <= i) continue;
                    const Vec<Dim> dr0 = r[i] - r[j];
                    const Vec<Dim> shift = dom.image_shift(dr0);
                    const Vec<Dim> dr = dr0 + shift;
                    const double cut = 0.5 * (diameter[i] + diameter[j]) + skin;
                    if (norm2(dr) < cut * cut)
                        mine.push_back({static_cast<std::uint32_t>(i), j, shift});
                }
            });
            std::sort(mine.begin(), mine.end(),
                      [](const auto& a, const auto& b) { return a.j < b.j; });
            out.insert(out.end(), mine.begin(), mine.end());
        }
    }

  private:
    std::vector<std::array<int, Dim>> coords_;
    std::vector<std::uint32_t> cell_of_;
    std::vector<std::size_t> head_, fill_;
    std::vector<std::uint32_t> members_;
    std::vector<NeighbourPair<Dim>> scratch_;
};

} // namespace vibrobed

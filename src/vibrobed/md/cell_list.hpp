#pragma once
// CellList: finds all pairs closer than (d_i + d_j)/2 + skin in O(N), for the Verlet
// neighbour list of the MD engine. Periodic axes wrap; open axes use the particles'
// bounding box, so a bead flying far above the bed costs empty cells, never missed pairs.
#include "vibrobed/core/vec.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace vibrobed {

/// Geometry of the search: for each axis whether it is periodic and, if so, its period.
template <int Dim> struct SearchDomain {
    std::array<bool, Dim> periodic{};
    std::array<double, Dim> period{}; ///< [m], used where periodic
};

/// A neighbour pair i < j; r_i - r_j + shift is the separation to use (the periodic image
/// fixed at build time, valid while every bead moves less than half a period).
template <int Dim> struct NeighbourPair {
    std::uint32_t i = 0;
    std::uint32_t j = 0;
    Vec<Dim> shift{};
};

template <int Dim> class CellList {
  public:
    /// Appends to out every pair (i<j) with |r_i - r_j| < (d_i + d_j)/2 + skin, sorted by
    /// (i, j). Positions of periodic axes must lie within one period of [0, period).
    void find_pairs(const std::vector<Vec<Dim>>& r, const std::vector<double>& diameter,
                    double skin, const SearchDomain<Dim>& dom,
                    std::vector<NeighbourPair<Dim>>& out) {
        out.clear();
        const std::size_t n = r.size();
        if (n < 2) return;
        const double dmax = *std::max_element(diameter.begin(), diameter.end());
        const double reach = dmax + skin;
        // Extent and cell count per axis. Counts are computed in double and capped before
        // any conversion, and the bounding box ignores non-finite coordinates, so enormous
        // or non-finite positions (a diverging state) give a valid grid, never an index
        // outside it.
        const std::size_t cap = std::max<std::size_t>(1024, 8 * n);
        const double dcap = static_cast<double>(cap);
        std::array<double, Dim> lo{}, size{};
        std::array<long, Dim> nc{};
        std::size_t ncell = 1;
        for (int k = 0; k < Dim; ++k) {
            if (dom.periodic[k]) {
                lo[k] = 0.0;
                const double want = std::floor(dom.period[k] / reach);
                nc[k] = want >= 1.0 ? static_cast<long>(std::min(want, dcap)) : 1;
                size[k] = dom.period[k] / static_cast<double>(nc[k]);
            } else {
                double mn = std::numeric_limits<double>::infinity(), mx = -mn;
                for (const auto& p : r)
                    if (std::isfinite(p[k])) {
                        mn = std::min(mn, p[k]);
                        mx = std::max(mx, p[k]);
                    }
                if (!(mn <= mx)) mn = mx = 0.0;
                lo[k] = mn;
                const double want = std::floor((mx - mn) / reach) + 1.0;
                nc[k] = want >= 1.0 ? static_cast<long>(std::min(want, dcap)) : 1;
                // Cells cover [mn, mx] even when their count was capped.
                size[k] = std::max(reach, (mx - mn) / static_cast<double>(nc[k]));
                if (!std::isfinite(size[k])) size[k] = std::numeric_limits<double>::max();
            }
        }
        // Cap the cell count (a few beads far from the rest): coarsen the largest open axis,
        // or, when every open axis is one cell, the largest periodic one (a huge periodic
        // box with few beads). The count is tracked in double, so it cannot overflow.
        auto cells = [&] {
            double c = 1.0;
            for (int k = 0; k < Dim; ++k) c *= static_cast<double>(nc[k]);
            return c;
        };
        while (cells() > dcap) {
            int kk = -1;
            for (int k = 0; k < Dim; ++k)
                if (!dom.periodic[k] && nc[k] > 1 && (kk < 0 || nc[k] > nc[kk])) kk = k;
            if (kk < 0)
                for (int k = 0; k < Dim; ++k)
                    if (nc[k] > 1 && (kk < 0 || nc[k] > nc[kk])) kk = k;
            if (kk < 0) break;
            nc[kk] = (nc[kk] + 1) / 2;
            size[kk] =
                dom.periodic[kk] ? dom.period[kk] / static_cast<double>(nc[kk]) : 2.0 * size[kk];
        }
        for (int k = 0; k < Dim; ++k) ncell *= static_cast<std::size_t>(nc[k]);
        // Counting sort of particles into cells.
        cell_of_.resize(n);
        head_.assign(ncell + 1, 0);
        for (std::size_t i = 0; i < n; ++i) {
            std::size_t f = 0;
            for (int k = Dim - 1; k >= 0; --k) {
                // Clamped in double (NaN to cell 0) before the conversion to an integer.
                double q = std::floor((r[i][k] - lo[k]) / size[k]);
                const double top = static_cast<double>(nc[k] - 1);
                if (dom.periodic[k] && std::isfinite(q))
                    q -= static_cast<double>(nc[k]) * std::floor(q / static_cast<double>(nc[k]));
                if (!(q >= 0.0)) q = 0.0;
                if (!(q <= top)) q = top;
                const long c = static_cast<long>(q);
                f = f * static_cast<std::size_t>(nc[k]) + static_cast<std::size_t>(c);
            }
            cell_of_[i] = static_cast<std::uint32_t>(f);
            ++head_[f + 1];
        }
        for (std::size_t c = 0; c < ncell; ++c) head_[c + 1] += head_[c];
        members_.resize(n);
        fill_ = head_;
        for (std::size_t i = 0; i < n; ++i) members_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);

        // A neighbour cell can be reached twice only along a periodic axis of < 3 cells.
        bool may_repeat = false;
        for (int k = 0; k < Dim; ++k) may_repeat |= dom.periodic[k] && nc[k] < 3;
        std::vector<NeighbourPair<Dim>>& mine = scratch_;
        for (std::size_t i = 0; i < n; ++i) {
            mine.clear();
            std::array<long, Dim> ci{};
            std::size_t f = cell_of_[i];
            for (int k = 0; k < Dim; ++k) {
                ci[k] = static_cast<long>(f % static_cast<std::size_t>(nc[k]));
                f /= static_cast<std::size_t>(nc[k]);
            }
            std::array<long, Dim> off{};
            off.fill(-1);
            visited_.clear();
            while (true) {
                std::size_t g = 0;
                bool inside = true;
                Vec<Dim> shift{};
                for (int k = Dim - 1; k >= 0; --k) {
                    long c = ci[k] + off[k];
                    if (c < 0 || c >= nc[k]) {
                        if (!dom.periodic[k]) {
                            inside = false;
                            break;
                        }
                        c = (c + nc[k]) % nc[k];
                    }
                    g = g * static_cast<std::size_t>(nc[k]) + static_cast<std::size_t>(c);
                }
                // With fewer than three cells along a periodic axis a neighbour cell can
                // be reached twice; visit each once.
                if (inside && (!may_repeat ||
                               std::find(visited_.begin(), visited_.end(), g) == visited_.end())) {
                    if (may_repeat) visited_.push_back(g);
                    for (std::size_t m = head_[g]; m < head_[g + 1]; ++m) {
                        const std::uint32_t j = members_[m];
                        if (j <= i) continue;
                        Vec<Dim> dr = r[i] - r[j];
                        for (int k = 0; k < Dim; ++k) {
                            if (dom.periodic[k]) {
                                shift[k] = -dom.period[k] * std::round(dr[k] / dom.period[k]);
                                dr[k] += shift[k];
                            } else {
                                shift[k] = 0.0;
                            }
                        }
                        const double cut = 0.5 * (diameter[i] + diameter[j]) + skin;
                        if (norm2(dr) < cut * cut)
                            mine.push_back({static_cast<std::uint32_t>(i), j, shift});
                    }
                }
                int k = 0;
                for (; k < Dim; ++k) {
                    if (++off[k] <= 1) break;
                    off[k] = -1;
                }
                if (k == Dim) break;
            }
            std::sort(mine.begin(), mine.end(),
                      [](const auto& a, const auto& b) { return a.j < b.j; });
            out.insert(out.end(), mine.begin(), mine.end());
        }
    }

  private:
    std::vector<std::uint32_t> cell_of_;
    std::vector<std::size_t> head_, fill_;
    std::vector<std::uint32_t> members_;
    std::vector<std::size_t> visited_;
    std::vector<NeighbourPair<Dim>> scratch_;
};

} // namespace vibrobed

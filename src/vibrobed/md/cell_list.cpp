#include "vibrobed/md/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vibrobed/md/parallel_for.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace vibrobed {
namespace {

/// Beads per block of the parallel search (blocks are filled independently and joined in
/// order, so the list does not depend on the number of threads).
constexpr std::size_t kSearchBlock = 2048;

} // namespace

template <int Dim>
void CellList<Dim>::make_grid(const double* pos, std::size_t n, double reach,
                              const PeriodicDomain<Dim>& dom) {
    // Extent and cell count per axis, in double until capped; each axis at most cap cells,
    // over the bounding box of the finite coordinates only, so that even a diverging state
    // (enormous or non-finite positions) gives a valid grid: such beads land in edge cells.
    const double cap = static_cast<double>(std::max<std::size_t>(1024, 8 * n));
    double ncell = 1.0;
    for (int k = 0; k < Dim; ++k) {
        if (dom.periodic[k]) {
            lo_[k] = 0.0;
            count_[k] = std::max(1.0, std::floor(dom.period[k] / reach));
            size_[k] = dom.period[k] / count_[k];
        } else {
            double mn = std::numeric_limits<double>::infinity(), mx = -mn;
            for (std::size_t i = 0; i < n; ++i) {
                const double v = pos[i * Dim + k];
                if (!std::isfinite(v)) continue;
                mn = std::min(mn, v);
                mx = std::max(mx, v);
            }
            if (!(mn <= mx)) mn = mx = 0.0;
            lo_[k] = mn;
            const double span = (mx - mn) / reach;
            if (std::isfinite(span) && std::floor(span) + 1.0 <= cap) {
                count_[k] = std::floor(span) + 1.0;
                size_[k] = reach;
            } else {
                count_[k] = cap;
                size_[k] = std::max(reach, (mx - mn) / (cap - 1.0));
            }
        }
        ncell *= count_[k];
    }
    // Cap the cell count (a few beads far from the rest): coarsen the largest open axis.
    while (ncell > cap) {
        int kk = -1;
        for (int k = 0; k < Dim; ++k)
            if (!dom.periodic[k] && count_[k] > 1.0 && (kk < 0 || count_[k] > count_[kk])) kk = k;
        if (kk < 0) break;
        ncell /= count_[kk];
        count_[kk] = std::ceil(0.5 * count_[kk]);
        size_[kk] *= 2.0;
        ncell *= count_[kk];
    }
    cells_ = 1;
    for (int k = 0; k < Dim; ++k) {
        nc_[k] = static_cast<int>(count_[k]);
        cells_ *= static_cast<std::size_t>(nc_[k]);
    }
}

template <int Dim> std::array<int, Dim> CellList<Dim>::coords_of(const double* x) const {
    std::array<int, Dim> c{};
    for (int k = 0; k < Dim; ++k) {
        const double u = std::floor((x[k] - lo_[k]) / size_[k]);
        // NaN (a non-finite position, or an infinite cell) goes to the first cell.
        c[k] = u >= 0.0 ? static_cast<int>(std::min(u, count_[k] - 1.0)) : 0;
    }
    return c;
}

template <int Dim>
void CellList<Dim>::find_rows(const double* pos, std::size_t n, const double* diameter,
                              double skin, const PeriodicDomain<Dim>& dom, std::size_t threads,
                              std::vector<std::uint32_t>& start,
                              std::vector<std::uint32_t>& partner,
                              std::vector<std::uint8_t>& image) {
    start.assign(n + 1, 0);
    partner.clear();
    image.clear();
    if (n < 2) return;
    const double dmax = *std::max_element(diameter, diameter + n);
    make_grid(pos, n, dmax + skin, dom);
    // Counting sort of particles into cells (first axis fastest).
    cell_of_.resize(n);
    head_.assign(cells_ + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const auto c = coords_of(pos + i * Dim);
        std::size_t f = 0;
        for (int k = Dim - 1; k >= 0; --k)
            f = f * static_cast<std::size_t>(nc_[k]) + static_cast<std::size_t>(c[k]);
        cell_of_[i] = static_cast<std::uint32_t>(f);
        ++head_[f + 1];
    }
    for (std::size_t c = 0; c < cells_; ++c) head_[c + 1] += head_[c];
    members_.resize(n);
    fill_ = head_;
    for (std::size_t i = 0; i < n; ++i)
        members_[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);

    // Rows, block by block.
    const std::size_t nblocks = (n + kSearchBlock - 1) / kSearchBlock;
    blocks_.resize(std::max(blocks_.size(), nblocks));
    parallel_for_dynamic(threads, nblocks, [&](std::size_t b) {
        Block& blk = blocks_[b];
        blk.partner.clear();
        blk.image.clear();
        blk.length.clear();
        std::vector<std::pair<std::uint32_t, std::uint8_t>> row;
        const std::size_t i0 = b * kSearchBlock;
        const std::size_t i1 = std::min(n, i0 + kSearchBlock);
        for (std::size_t i = i0; i < i1; ++i) {
            row.clear();
            const double* ri = pos + i * Dim;
            dom.for_each_neighbour_cell(coords_of(ri), nc_, [&](const std::array<int, Dim>& cc,
                                                                const Vec<Dim>&) {
                std::size_t g = 0;
                for (int k = Dim - 1; k >= 0; --k)
                    g = g * static_cast<std::size_t>(nc_[k]) + static_cast<std::size_t>(cc[k]);
                for (std::uint32_t m = head_[g]; m < head_[g + 1]; ++m) {
                    const std::uint32_t j = members_[m];
                    if (j <= i) continue;
                    Vec<Dim> dr0;
                    for (int k = 0; k < Dim; ++k) dr0[k] = ri[k] - pos[j * Dim + k];
                    const Vec<Dim> shift = dom.image_shift(dr0);
                    const Vec<Dim> dr = dr0 + shift;
                    const double cut = 0.5 * (diameter[i] + diameter[j]) + skin;
                    if (norm2(dr) < cut * cut) {
                        int code = 0, place = 1;
                        for (int k = 0; k < Dim; ++k, place *= 3)
                            code += place * (shift[k] > 0.0 ? 1 : shift[k] < 0.0 ? 2 : 0);
                        row.emplace_back(j, static_cast<std::uint8_t>(code));
                    }
                }
            });
            std::sort(row.begin(), row.end());
            for (const auto& [j, code] : row) {
                blk.partner.push_back(j);
                blk.image.push_back(code);
            }
            blk.length.push_back(static_cast<std::uint32_t>(row.size()));
        }
    });
    // Join the blocks in order.
    std::vector<std::size_t> offset(nblocks + 1, 0);
    for (std::size_t b = 0; b < nblocks; ++b) {
        const Block& blk = blocks_[b];
        const std::size_t i0 = b * kSearchBlock;
        std::uint32_t s = static_cast<std::uint32_t>(offset[b]);
        for (std::size_t r = 0; r < blk.length.size(); ++r) {
            start[i0 + r] = s;
            s += blk.length[r];
        }
        offset[b + 1] = s;
    }
    start[n] = static_cast<std::uint32_t>(offset[nblocks]);
    partner.resize(offset[nblocks]);
    image.resize(offset[nblocks]);
    parallel_for(threads, nblocks, [&](std::size_t b) {
        const Block& blk = blocks_[b];
        std::copy(blk.partner.begin(), blk.partner.end(),
                  partner.begin() + static_cast<std::ptrdiff_t>(offset[b]));
        std::copy(blk.image.begin(), blk.image.end(),
                  image.begin() + static_cast<std::ptrdiff_t>(offset[b]));
    });
}

template <int Dim>
void CellList<Dim>::cell_order(const double* pos, std::size_t n, double reach,
                               const PeriodicDomain<Dim>& dom, std::vector<std::uint32_t>& order) {
    order.resize(n);
    if (n == 0) return;
    make_grid(pos, n, reach, dom);
    // Axes from the most significant (most cells; the vertical axis last among equals) to
    // the least.
    std::array<int, Dim> axes{};
    for (int k = 0; k < Dim; ++k) axes[k] = k;
    std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) {
        if (nc_[a] != nc_[b]) return nc_[a] > nc_[b];
        return a != Dim - 1 && b == Dim - 1;
    });
    cell_of_.resize(n);
    head_.assign(cells_ + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const auto c = coords_of(pos + i * Dim);
        std::size_t f = 0;
        for (int a = 0; a < Dim; ++a)
            f = f * static_cast<std::size_t>(nc_[axes[a]]) + static_cast<std::size_t>(c[axes[a]]);
        cell_of_[i] = static_cast<std::uint32_t>(f);
        ++head_[f + 1];
    }
    for (std::size_t c = 0; c < cells_; ++c) head_[c + 1] += head_[c];
    fill_ = head_;
    for (std::size_t i = 0; i < n; ++i) order[fill_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

template <int Dim>
void CellList<Dim>::find_pairs(const std::vector<Vec<Dim>>& r, const std::vector<double>& diameter,
                               double skin, const PeriodicDomain<Dim>& dom,
                               std::vector<NeighbourPair<Dim>>& out) {
    out.clear();
    const std::size_t n = r.size();
    std::vector<double> flat(n * Dim);
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < Dim; ++k) flat[i * Dim + k] = r[i][k];
    std::vector<std::uint32_t> start, partner;
    std::vector<std::uint8_t> image;
    find_rows(flat.data(), n, diameter.data(), skin, dom, 1, start, partner, image);
    const auto shifts = image_shifts(dom);
    for (std::size_t i = 0; i + 1 < start.size(); ++i)
        for (std::uint32_t q = start[i]; q < start[i + 1]; ++q)
            out.push_back({static_cast<std::uint32_t>(i), partner[q], shifts[image[q]]});
}

template class CellList<1>;
template class CellList<2>;
template class CellList<3>;

} // namespace vibrobed

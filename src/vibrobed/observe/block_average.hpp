#pragma once
// Mean and standard error of a correlated time series by block averaging
// (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace vibrobed {

/// The fewest blocks from which a standard error is computed.
inline constexpr std::size_t min_blocks_for_error = 8;

struct BlockEstimate {
    double mean = 0.0;
    /// Standard error of the mean; unknown (nullopt) with fewer than min_blocks_for_error
    /// samples, where no blocking level has enough blocks to estimate a variance. Never a
    /// made-up 0: an error of exactly 0 means a constant series.
    std::optional<double> error;
    /// Number of blocks at the chosen level (the number of samples when error is unknown).
    std::size_t blocks = 0;
};

/// The series is halved repeatedly (pairwise averages); at each level with at least 8
/// blocks the naive standard error of the block means is computed, and the largest of
/// these is reported. For correlated data this approaches the plateau from below, so the
/// maximum is a conservative estimate of the true standard error.
inline BlockEstimate block_average(std::vector<double> x) {
    BlockEstimate out;
    const std::size_t n = x.size();
    if (n == 0) return out;
    double sum = 0.0;
    for (double v : x) sum += v;
    out.mean = sum / static_cast<double>(n);
    out.blocks = n;
    while (x.size() >= min_blocks_for_error) {
        const double m = static_cast<double>(x.size());
        double mean = 0.0;
        for (double v : x) mean += v;
        mean /= m;
        double var = 0.0;
        for (double v : x) var += (v - mean) * (v - mean);
        var /= (m - 1.0);
        const double se = std::sqrt(var / m);
        if (!out.error || se >= *out.error) {
            out.error = se;
            out.blocks = x.size();
        }
        std::vector<double> half(x.size() / 2);
        for (std::size_t i = 0; i < half.size(); ++i) half[i] = 0.5 * (x[2 * i] + x[2 * i + 1]);
        x.swap(half);
    }
    return out;
}

} // namespace vibrobed

#pragma once
// Number-density profile rho(h): histogram of bead heights, normalised so that
// sum_k rho_k dh = 1 (paper Figs. 1b, 3, 5).
#include "vibrobed/observe/snapshot.hpp"

#include <cstddef>
#include <vector>

namespace vibrobed {

class DensityProfile {
  public:
    /// bins equal bins of height in [0, max_height) [m]; beads outside are counted apart.
    /// With grow = true the range doubles (adjacent bins merged, so bins stays fixed)
    /// whenever a bead is seen above it, so no height is ever lost; bins is then rounded
    /// up to an even number.
    DensityProfile(std::size_t bins, double max_height, bool grow = false)
        : counts_(grow ? bins + (bins % 2) : bins, 0.0), max_height_(max_height), grow_(grow) {}

    /// A profile histogrammed elsewhere (the LAMMPS import): counts per bin over
    /// [0, max_height) [m], the number of bead observations in all and of those outside the
    /// range (dimensionless counts). It no longer grows.
    static DensityProfile from_counts(std::vector<double> counts, double max_height,
                                      double total, double outside) {
        DensityProfile p(counts.size(), max_height, false);
        p.counts_ = std::move(counts);
        p.total_ = total;
        p.outside_ = outside;
        return p;
    }

    template <int Dim> void add(const Snapshot<Dim>& s) {
        double inv = static_cast<double>(counts_.size()) / max_height_;
        for (const auto& r : s.position) {
            const double h = r.z();
            while (grow_ && h >= max_height_) {
                double_range();
                inv = static_cast<double>(counts_.size()) / max_height_;
            }
            if (h < 0.0 || h >= max_height_) {
                ++outside_;
                continue;
            }
            counts_[static_cast<std::size_t>(h * inv)] += 1.0;
        }
        total_ += static_cast<double>(s.position.size());
    }
    [[nodiscard]] std::size_t bins() const { return counts_.size(); }
    /// Bin width dh [m].
    [[nodiscard]] double bin_width() const {
        return max_height_ / static_cast<double>(counts_.size());
    }
    /// Centre of bin k [m].
    [[nodiscard]] double bin_centre(std::size_t k) const {
        return (static_cast<double>(k) + 0.5) * bin_width();
    }
    /// rho_k [1/m], normalised over all beads seen (so beyond max_height the integral
    /// falls short of 1 by the fraction outside()).
    [[nodiscard]] double density(std::size_t k) const {
        return total_ > 0.0 ? counts_[k] / (total_ * bin_width()) : 0.0;
    }
    /// Fraction of bead observations outside [0, max_height) (dimensionless).
    [[nodiscard]] double outside_fraction() const { return total_ > 0.0 ? outside_ / total_ : 0.0; }

    /// Upper end of the histogram [m].
    [[nodiscard]] double max_height() const { return max_height_; }

    /// The fields for checkpoints (io/checkpoint.hpp).
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("counts", s.counts_);
        f("max_height", s.max_height_);
        f("grow", s.grow_);
        f("total", s.total_);
        f("outside", s.outside_);
    }

  private:
    void double_range() {
        const std::size_t n = counts_.size();
        std::vector<double> merged(n, 0.0);
        for (std::size_t k = 0; k < n / 2; ++k) merged[k] = counts_[2 * k] + counts_[2 * k + 1];
        counts_.swap(merged);
        max_height_ *= 2.0;
    }
    std::vector<double> counts_;
    double max_height_;
    bool grow_ = false;
    double total_ = 0.0;
    double outside_ = 0.0;
};

} // namespace vibrobed

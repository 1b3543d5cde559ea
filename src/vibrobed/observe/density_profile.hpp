#pragma once
// Profiles in height h: the number density rho(h), a histogram of bead heights normalised
// so that sum_k rho_k dh = 1 (paper Figs. 1b, 3, 5), and the granular temperature per axis
// T_a(h) from the mass and the velocity moments of the same observations (docs/FORMATS.md,
// "profile.csv").
#include "vibrobed/observe/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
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
    /// range (dimensionless counts). It no longer grows, and has no velocities
    /// (temperature() is unknown).
    static DensityProfile from_counts(std::vector<double> counts, double max_height,
                                      double total, double outside) {
        DensityProfile p(counts.size(), max_height, false);
        p.counts_ = std::move(counts);
        p.total_ = total;
        p.outside_ = outside;
        p.mass_.clear();
        p.momentum_.clear();
        p.moment2_.clear();
        return p;
    }

    /// The same with the velocity moments histogrammed elsewhere too (the LAMMPS import): per
    /// bin the sum of m [kg], and per bin and axis (kAxes each, the first dim used) the sums
    /// of m v_a [kg m/s] and m v_a^2 [J x 2]. Throws std::invalid_argument for sizes that do
    /// not fit the counts.
    static DensityProfile from_moments(std::vector<double> counts, std::vector<double> mass,
                                       std::vector<double> momentum, std::vector<double> moment2,
                                       int dim, double max_height, double total, double outside) {
        DensityProfile p = from_counts(std::move(counts), max_height, total, outside);
        p.mass_ = std::move(mass);
        p.momentum_ = std::move(momentum);
        p.moment2_ = std::move(moment2);
        p.dim_ = dim;
        if (p.mass_.empty() || !p.consistent())
            throw std::invalid_argument("DensityProfile::from_moments: moments do not fit the bins");
        return p;
    }

    /// Adds every bead of s: its height to the histogram and, in the same bin, m, m v_a and
    /// m v_a^2 for each axis a (kAxes slots; a Dim-dimensional snapshot fills the first Dim).
    template <int Dim> void add(const Snapshot<Dim>& s) {
        static_assert(Dim <= static_cast<int>(kAxes));
        dim_ = Dim;
        if (s.mass.size() != s.position.size() || s.velocity.size() != s.position.size()) {
            // A snapshot without masses or velocities: the temperature becomes unknown.
            mass_.clear();
            momentum_.clear();
            moment2_.clear();
        }
        double inv = static_cast<double>(counts_.size()) / max_height_;
        for (std::size_t i = 0; i < s.position.size(); ++i) {
            const double h = s.position[i].z();
            while (grow_ && h >= max_height_) {
                double_range();
                inv = static_cast<double>(counts_.size()) / max_height_;
            }
            if (h < 0.0 || h >= max_height_) {
                ++outside_;
                continue;
            }
            const auto k = static_cast<std::size_t>(h * inv);
            counts_[k] += 1.0;
            if (mass_.empty()) continue;
            const double m = s.mass[i];
            mass_[k] += m;
            for (int a = 0; a < Dim; ++a) {
                const double mv = m * s.velocity[i][a];
                momentum_[kAxes * k + a] += mv;
                moment2_[kAxes * k + a] += mv * s.velocity[i][a];
            }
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
    /// Granular temperature of axis a in bin k [J]: sum m (v_a - u_a)^2 / (n - 1) over the
    /// bin's n observations, with u_a = sum m v_a / sum m the bin's mass-weighted mean
    /// velocity over all of them (so the coherent motion of the bed at the sampled phases is
    /// not counted as temperature: with the profile at phase zero only, u is the bed's
    /// velocity at phase zero). The n - 1 makes it unbiased: for independent velocities of
    /// variance T/m_i the sum's expectation is (n - 1) T, whatever the masses. Unknown
    /// (nullopt) for a bin of fewer than two observations, for an axis a >= dimension(), and
    /// for a profile without velocities (from_counts).
    [[nodiscard]] std::optional<double> temperature(std::size_t k, int a) const {
        if (mass_.empty() || a < 0 || a >= dim_ || !(counts_[k] >= 2.0) || !(mass_[k] > 0.0))
            return std::nullopt;
        const double p = momentum_[kAxes * k + static_cast<std::size_t>(a)];
        const double q = moment2_[kAxes * k + static_cast<std::size_t>(a)];
        return std::max(0.0, q - p * p / mass_[k]) / (counts_[k] - 1.0);
    }
    /// Dimension of the snapshots added (0 before the first).
    [[nodiscard]] int dimension() const { return dim_; }
    /// The profile carries velocity moments (false for from_counts).
    [[nodiscard]] bool has_velocities() const { return !mass_.empty(); }
    /// The moment arrays fit the histogram (a restored checkpoint is checked with this):
    /// none, or one mass and kAxes momenta and second moments per bin, all finite, masses
    /// and second moments not negative; and a dimension of at most kAxes.
    [[nodiscard]] bool consistent() const {
        const std::size_t n = counts_.size();
        const bool sizes = mass_.empty()
                               ? momentum_.empty() && moment2_.empty()
                               : mass_.size() == n && momentum_.size() == kAxes * n &&
                                     moment2_.size() == kAxes * n;
        const auto usable = [](const std::vector<double>& v, bool signed_values) {
            return std::all_of(v.begin(), v.end(), [&](double x) {
                return std::isfinite(x) && (signed_values || x >= 0.0);
            });
        };
        return sizes && dim_ >= 0 && dim_ <= static_cast<int>(kAxes) && usable(mass_, false) &&
               usable(momentum_, true) && usable(moment2_, false);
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
        f("dim", s.dim_);
        f("mass", s.mass_);
        f("momentum", s.momentum_);
        f("moment2", s.moment2_);
    }

    /// Velocity components kept per bin (x, y, z; a 2D profile leaves the last unused).
    static constexpr std::size_t kAxes = 3;

  private:
    /// Merges adjacent bins (k = 2j, 2j + 1 into j): the range doubles, the bins stay.
    static void merge_pairs(std::vector<double>& v, std::size_t stride) {
        const std::size_t n = v.size() / stride;
        std::vector<double> merged(v.size(), 0.0);
        for (std::size_t k = 0; k < n / 2; ++k)
            for (std::size_t c = 0; c < stride; ++c)
                merged[stride * k + c] = v[stride * 2 * k + c] + v[stride * (2 * k + 1) + c];
        v.swap(merged);
    }
    void double_range() {
        merge_pairs(counts_, 1);
        if (!mass_.empty()) {
            merge_pairs(mass_, 1);
            merge_pairs(momentum_, kAxes);
            merge_pairs(moment2_, kAxes);
        }
        max_height_ *= 2.0;
    }
    std::vector<double> counts_;
    double max_height_;
    bool grow_ = false;
    double total_ = 0.0;
    double outside_ = 0.0;
    int dim_ = 0;
    /// Per bin: sum of m [kg]; per bin and axis (kAxes each): sum of m v_a [kg m/s] and of
    /// m v_a^2 [J x 2]. Empty for a profile without velocities.
    std::vector<double> mass_ = std::vector<double>(counts_.size(), 0.0);
    std::vector<double> momentum_ = std::vector<double>(kAxes * counts_.size(), 0.0);
    std::vector<double> moment2_ = std::vector<double>(kAxes * counts_.size(), 0.0);
};

} // namespace vibrobed

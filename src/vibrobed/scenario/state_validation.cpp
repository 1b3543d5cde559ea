#include "vibrobed/scenario/state_validation.hpp"

#include "vibrobed/core/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <numeric>
#include <vector>

namespace vibrobed {
namespace {

std::string num(double v) { return number_text(v); }

template <int Dim> class Checker {
  public:
    Checker(const Scenario& s, const ParticleState<Dim>& st, const StateCheck& c)
        : s_(s), st_(st), c_(c) {}

    void run() {
        sizes();
        for (std::size_t i = 0; i < st_.size(); ++i) {
            values(i);
            fits_in_box(i);
            side_walls(i);
            cylinder_wall(i);
            plate(i);
            lid(i);
            open_top(i);
            periodic_cell(i);
        }
        pairs();
    }

  private:
    [[noreturn]] void fail(const std::string& rule) const {
        throw InputError(c_.key, c_.value, rule);
    }
    [[nodiscard]] std::string bead(std::size_t i) const {
        return c_.from_file ? fmt::format("bead {} (data row {} of the file)", i, i + 1)
                            : fmt::format("bead {}", i);
    }
    [[nodiscard]] double radius(std::size_t i) const { return 0.5 * st_.diameter[i]; }
    /// Overlap allowed with a wall for bead i [m].
    [[nodiscard]] double wall_tolerance(std::size_t i) const {
        return c_.overlap_tolerance * st_.diameter[i];
    }
    [[nodiscard]] std::string tolerance_text() const {
        return c_.overlap_tolerance >= 1e-6 ? fmt::format("{} allows overlaps up to {} d",
                                                          c_.engine, num(c_.overlap_tolerance))
                                            : fmt::format("{} allows no overlap", c_.engine);
    }

    void sizes() const {
        const std::size_t n = st_.size();
        if (n == 0) fail("holds no beads");
        if (st_.velocity.size() != n || st_.diameter.size() != n ||
            (!st_.mass.empty() && st_.mass.size() != n) ||
            (!st_.spin.empty() && st_.spin.size() != n))
            fail(fmt::format("{} positions but {} velocities, {} diameters, {} masses, {} spins", n,
                             st_.velocity.size(), st_.diameter.size(), st_.mass.size(),
                             st_.spin.size()));
    }

    void values(std::size_t i) const {
        for (int k = 0; k < Dim; ++k) {
            const auto kk = static_cast<std::size_t>(k);
            if (!std::isfinite(st_.position[i][kk]) || !std::isfinite(st_.velocity[i][kk]))
                fail(fmt::format("{}: position or velocity is not finite", bead(i)));
        }
        if (!st_.spin.empty())
            for (const double w : st_.spin[i])
                if (!std::isfinite(w)) fail(fmt::format("{}: spin is not finite", bead(i)));
        const double d = st_.diameter[i];
        if (!(d > 0.0 && std::isnormal(d)))
            fail(fmt::format("{}: diameter = {} m: must be finite and > 0", bead(i), num(d)));
        if (!st_.mass.empty() && !(st_.mass[i] > 0.0 && std::isnormal(st_.mass[i])))
            fail(fmt::format("{}: diameter = {} m gives the mass {} kg: must be a normal positive "
                             "number",
                             bead(i), num(d), num(st_.mass[i])));
    }

    void fits_in_box(std::size_t i) const {
        const double d = st_.diameter[i];
        for (int k = 0; k < Dim - 1; ++k)
            if (d > s_.box.extent(k))
                fail(fmt::format("{}: diameter = {} m is larger than the box {} {} m", bead(i),
                                 num(d), s_.box.cylinder() ? "diameter" : k == 0 ? "width" : "depth",
                                 num(s_.box.extent(k))));
        if (!s_.box.open_top() && d > s_.box.height)
            fail(fmt::format("{}: diameter = {} m is larger than the box height {} m", bead(i),
                             num(d), num(s_.box.height)));
    }

    void side_walls(std::size_t i) const {
        if (s_.box.periodic_sides() || s_.box.cylinder()) return;
        const double r = radius(i), tol = wall_tolerance(i);
        for (int k = 0; k < Dim - 1; ++k) {
            const double L = s_.box.extent(k);
            const double x = st_.position[i][static_cast<std::size_t>(k)];
            if (x - r < -tol || x + r > L + tol)
                fail(fmt::format("{}: {} = {} m is not between the side walls at 0 and {} m "
                                 "(radius {} m; {})",
                                 bead(i), k == 0 ? "x" : "y", num(x), num(L), num(r),
                                 tolerance_text()));
        }
    }

    /// The curved wall of a vertical cylinder of radius R around the axis x = y = R (3D).
    void cylinder_wall(std::size_t i) const {
        if constexpr (Dim == 3) {
            if (!s_.box.cylinder()) return;
            const double R = s_.box.radius, r = radius(i);
            const double dx = st_.position[i][0] - s_.box.axis(), dy = st_.position[i][1] - s_.box.axis();
            const double rho = std::sqrt(dx * dx + dy * dy);
            if (rho + r > R + wall_tolerance(i))
                fail(fmt::format("{}: its distance {} m from the cylinder axis puts it outside "
                                 "the curved wall (radius {} m, bead radius {} m; {})",
                                 bead(i), num(rho), num(R), num(r), tolerance_text()));
        } else {
            (void)i;
        }
    }

    void plate(std::size_t i) const {
        if (!s_.box.has_plate()) return;
        const double z = st_.position[i].z(), r = radius(i);
        // The plate is at z0(0) = 0 at t = 0.
        if (z - r < -wall_tolerance(i))
            fail(fmt::format("{}: z = {} m is below the plate (its bottom at z - r = {} m; {})",
                             bead(i), num(z), num(z - r), tolerance_text()));
    }

    void lid(std::size_t i) const {
        if (!s_.box.has_lid()) return;
        const double z = st_.position[i].z(), r = radius(i), H = s_.box.height;
        if (z + r > H + wall_tolerance(i))
            fail(fmt::format("{}: z = {} m is above the lid at {} m (its top at z + r = {} m; {})",
                             bead(i), num(z), num(H), num(z + r), tolerance_text()));
    }

    void open_top(std::size_t i) const {
        if (!s_.box.open_top()) return;
        const double z = st_.position[i].z();
        const double limit = max_box_extent_in_diameters * s_.max_diameter();
        if (z > limit)
            fail(fmt::format("{}: z = {} m is more than {:.0e} bead diameters ({} m) above the "
                             "plate",
                             bead(i), num(z), max_box_extent_in_diameters, num(limit)));
    }

    void periodic_cell(std::size_t i) const {
        // The engines wrap periodic coordinates once; a coordinate must lie within one
        // period of the cell [0, P).
        for (int k = 0; k < Dim; ++k) {
            const bool vertical = k == Dim - 1;
            const bool periodic = vertical ? s_.box.periodic_vertical() : s_.box.periodic_sides();
            if (!periodic) continue;
            const double P = vertical ? s_.box.height : s_.box.extent(k);
            const double x = st_.position[i][static_cast<std::size_t>(k)];
            if (x < -P || x >= 2.0 * P)
                fail(fmt::format("{}: {} = {} m is more than one period from the periodic cell "
                                 "[0, {}) m",
                                 bead(i), vertical ? "z" : (k == 0 ? "x" : "y"), num(x), num(P)));
        }
    }

    /// Pairs closer than the sum of their radii minus the tolerance, by a sorted grid of
    /// cells of the largest diameter (O(N log N), no allocation proportional to the box).
    void pairs() const {
        const std::size_t n = st_.size();
        if (n < 2) return;
        const double a = *std::max_element(st_.diameter.begin(), st_.diameter.end());
        std::array<bool, Dim> periodic{};
        std::array<double, Dim> period{};
        std::array<std::int64_t, Dim> cells{};
        for (int k = 0; k < Dim; ++k) {
            const auto kk = static_cast<std::size_t>(k);
            const bool vertical = k == Dim - 1;
            periodic[kk] = vertical ? s_.box.periodic_vertical() : s_.box.periodic_sides();
            period[kk] = vertical ? s_.box.height : s_.box.extent(k);
            if (periodic[kk])
                cells[kk] = std::max<std::int64_t>(1, static_cast<std::int64_t>(period[kk] / a));
        }
        using Key = std::array<std::int64_t, Dim>;
        std::vector<Vec<Dim>> r(st_.position);
        std::vector<Key> key(n);
        for (std::size_t i = 0; i < n; ++i)
            for (int k = 0; k < Dim; ++k) {
                const auto kk = static_cast<std::size_t>(k);
                double x = r[i][kk];
                if (periodic[kk]) {
                    x -= period[kk] * std::floor(x / period[kk]);
                    if (x >= period[kk]) x -= period[kk];
                    r[i][kk] = x;
                    key[i][kk] = std::min<std::int64_t>(
                        cells[kk] - 1,
                        static_cast<std::int64_t>(x / period[kk] * static_cast<double>(cells[kk])));
                } else {
                    // Positions are finite and bounded by the box checks (|x| < 1e7 a
                    // and more), so the cell index fits.
                    key[i][kk] = static_cast<std::int64_t>(std::floor(x / a));
                }
            }
        std::vector<std::size_t> order(n);
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
            return key[x] < key[y] || (key[x] == key[y] && x < y);
        });
        std::vector<Key> sorted_keys(n);
        for (std::size_t m = 0; m < n; ++m) sorted_keys[m] = key[order[m]];
        std::vector<Key> visited;
        for (std::size_t i = 0; i < n; ++i) {
            visited.clear();
            std::array<int, Dim> off{};
            off.fill(-1);
            while (true) {
                Key c = key[i];
                for (int k = 0; k < Dim; ++k) {
                    const auto kk = static_cast<std::size_t>(k);
                    c[kk] += off[kk];
                    if (periodic[kk]) c[kk] = ((c[kk] % cells[kk]) + cells[kk]) % cells[kk];
                }
                if (std::find(visited.begin(), visited.end(), c) == visited.end()) {
                    visited.push_back(c);
                    const auto [lo, hi] =
                        std::equal_range(sorted_keys.begin(), sorted_keys.end(), c);
                    for (auto it = lo; it != hi; ++it) {
                        const std::size_t j =
                            order[static_cast<std::size_t>(it - sorted_keys.begin())];
                        if (j <= i) continue;
                        check_pair(i, j, r, periodic, period);
                    }
                }
                int k = 0;
                for (; k < Dim; ++k) {
                    if (++off[static_cast<std::size_t>(k)] <= 1) break;
                    off[static_cast<std::size_t>(k)] = -1;
                }
                if (k == Dim) break;
            }
        }
    }

    void check_pair(std::size_t i, std::size_t j, const std::vector<Vec<Dim>>& r,
                    const std::array<bool, Dim>& periodic,
                    const std::array<double, Dim>& period) const {
        Vec<Dim> dr = r[i] - r[j];
        for (std::size_t k = 0; k < static_cast<std::size_t>(Dim); ++k)
            if (periodic[k]) dr[k] -= period[k] * std::round(dr[k] / period[k]);
        const double dist = norm(dr);
        const double sum = radius(i) + radius(j);
        const double dmin = std::min(st_.diameter[i], st_.diameter[j]);
        if (sum - dist > c_.overlap_tolerance * dmin)
            fail(fmt::format("{} and bead {} overlap by {} m = {} d (distance {} m, sum of radii "
                             "{} m; {})",
                             bead(i), j, num(sum - dist),
                             fmt::format("{:.3g}", (sum - dist) / dmin), num(dist), num(sum),
                             tolerance_text()));
    }

    const Scenario& s_;
    const ParticleState<Dim>& st_;
    const StateCheck& c_;
};

} // namespace

template <int Dim> void validate_initial_state(const Scenario& scenario,
                                               const ParticleState<Dim>& state,
                                               const StateCheck& check) {
    Checker<Dim>(scenario, state, check).run();
}

template void validate_initial_state<1>(const Scenario&, const ParticleState<1>&,
                                        const StateCheck&);
template void validate_initial_state<2>(const Scenario&, const ParticleState<2>&,
                                        const StateCheck&);
template void validate_initial_state<3>(const Scenario&, const ParticleState<3>&,
                                        const StateCheck&);

} // namespace vibrobed

#include "vibrobed/scenario/initial_state.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/rng.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace vibrobed {
namespace {

constexpr double kSqrt3Half = 0.86602540378443864676;

std::vector<double> draw_diameters(const Scenario& s, std::size_t n) {
    std::vector<double> d(n, s.particles.diameter);
    if (s.particles.polydispersity > 0.0) {
        Rng rng(s.seed, RngStream::diameters);
        for (auto& di : d) di = rng.uniform(s.min_diameter(), s.max_diameter());
    }
    return d;
}

/// Beads per row of a triangular lattice of spacing a: even rows k, odd rows k or k-1.
struct RowLayout {
    std::size_t even = 0;
    std::size_t odd = 0;
};
RowLayout row_layout(const Scenario& s, double a) {
    const auto k = static_cast<std::size_t>(std::floor(s.box.width / a * (1.0 + 1e-12)));
    if (s.box.periodic_sides()) return {k, k};
    return {k, k >= 1 ? k - 1 : 0};
}

ParticleState<2> lattice_2d(const Scenario& s) {
    const std::size_t n = s.particles.count;
    ParticleState<2> st;
    st.diameter = draw_diameters(s, n);
    const double a = s.max_diameter(); // spacing: no two beads overlap
    const RowLayout rows = row_layout(s, a);
    // Periodic sides: spread each row over the period so the seam looks like the bulk.
    const double pitch = s.box.periodic_sides() ? s.box.width / static_cast<double>(rows.even) : a;
    std::size_t placed = 0;
    for (std::size_t row = 0; placed < n; ++row) {
        const bool odd = (row % 2) == 1;
        const std::size_t in_row = odd ? rows.odd : rows.even;
        const double x0 = 0.5 * a + (odd ? 0.5 * pitch : 0.0);
        const double z = 0.5 * a + static_cast<double>(row) * kSqrt3Half * pitch;
        for (std::size_t c = 0; c < in_row && placed < n; ++c, ++placed) {
            Vec<2> r{};
            r[0] = x0 + static_cast<double>(c) * pitch;
            r.z() = z;
            st.position.push_back(r);
        }
    }
    return st;
}

/// Height of the dense packing of n beads of spacing a (top of the last row).
double dense_height(const Scenario& s, std::size_t n, double a) {
    const RowLayout rows = row_layout(s, a);
    const double per_two_rows = static_cast<double>(rows.even + rows.odd);
    const double nrows = std::ceil(2.0 * static_cast<double>(n) / per_two_rows);
    return a + (nrows - 1.0) * kSqrt3Half * a;
}

template <int Dim> ParticleState<Dim> random_placement(const Scenario& s) {
    const std::size_t n = s.particles.count;
    ParticleState<Dim> st;
    st.diameter = draw_diameters(s, n);
    const double a = s.max_diameter();
    const double L = s.box.width;
    double z_lo = 0.0;
    double z_hi = 0.0;
    if (s.box.open_top()) {
        z_hi = s.particles.random_height_factor * dense_height(s, n, a);
    } else {
        z_hi = s.box.height;
    }
    Rng rng(s.seed, RngStream::initial_positions);
    const std::size_t max_attempts = 2000 * n + 100000;
    std::size_t attempts = 0;
    // Cell grid of size a for overlap checks (random sequential addition).
    const double cell = a;
    std::array<std::size_t, Dim> nc{};
    for (int k = 0; k < Dim - 1; ++k)
        nc[k] = std::max<std::size_t>(1, static_cast<std::size_t>(L / cell));
    nc[Dim - 1] = std::max<std::size_t>(1, static_cast<std::size_t>((z_hi - z_lo) / cell));
    std::size_t ncell = 1;
    for (auto c : nc) ncell *= c;
    std::vector<std::vector<std::size_t>> grid(ncell);
    auto cell_of = [&](const Vec<Dim>& r, std::array<long, Dim>& ci) {
        for (int k = 0; k < Dim; ++k) {
            const double lo = (k == Dim - 1) ? z_lo : 0.0;
            const double ext = (k == Dim - 1) ? (z_hi - z_lo) : L;
            long c = static_cast<long>((r[k] - lo) / ext * static_cast<double>(nc[k]));
            ci[k] = std::clamp<long>(c, 0, static_cast<long>(nc[k]) - 1);
        }
    };
    auto flat = [&](const std::array<long, Dim>& ci) {
        std::size_t f = 0;
        for (int k = Dim - 1; k >= 0; --k) f = f * nc[k] + static_cast<std::size_t>(ci[k]);
        return f;
    };
    const bool periodic_side = s.box.periodic_sides();
    const bool periodic_vert = s.box.periodic_vertical();
    for (std::size_t i = 0; i < n; ++i) {
        const double ri = 0.5 * st.diameter[i];
        bool ok = false;
        Vec<Dim> r{};
        while (!ok) {
            if (++attempts > max_attempts)
                throw InputError("particles.count", number_text(n),
                                 fmt::format("random placement could not fit the beads in the "
                                             "region ({} m wide, {} m high); use fewer beads, a "
                                             "larger random_height_factor or initial = \"lattice\"",
                                             number_text(L), number_text(z_hi - z_lo)));
            for (int k = 0; k < Dim - 1; ++k)
                r[k] = periodic_side ? rng.uniform(0.0, L) : rng.uniform(ri, L - ri);
            r.z() = periodic_vert ? rng.uniform(z_lo, z_hi) : rng.uniform(z_lo + ri, z_hi - ri);
            std::array<long, Dim> ci{};
            cell_of(r, ci);
            ok = true;
            // Neighbouring cells (+-1 in each axis, wrapped where periodic).
            std::array<long, Dim> off{};
            off.fill(-1);
            while (ok) {
                std::array<long, Dim> cj{};
                bool inside = true;
                for (int k = 0; k < Dim; ++k) {
                    long c = ci[k] + off[k];
                    const long m = static_cast<long>(nc[k]);
                    const bool per = (k == Dim - 1) ? periodic_vert : periodic_side;
                    if (c < 0 || c >= m) {
                        if (per) c = (c + m) % m;
                        else inside = false;
                    }
                    cj[k] = c;
                }
                if (inside) {
                    for (std::size_t j : grid[flat(cj)]) {
                        Vec<Dim> dr = r - st.position[j];
                        for (int k = 0; k < Dim; ++k) {
                            const bool per = (k == Dim - 1) ? periodic_vert : periodic_side;
                            const double ext = (k == Dim - 1) ? (z_hi - z_lo) : L;
                            if (per) dr[k] -= ext * std::round(dr[k] / ext);
                        }
                        const double dmin = ri + 0.5 * st.diameter[j];
                        if (norm2(dr) < dmin * dmin) {
                            ok = false;
                            break;
                        }
                    }
                }
                int k = 0;
                for (; k < Dim; ++k) {
                    if (++off[k] <= 1) break;
                    off[k] = -1;
                }
                if (k == Dim) break;
            }
        }
        std::array<long, Dim> ci{};
        cell_of(r, ci);
        grid[flat(ci)].push_back(i);
        st.position.push_back(r);
    }
    return st;
}

template <int Dim> void set_velocities(const Scenario& s, ParticleState<Dim>& st) {
    const std::size_t n = st.size();
    if (st.velocity.size() != n) st.velocity.assign(n, Vec<Dim>{});
    if (s.particles.initial_velocity == InitialVelocity::zero) {
        if (s.particles.initial != InitialPlacement::file) st.velocity.assign(n, Vec<Dim>{});
        return;
    }
    Rng rng(s.seed, RngStream::initial_velocities);
    Vec<Dim> mean{};
    for (auto& v : st.velocity) {
        for (int k = 0; k < Dim; ++k) v[k] = rng.normal();
        mean += v;
    }
    mean *= 1.0 / static_cast<double>(n);
    double v2 = 0.0;
    for (auto& v : st.velocity) {
        if (n > 1) v -= mean;
        v2 += norm2(v);
    }
    const double scale = v2 > 0.0 ? s.particles.initial_speed / std::sqrt(v2 / static_cast<double>(n)) : 0.0;
    for (auto& v : st.velocity) v *= scale;
}

} // namespace

std::size_t lattice_capacity(const Scenario& s) {
    const double a = s.max_diameter();
    const RowLayout rows = row_layout(s, a);
    if (s.box.open_top()) return static_cast<std::size_t>(-1);
    const double h = s.box.height;
    if (h < a) return 0;
    const auto nrows = static_cast<std::size_t>(std::floor((h - a) / (kSqrt3Half * a) + 1e-12)) + 1;
    return (nrows + 1) / 2 * rows.even + nrows / 2 * rows.odd;
}

template <int Dim> ParticleState<Dim> build_initial_state(const Scenario& s) {
    ParticleState<Dim> st;
    if (s.particles.initial == InitialPlacement::lattice) {
        if constexpr (Dim == 2) {
            if (!s.box.open_top() && s.particles.count > lattice_capacity(s))
                throw InputError("particles.count", number_text(s.particles.count),
                                 fmt::format("more beads than fit in the box (at most {} in a "
                                             "triangular packing of {} x {} m)",
                                             lattice_capacity(s), number_text(s.box.width),
                                             number_text(s.box.height)));
            st = lattice_2d(s);
        } else {
            throw InputError("particles.initial", "\"lattice\"", "the lattice builder is 2D only");
        }
    } else if (s.particles.initial == InitialPlacement::random) {
        st = random_placement<Dim>(s);
    } else {
        throw std::invalid_argument("build_initial_state: a state CSV is read with "
                                    "read_state_csv (io/state_csv.hpp), not built");
    }
    complete_initial_state(s, st);
    return st;
}

template <int Dim> void complete_initial_state(const Scenario& s, ParticleState<Dim>& st) {
    st.mass.resize(st.size());
    for (std::size_t i = 0; i < st.size(); ++i) st.mass[i] = s.mass_of(st.diameter[i]);
    set_velocities(s, st);
}

template ParticleState<2> build_initial_state<2>(const Scenario&);
template ParticleState<3> build_initial_state<3>(const Scenario&);
template void complete_initial_state<1>(const Scenario&, ParticleState<1>&);
template void complete_initial_state<2>(const Scenario&, ParticleState<2>&);
template void complete_initial_state<3>(const Scenario&, ParticleState<3>&);

} // namespace vibrobed

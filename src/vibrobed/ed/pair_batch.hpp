#pragma once
// The pair search of one bead evaluated four candidates at a time (docs/ed.md, "Sixth
// pass"). A bead's search visits the beads of its 3^Dim neighbour cells, about five in a
// gas at area fraction 0.5; evaluated one by one, each costs a data-dependent branch on
// "approaching?" (taken half the time, at random) and, where it is, a square root and a
// division whose latency the next branch waits for. Here the candidates are collected in
// scan order and their times computed four at once with AVX2, without branches: every lane
// computes every case and the cases are selected afterwards, so a square root and a division
// are paid per group of four. Lanes are folded into the best event so far in scan order
// with a strict "earlier than", so the partner found is the one the one-by-one scan
// finds from the same pair times (ties to the first in scan order).
//
// Arithmetic per lane: bead j's free flight to the bead's time t, then
// pair_collision_time's quadratic (kinematics.hpp), with the fused multiply-adds written
// out (fma(a, b, c) = a b + c rounded once; [x] = x rounded):
//     tau = t - t_j,  dr_k = r_i,k - fma(v_j,k, tau, r_j,k)   (k < Dim - 1),
//     dr_z = r_i,z - fma(-[[g/2] tau], tau, fma(v_j,z, tau, r_j,z)),
//     dv_k = v_i,k - v_j,k,  dv_z = v_i,z - fma(-g, tau, v_j,z),
//     b = fma(dr_z, dv_z, ... fma(dr_1, dv_1, [dr_0 dv_0])), |dr|^2 and |dv|^2 alike,
//     c = fma(-sigma, sigma, |dr|^2),
//     (dr x dv)_pq = fma(dr_p, dv_q, -[dr_q dv_p]),  2D: |dr x dv|^2 = [z z],
//     3D: |dr x dv|^2 = fma(z, z, fma(x, x, [y y])),
//     disc = fma([|dv|^2 sigma], sigma, -|dr x dv|^2),
//     tau_c = never if b >= 0; else 0 if c <= 0; else never if disc <= 0;
//             else c / (sqrt(disc) - b).
// These are exactly the operations GCC 12 emits for the one-by-one scan (scan_cell in
// ed_engine.cpp) with -march=native, where it contracts products and sums into fused
// multiply-adds (its default -ffp-contract=fast), read from the compiled code: the batch
// and the scan give the same pair times bit for bit, and the engine's trajectories are
// those of the one-by-one scan (checked on the paper's ED bed, 2D and 3D beds and gases).
// Another compiler may contract the scan differently; the batch's arithmetic stays as
// written, so the two paths could then differ in the last bit (both are correct roundings
// of the same formula).
// A periodic system's last partner (the `flagged` bead) gets never where it still touches,
// |dr|^2 <= [sigma^2] (1 + 1e-6), as in the one-by-one scan.
// Without AVX2 and FMA the same steps run one lane at a time through pair_collision_time.
//
// Candidates come one by one (add) or as a cell's slots (add_cell: the first four beads of
// a cell's list, -1 padded, as the engine keeps them for interior cells), appended without
// a branch on how many there are: the number of beads in a cell is random, and a loop
// over a cell's list mispredicted its exit at about every other cell (cachegrind's
// simulated predictor, N = 10^4 gas; with the tests for bead i and its last partner about
// once per cell, docs/ed.md "Seventh pass"). The candidates are
// evaluated when the search is finished, four at a time in the order they were added.
#include "vibrobed/core/vec.hpp"
#include "vibrobed/ed/cell_grid.hpp"
#include "vibrobed/ed/kinematics.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace vibrobed::ed {

namespace detail {
/// Byte shuffles that move the lanes set in a 4-bit mask to the front, in order.
constexpr std::array<std::array<std::uint8_t, 16>, 16> compact_lanes() {
    std::array<std::array<std::uint8_t, 16>, 16> lut{};
    for (int m = 0; m < 16; ++m) {
        int out = 0;
        for (int l = 0; l < 4; ++l)
            if (m & (1 << l)) {
                for (int b = 0; b < 4; ++b)
                    lut[static_cast<std::size_t>(m)][static_cast<std::size_t>(4 * out + b)] =
                        static_cast<std::uint8_t>(4 * l + b);
                ++out;
            }
        for (int b = 4 * out; b < 16; ++b)
            lut[static_cast<std::size_t>(m)][static_cast<std::size_t>(b)] = 0x80;
    }
    return lut;
}
alignas(16) inline constexpr auto kCompactLanes = compact_lanes();
} // namespace detail

/// Collects the candidates of one bead's pair search and keeps the earliest pair event.
/// `BeadT` is the engine's bead record (pos, vel, t, radius, counter).
template <int Dim, class BeadT> class PairBatch {
  public:
    static constexpr int kLanes = 4;

    /// Bead i's search at time t [s] from its position ri [m] and velocity vi [m/s] at t;
    /// g [m/s^2]; best_time [s] is the earliest event known so far (never: none).
    /// `flagged` is a candidate given the periodic last-partner test (-1: none).
    PairBatch(const BeadT* beads, double t, const Vec<Dim>& ri, const Vec<Dim>& vi,
              double radius_i, double g, double best_time, std::int32_t flagged = -1)
        : beads_(beads), t_(t), ri_(ri), vi_(vi), radius_i_(radius_i), g_(g),
          best_time_(best_time), flagged_(flagged) {}

    /// Adds candidate j.
    void add(std::int32_t j) {
        if (n_ == kCapacity) drain();
        idx_[static_cast<std::size_t>(n_++)] = j;
    }

    /// Adds a cell's slots in order, leaving out -1 and the beads `skip_a` and `skip_b`.
    void add_cell(const CellSlots& cell, std::int32_t skip_a, std::int32_t skip_b) {
        if (n_ > kCapacity - kCellSlots) drain();
#if defined(__AVX2__) && defined(__FMA__)
        const __m128i s = _mm_load_si128(reinterpret_cast<const __m128i*>(cell.bead.data()));
        const __m128i drop = _mm_or_si128(_mm_cmpeq_epi32(s, _mm_set1_epi32(skip_a)),
                                          _mm_cmpeq_epi32(s, _mm_set1_epi32(skip_b)));
        const __m128i keep = _mm_andnot_si128(drop, _mm_cmpgt_epi32(s, _mm_set1_epi32(-1)));
        const int m = _mm_movemask_ps(_mm_castsi128_ps(keep));
        const __m128i lut = _mm_load_si128(
            reinterpret_cast<const __m128i*>(detail::kCompactLanes[static_cast<std::size_t>(m)].data()));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(idx_.data() + n_), _mm_shuffle_epi8(s, lut));
        n_ += __builtin_popcount(static_cast<unsigned>(m));
#else
        for (const std::int32_t j : cell.bead) {
            idx_[static_cast<std::size_t>(n_)] = j;
            n_ += j >= 0 && j != skip_a && j != skip_b ? 1 : 0;
        }
#endif
    }

    /// Evaluates the candidates still pending and picks the earliest event.
    void finish() {
        int k = 0;
        for (; k + kLanes <= n_; k += kLanes) group(k, kLanes);
        if (k < n_) group(k, n_ - k);
        n_ = 0;
    }

    [[nodiscard]] double best_time() const { return best_time_; }
    /// The partner of the earliest event found by this search, or -1.
    [[nodiscard]] std::int32_t best_j() const { return best_j_; }

  private:
    /// Room for this many candidates (a search has about five; crowded cells, such as an
    /// open bed's overflow row, are evaluated in parts).
    static constexpr int kCapacity = 64;

    /// Evaluates the complete groups of four and keeps the rest (the same groups as one
    /// evaluation of everything at the end).
    void drain() {
        int k = 0;
        for (; k + kLanes <= n_; k += kLanes) group(k, kLanes);
        for (int l = k; l < n_; ++l)
            idx_[static_cast<std::size_t>(l - k)] = idx_[static_cast<std::size_t>(l)];
        n_ -= k;
    }
    /// Evaluates the `count` (1..4) candidates from idx_[first] on.
    void group(int first, int count);

    /// A 2D record laid out as x, y, vx, vy, t, radius (EdBead<2>), read by vector loads.
    static constexpr bool kPackedDisk =
        Dim == 2 && offsetof(BeadT, pos) == 0 && offsetof(BeadT, vel) == 2 * sizeof(double) &&
        offsetof(BeadT, t) == 4 * sizeof(double) &&
        offsetof(BeadT, radius) == 5 * sizeof(double);

    const BeadT* beads_;
    double t_;
    Vec<Dim> ri_;
    Vec<Dim> vi_;
    double radius_i_;
    double g_;
    double best_time_;
    std::int32_t flagged_;
    std::int32_t best_j_ = -1;
    int n_ = 0;
    // (kCellSlots spare entries: add_cell stores a whole vector. Left uninitialised:
    // entries past n_ are never used; a partial group's spare lanes are masked.)
    std::array<std::int32_t, kCapacity + kCellSlots> idx_;
};

#if defined(__AVX2__) && defined(__FMA__)

template <int Dim, class BeadT>
[[gnu::always_inline]] inline void PairBatch<Dim, BeadT>::group(int first, int count) {
    constexpr int Z = Dim - 1;
    const std::int32_t* const idx = idx_.data() + first;
    // Unused lanes repeat the first candidate and are masked out at the end.
    std::array<const BeadT*, kLanes> b;
    for (int l = 0; l < kLanes; ++l)
        b[static_cast<std::size_t>(l)] = beads_ + idx[l < count ? l : 0];
    auto lanes = [&](auto get) {
        return _mm256_set_pd(get(*b[3]), get(*b[2]), get(*b[1]), get(*b[0]));
    };
    // The four beads' fields as one vector each.
    __m256d pos[Dim];
    __m256d vel[Dim];
    __m256d tj;
    __m256d rj;
    if constexpr (kPackedDisk) {
        // A disk's record starts with x, y, vx, vy, t, radius: four rows of four doubles
        // and four of two, transposed.
        __m256d row[kLanes];
        __m128d tr[kLanes];
        for (std::size_t l = 0; l < kLanes; ++l) {
            row[l] = _mm256_loadu_pd(b[l]->pos.c.data());
            tr[l] = _mm_loadu_pd(&b[l]->t);
        }
        const __m256d t0 = _mm256_unpacklo_pd(row[0], row[1]);
        const __m256d t1 = _mm256_unpackhi_pd(row[0], row[1]);
        const __m256d t2 = _mm256_unpacklo_pd(row[2], row[3]);
        const __m256d t3 = _mm256_unpackhi_pd(row[2], row[3]);
        pos[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
        vel[0] = _mm256_permute2f128_pd(t0, t2, 0x31);
        pos[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
        vel[1] = _mm256_permute2f128_pd(t1, t3, 0x31);
        const __m256d u0 = _mm256_insertf128_pd(_mm256_castpd128_pd256(tr[0]), tr[2], 1);
        const __m256d u1 = _mm256_insertf128_pd(_mm256_castpd128_pd256(tr[1]), tr[3], 1);
        tj = _mm256_unpacklo_pd(u0, u1);
        rj = _mm256_unpackhi_pd(u0, u1);
    } else {
        for (int k = 0; k < Dim; ++k) {
            pos[k] = lanes([k](const BeadT& x) { return x.pos[k]; });
            vel[k] = lanes([k](const BeadT& x) { return x.vel[k]; });
        }
        tj = lanes([](const BeadT& x) { return x.t; });
        rj = lanes([](const BeadT& x) { return x.radius; });
    }
    const __m256d t = _mm256_set1_pd(t_);
    const __m256d tau = _mm256_sub_pd(t, tj);
    const __m256d sigma = _mm256_add_pd(_mm256_set1_pd(radius_i_), rj);
    // (The fused multiply-adds are spelled out where GCC 12 fuses the scalar code with
    // -march=native, so that both give the same bits; see the header comment.)
    __m256d dr[Dim];
    __m256d dv[Dim];
    for (int k = 0; k < Dim; ++k) {
        __m256d pj = _mm256_fmadd_pd(vel[k], tau, pos[k]);
        __m256d vj = vel[k];
        if (k == Z) {
            const __m256d half_g_tau = _mm256_mul_pd(_mm256_set1_pd(0.5 * g_), tau);
            pj = _mm256_fnmadd_pd(half_g_tau, tau, pj);
            vj = _mm256_fnmadd_pd(_mm256_set1_pd(g_), tau, vel[k]);
        }
        dr[k] = _mm256_sub_pd(_mm256_set1_pd(ri_[k]), pj);
        dv[k] = _mm256_sub_pd(_mm256_set1_pd(vi_[k]), vj);
    }
    __m256d bb = _mm256_mul_pd(dr[0], dv[0]);
    __m256d r2 = _mm256_mul_pd(dr[0], dr[0]);
    __m256d a = _mm256_mul_pd(dv[0], dv[0]);
    for (int k = 1; k < Dim; ++k) {
        bb = _mm256_fmadd_pd(dr[k], dv[k], bb);
        r2 = _mm256_fmadd_pd(dr[k], dr[k], r2);
        a = _mm256_fmadd_pd(dv[k], dv[k], a);
    }
    const __m256d sigma2 = _mm256_mul_pd(sigma, sigma);
    const __m256d c = _mm256_fnmadd_pd(sigma, sigma, r2);
    // dr_p dv_q - dr_q dv_p
    auto cross = [&](int p, int q) {
        return _mm256_fmsub_pd(dr[p], dv[q], _mm256_mul_pd(dr[q], dv[p]));
    };
    __m256d cross2;
    if constexpr (Dim == 2) {
        const __m256d z = cross(0, 1);
        cross2 = _mm256_mul_pd(z, z);
    } else if constexpr (Dim == 3) {
        const __m256d x = cross(1, 2);
        const __m256d y = cross(2, 0);
        const __m256d z = cross(0, 1);
        cross2 = _mm256_fmadd_pd(z, z, _mm256_fmadd_pd(x, x, _mm256_mul_pd(y, y)));
    } else {
        cross2 = _mm256_setzero_pd();
    }
    const __m256d disc = _mm256_fmsub_pd(_mm256_mul_pd(a, sigma), sigma, cross2);
    const __m256d zero = _mm256_setzero_pd();
    const __m256d inf = _mm256_set1_pd(never);
    const __m256d root = _mm256_sqrt_pd(_mm256_max_pd(disc, zero));
    __m256d tp = _mm256_div_pd(c, _mm256_sub_pd(root, bb));
    tp = _mm256_blendv_pd(tp, inf, _mm256_cmp_pd(disc, zero, _CMP_LE_OQ));
    tp = _mm256_blendv_pd(tp, zero, _mm256_cmp_pd(c, zero, _CMP_LE_OQ));
    tp = _mm256_blendv_pd(tp, inf, _mm256_cmp_pd(bb, zero, _CMP_GE_OQ));
    // The flagged bead's lanes (unused lanes repeat lane 0 and are masked below).
    const __m256d last = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm_cmpeq_epi32(
        _mm_loadu_si128(reinterpret_cast<const __m128i*>(idx)), _mm_set1_epi32(flagged_))));
    const __m256d touching =
        _mm256_cmp_pd(r2, _mm256_mul_pd(sigma2, _mm256_set1_pd(1.0 + 1e-6)), _CMP_LE_OQ);
    tp = _mm256_blendv_pd(tp, inf, _mm256_and_pd(last, touching));
    __m256d tt = _mm256_add_pd(t, tp);
    const __m256d unused = _mm256_castsi256_pd(
        _mm256_set_epi64x(count > 3 ? 0 : -1, count > 2 ? 0 : -1, count > 1 ? 0 : -1, 0));
    tt = _mm256_blendv_pd(tt, inf, unused);
    // The earliest lane; it replaces the best so far only if strictly earlier, and among
    // equal lanes the first in scan order wins, as in a one-by-one scan.
    const __m256d sw = _mm256_min_pd(tt, _mm256_permute_pd(tt, 0b0101));
    const __m256d mn = _mm256_min_pd(sw, _mm256_permute2f128_pd(sw, sw, 0x01));
    const double m = _mm256_cvtsd_f64(mn);
    if (m < best_time_) {
        const int mask = _mm256_movemask_pd(_mm256_cmp_pd(tt, mn, _CMP_EQ_OQ));
        best_time_ = m;
        best_j_ = idx[__builtin_ctz(static_cast<unsigned>(mask))];
    }
}

#else

template <int Dim, class BeadT>
[[gnu::always_inline]] inline void PairBatch<Dim, BeadT>::group(int first, int count) {
    for (int l = first; l < first + count; ++l) {
        const BeadT& bj = beads_[idx_[static_cast<std::size_t>(l)]];
        const double tau = t_ - bj.t;
        Vec<Dim> dr;
        Vec<Dim> dv;
        for (int k = 0; k < Dim - 1; ++k) {
            dr[k] = ri_[k] - (bj.pos[k] + bj.vel[k] * tau);
            dv[k] = vi_[k] - bj.vel[k];
        }
        dr.z() = ri_.z() - flight_height(bj.pos.z(), bj.vel.z(), g_, tau);
        dv.z() = vi_.z() - flight_vertical_velocity(bj.vel.z(), g_, tau);
        const double sigma = radius_i_ + bj.radius;
        const double tp = idx_[static_cast<std::size_t>(l)] == flagged_ &&
                                  norm2(dr) <= sigma * sigma * (1.0 + 1e-6)
                              ? never
                              : pair_collision_time(dr, dv, sigma);
        if (t_ + tp < best_time_) {
            best_time_ = t_ + tp;
            best_j_ = idx_[static_cast<std::size_t>(l)];
        }
    }
}

#endif

} // namespace vibrobed::ed

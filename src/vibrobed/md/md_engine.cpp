#include "vibrobed/md/md_engine.hpp"

#include "vibrobed/core/assert.hpp"
#include "vibrobed/core/error.hpp"
#include "vibrobed/core/fp_env.hpp"
#include "vibrobed/md/cylinder_wall.hpp"
#include "vibrobed/md/gear5.hpp"
#include "vibrobed/md/parallel_for.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <omp.h>

namespace vibrobed {

double md_automatic_timestep(const Scenario& s, double initial_speed_bound) {
    return md_min_contact_time(s, initial_speed_bound) / (50.0 * md_tangential_frequency_ratio(s));
}

double md_resolve_timestep(const Scenario& s, const MdOptions& o, double sample_interval,
                           double initial_speed_bound) {
    const double requested =
        o.timestep > 0.0 ? o.timestep : md_automatic_timestep(s, initial_speed_bound);
    if (!(sample_interval > 0.0)) return requested;
    const double steps = std::ceil(sample_interval / requested * (1.0 - 1e-12));
    return sample_interval / std::max(1.0, steps);
}

template <int Dim> double initial_speed_bound(const ParticleState<Dim>& init, double g) {
    double v = 0.0, z = 0.0;
    for (std::size_t i = 0; i < init.size(); ++i) {
        v = std::max(v, norm(init.velocity[i]));
        z = std::max(z, init.position[i].z());
    }
    return v + std::sqrt(2.0 * g * std::max(z, 0.0));
}

namespace {

constexpr std::uint64_t kCancelCheckSteps = 256;

/// The unit vector sign * e_axis: the inward normal of a flat wall or the plate.
template <int Dim> constexpr Vec<Dim> axis_normal(int axis, double sign) {
    Vec<Dim> n{};
    n[static_cast<std::size_t>(axis)] = sign;
    return n;
}

/// Positions farther than this from the origin [m] mean a bead has left any physical
/// container; they are refused before they reach the neighbour search.
constexpr double kPositionLimit = 1e12;

} // namespace

// Threads. Range t of the storage order, [B_t, B_t+1), belongs to thread t; its pairs are the
// rows of its beads (partners j > i). A bead's sum is complete once every row touching it has
// been evaluated, and its position is read only by those rows. Where every such row is in
// the bead's own range (nearly all beads, since beads are kept in cell order), one sweep in
// storage order evaluates a block of rows, adds the walls and at once integrates the block's
// beads: the integrator's arrays are touched once per step, while they are in the cache, and
// contributions are added in pair order as they come, exactly as a single thread adds them.
// A bead touched by rows of another range is deferred: every pair touching it keeps its
// result in a slot, its walls are kept per face, and after a barrier its thread adds them in
// pair order (then face order) and integrates it. The contact energy is added per block of
// md_energy_block beads (its rows, then its walls), the block sums in block order; maxima
// and counts need no order. The number of threads only moves the B_t, never an order.
// Every contribution is added with mul_add, so that no compiler contraction can make the
// gathered sums differ from those added as they come.

template <int Dim>
MdEngine<Dim>::MdEngine(const Scenario& scenario, const MdOptions& options,
                        const ParticleState<Dim>& init)
    : MdEngine(scenario, options, init, MdState<Dim>{}) {}

template <int Dim>
MdEngine<Dim>::MdEngine(const Scenario& scenario, const MdOptions& options,
                        const ParticleState<Dim>& init, MdState<Dim> restored) {
    MdParams<Dim>& p = params_;
    p.scenario = scenario;
    p.options = options;
    p.contact = make_md_contact_model(scenario);
    law_ = p.contact.law();
    p.n = init.size();
    p.dt = options.timestep;
    if (!(p.dt > 0.0)) throw std::invalid_argument("MdEngine: options.timestep must be > 0");
    const std::size_t n = p.n;
    if (n >= (std::size_t{1} << 31))
        throw std::invalid_argument("MdEngine: at most 2^31 - 1 beads");
    p.diameter = init.diameter;
    p.mass = init.mass;
    p.radius.resize(n);
    p.inv_mass.resize(n);
    p.inertia.resize(n);
    p.inv_inertia.resize(n);
    p.wall.resize(n);
    const double q = scenario.particles.inertia_factor;
    for (std::size_t i = 0; i < n; ++i) {
        p.radius[i] = 0.5 * p.diameter[i];
        p.inv_mass[i] = 1.0 / p.mass[i];
        p.inertia[i] = q * p.mass[i] * p.radius[i] * p.radius[i];
        p.inv_inertia[i] = 1.0 / p.inertia[i];
        p.wall[i] = p.contact.wall(p.mass[i], p.radius[i]);
    }
    p.domain = periodic_domain<Dim>(scenario.box);
    shifts_ = image_shifts(p.domain);
    p.skin = options.skin > 0.0 ? options.skin : md_automatic_skin(Dim, scenario.particles.diameter);
    p.rebuild_threshold = 0.5 * p.skin / std::sqrt(static_cast<double>(Dim));
    const double w = scenario.drive.angular_frequency();
    p.rot_sin = std::sin(w * p.dt);
    p.rot_cos = std::cos(w * p.dt);
    p.integrate_spin = p.contact.frictional && Dim > 1;
    threads_ = options.threads > 0 ? options.threads
                                   : static_cast<std::size_t>(std::max(1, omp_get_num_procs()));

    if (!restored.r[0].empty()) {
        check_restored(restored);
        state_ = std::move(restored);
        if (state_.order.size() != n) {
            state_.order.resize(n);
            for (std::size_t k = 0; k < n; ++k) state_.order[k] = static_cast<std::uint32_t>(k);
        }
        make_beads();
        make_partition();
        return;
    }
    // A fresh state from the initial positions, velocities and spins.
    MdState<Dim>& st = state_;
    st.order.resize(n);
    for (std::size_t k = 0; k < n; ++k) st.order[k] = static_cast<std::uint32_t>(k);
    make_beads();
    const std::size_t nd = n * Dim;
    const bool gear = options.integrator == Integrator::gear5;
    for (auto& a : st.r) a.assign(nd, 0.0);
    st.acc.assign(nd, 0.0);
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < Dim; ++k) {
            st.r[0][i * Dim + k] = init.position[i][k];
            st.r[1][i * Dim + k] = init.velocity[i][k] * (gear ? p.dt : 1.0);
        }
    const std::size_t ns = n * S;
    const bool spins_given = init.spin.size() == n;
    if (p.integrate_spin) {
        for (auto& a : st.w) a.assign(ns, 0.0);
        st.ang_acc.assign(ns, 0.0);
    } else {
        st.w[0].assign(ns, 0.0);
    }
    if (spins_given)
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < S; ++c)
                st.w[0][i * S + c] = init.spin[i][c] * (p.integrate_spin && gear ? p.dt : 1.0);
    st.wall_contact.assign(n, 0);
    if (p.contact.frictional) st.wall_spring.assign(n * md_wall_faces<Dim>, Vec<Dim>{});
    build_neighbours();
    // Initial accelerations; contacts present at t = 0 are not counted as collisions and do
    // not advance the tangential springs.
    double zp = 0.0, vp = 0.0;
    plate_at_step(0, zp, vp);
    std::visit(
        [&](const auto& law) {
            const Motion m{st.r[0].data(), st.r[1].data(), st.w[0].data(),
                           gear ? 1.0 / p.dt : 1.0, zp, vp, false};
            (void)force_pass<Finish::none>(law, m);
        },
        law_);
    st.collisions = {};
    if (gear) {
        for (std::size_t m = 0; m < nd; ++m) st.r[2][m] = 0.5 * p.dt * p.dt * st.acc[m];
        gear5_predict_all(st.r[0].data(), st.r[1].data(), st.r[2].data(), st.r[3].data(),
                          st.r[4].data(), st.r[5].data(), nd);
        if (p.integrate_spin) {
            for (std::size_t m = 0; m < ns; ++m) st.w[1][m] = 0.5 * p.dt * p.dt * st.ang_acc[m];
            // Predict the rates (the angle is not kept): the same Taylor shift as for r1..r5.
            for (std::size_t m = 0; m < ns; ++m) {
                const double a1 = st.w[0][m], a2 = st.w[1][m], a3 = st.w[2][m],
                             a4 = st.w[3][m], a5 = st.w[4][m];
                st.w[0][m] = a1 + 2.0 * a2 + 3.0 * a3 + 4.0 * a4 + 5.0 * a5;
                st.w[1][m] = a2 + 3.0 * a3 + 6.0 * a4 + 10.0 * a5;
                st.w[2][m] = a3 + 4.0 * a4 + 10.0 * a5;
                st.w[3][m] = a4 + 5.0 * a5;
            }
        }
    }
}

template <int Dim> void MdEngine<Dim>::make_beads() {
    const auto& p = params_;
    const auto& order = state_.order;
    const std::size_t n = p.n;
    Beads& b = beads_;
    b.diameter.resize(n);
    b.radius.resize(n);
    b.mass.resize(n);
    b.inv_mass.resize(n);
    b.inv_inertia.resize(n);
    b.wall.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = order[k];
        b.diameter[k] = p.diameter[i];
        b.radius[k] = p.radius[i];
        b.mass[k] = p.mass[i];
        b.inv_mass[k] = p.inv_mass[i];
        b.inv_inertia[k] = p.inv_inertia[i];
        b.wall[k] = p.wall[i];
    }
}

template <int Dim> void MdEngine<Dim>::plate_at_step(std::uint64_t k, double& zp, double& vp) {
    const auto& s = params_.scenario;
    if (!s.box.has_plate()) {
        zp = vp = 0.0;
        return;
    }
    MdState<Dim>& st = state_;
    const double w = s.drive.angular_frequency();
    // sin/cos by an exact rotation, resynchronised with std::sin/std::cos every 1024 steps
    // (and whenever steps are not taken in order).
    if (k % 1024 == 0 || k != st.plate_step + 1) {
        const double phase = w * (static_cast<double>(k) * params_.dt);
        st.plate_sin = std::sin(phase);
        st.plate_cos = std::cos(phase);
    } else {
        const double sn = st.plate_sin * params_.rot_cos + st.plate_cos * params_.rot_sin;
        const double cs = st.plate_cos * params_.rot_cos - st.plate_sin * params_.rot_sin;
        st.plate_sin = sn;
        st.plate_cos = cs;
    }
    st.plate_step = k;
    zp = s.drive.amplitude * st.plate_sin;
    vp = s.drive.amplitude * w * st.plate_cos;
}

namespace {

/// v[k * stride .. (k + 1) * stride) = old v[perm[k] * stride ..], for every storage position k.
template <class T>
void permute_beads(std::vector<T>& v, std::size_t stride, const std::vector<std::uint32_t>& perm,
                   std::size_t threads) {
    const std::size_t n = perm.size();
    if (v.size() != n * stride || stride == 0) return;
    std::vector<T> out(v.size());
    parallel_for(threads, n, [&](std::size_t k) {
        const std::size_t from = perm[k] * stride;
        for (std::size_t c = 0; c < stride; ++c) out[k * stride + c] = v[from + c];
    });
    v.swap(out);
}

} // namespace

template <int Dim> void MdEngine<Dim>::build_neighbours() {
    MdState<Dim>& st = state_;
    const auto& p = params_;
    const std::size_t n = p.n;
    const std::size_t nd = n * Dim;
    const std::size_t work = std::min(threads_, std::max<std::size_t>(
                                                    1, n / std::max<std::size_t>(
                                                               1, p.options.min_beads_per_thread)));
    const std::size_t nt = work;
    const auto ndl = static_cast<long>(nd);
    // A non-finite or absurdly distant bead never reaches the cell search (the first such
    // coordinate is reported).
    std::vector<long> first_bad(nt, ndl);
    parallel_for(nt, nt, [&](std::size_t t) {
        const std::size_t m0 = t * nd / nt, m1 = (t + 1) * nd / nt;
        for (std::size_t m = m0; m < m1; ++m)
            if (!(std::abs(st.r[0][m]) < kPositionLimit)) {
                first_bad[t] = static_cast<long>(m);
                break;
            }
    });
    const long bad = *std::min_element(first_bad.begin(), first_bad.end());
    if (bad < ndl) {
        const auto m = static_cast<std::size_t>(bad);
        throw SimulationError(fmt::format(
            "MD: bead {} has coordinate {} = {} m (non-finite or beyond {:g} m) at t = {} s: "
            "the state ran away (a time step too long for the speeds, or an unphysical "
            "initial speed)",
            st.order[m / Dim], m % Dim, st.r[0][m], kPositionLimit, time()));
    }
    // Wrap periodic coordinates into [0, period).
    if (p.domain.any_periodic()) {
        double* x = st.r[0].data();
        parallel_for(nt, nt, [&](std::size_t t) {
            for (std::size_t m = t * nd / nt; m < (t + 1) * nd / nt; ++m)
                x[m] = p.domain.wrap(static_cast<int>(m % Dim), x[m]);
        });
    }
    // The previous list, for the history hand-over.
    old_start_.swap(st.pair_start);
    old_partner_.swap(st.pair_partner);
    old_contact_.swap(st.pair_contact);
    old_spring_.swap(st.pair_spring);
    const std::size_t every = p.options.reorder_interval;
    if (every > 0 && n >= p.options.reorder_min_beads && st.builds % every == 0) reorder();
    st.reference = st.r[0];
    cells_.find_rows(st.r[0].data(), n, beads_.diameter.data(), p.skin, p.domain, work,
                     st.pair_start, st.pair_partner, st.pair_image);
    // Keep the contact flags and springs of pairs that stay in the list (rows sorted by
    // partner): history survives rebuilds.
    const std::size_t np = st.pair_partner.size();
    st.pair_contact.assign(np, 0);
    const bool springs = p.contact.frictional;
    if (springs) st.pair_spring.assign(np, Vec<Dim>{});
    if (old_start_.size() == n + 1) {
        parallel_for(nt, n, [&](std::size_t i) {
            std::uint32_t o = old_start_[i];
            const std::uint32_t oe = old_start_[i + 1];
            for (std::uint32_t q = st.pair_start[i]; q < st.pair_start[i + 1] && o < oe; ++q) {
                const std::uint32_t j = st.pair_partner[q];
                while (o < oe && old_partner_[o] < j) ++o;
                if (o < oe && old_partner_[o] == j) {
                    st.pair_contact[q] = old_contact_[o];
                    if (springs) st.pair_spring[q] = old_spring_[o];
                }
            }
        });
    }
    ++st.builds;
    make_partition();
    check_state();
}

template <int Dim> void MdEngine<Dim>::reorder() {
    MdState<Dim>& st = state_;
    const auto& p = params_;
    const std::size_t n = p.n;
    const std::size_t nt = std::min(threads_, std::max<std::size_t>(
        1, n / std::max<std::size_t>(1, p.options.min_beads_per_thread)));
    std::vector<std::uint32_t> perm;
    const double dmax = *std::max_element(beads_.diameter.begin(), beads_.diameter.end());
    cells_.cell_order(st.r[0].data(), n, dmax + p.skin, p.domain, perm);
    bool identity = true;
    for (std::size_t k = 0; k < n && identity; ++k) identity = perm[k] == k;
    if (identity) return;
    for (auto& a : st.r) permute_beads(a, Dim, perm, nt);
    for (auto& a : st.w) permute_beads(a, S, perm, nt);
    permute_beads(st.acc, Dim, perm, nt);
    permute_beads(st.ang_acc, S, perm, nt);
    permute_beads(st.wall_contact, 1, perm, nt);
    permute_beads(st.wall_spring, md_wall_faces<Dim>, perm, nt);
    permute_beads(st.order, 1, perm, nt);
    make_beads();
    // The previous list in the new numbering: pair (i, j) becomes (min, max) of the new
    // positions; when the two swap roles the spring of the first relative to the second
    // changes sign.
    if (old_start_.size() != n + 1) return;
    std::vector<std::uint32_t> inv(n);
    for (std::size_t k = 0; k < n; ++k) inv[perm[k]] = static_cast<std::uint32_t>(k);
    const bool springs = !old_spring_.empty();
    const std::size_t np = old_partner_.size();
    std::vector<std::uint32_t> start(n + 1, 0), partner(np);
    std::vector<std::uint8_t> contact(np);
    std::vector<Vec<Dim>> spring(springs ? np : 0);
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t q = old_start_[i]; q < old_start_[i + 1]; ++q)
            ++start[std::min(inv[i], inv[old_partner_[q]]) + 1];
    for (std::size_t k = 0; k < n; ++k) start[k + 1] += start[k];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t q = old_start_[i]; q < old_start_[i + 1]; ++q) {
            const std::uint32_t a = inv[i], b = inv[old_partner_[q]];
            const std::uint32_t slot = fill[std::min(a, b)]++;
            partner[slot] = std::max(a, b);
            contact[slot] = old_contact_[q];
            if (springs) spring[slot] = a < b ? old_spring_[q] : -old_spring_[q];
        }
    // Rows by partner (insertion sort: rows are short).
    for (std::size_t k = 0; k < n; ++k)
        for (std::uint32_t q = start[k] + 1; q < start[k + 1]; ++q)
            for (std::uint32_t u = q; u > start[k] && partner[u - 1] > partner[u]; --u) {
                std::swap(partner[u - 1], partner[u]);
                std::swap(contact[u - 1], contact[u]);
                if (springs) std::swap(spring[u - 1], spring[u]);
            }
    old_start_.swap(start);
    old_partner_.swap(partner);
    old_contact_.swap(contact);
    old_spring_.swap(spring);
}

template <int Dim> void MdEngine<Dim>::make_partition() {
    const auto& p = params_;
    const MdState<Dim>& st = state_;
    const std::size_t n = p.n;
    const std::size_t blocks = std::max<std::size_t>(1, (n + md_energy_block - 1) / md_energy_block);
    block_energy_.assign(blocks, 0.0);
    const std::size_t ranges = std::min(
        {threads_, std::max<std::size_t>(1, n / std::max<std::size_t>(1, p.options.min_beads_per_thread)),
         blocks});
    Partition& pt = part_;
    pt.ranges = ranges;
    pt.begin.resize(ranges + 1);
    for (std::size_t t = 0; t < ranges; ++t) pt.begin[t] = t * blocks / ranges * md_energy_block;
    pt.begin[ranges] = n;
    pt.deferred.assign(n, kNone);
    pt.row_slot.assign(n, kNone);
    pt.deferred_begin.assign(ranges + 1, 0);
    pt.deferred_beads.clear();
    pt.lower_start.assign(1, 0);
    pt.lower_pair.clear();
    pt.lower_slot.clear();
    pt.slots = 0;
    range_results_.assign(ranges, RangeResult{});
    deferred_walls_.clear();
    // How far each block's rows reach (their accelerations must start from gravity before
    // the block's rows add to them), within the block's range.
    pt.block_reach.resize(blocks);
    for (std::size_t t = 0; t < ranges; ++t)
        for (std::size_t b = pt.begin[t]; b < pt.begin[t + 1]; b += md_energy_block) {
            const std::size_t e = std::min(b + md_energy_block, pt.begin[t + 1]);
            std::size_t reach = e;
            for (std::size_t i = b; i < e; ++i)
                if (st.pair_start[i + 1] > st.pair_start[i])
                    reach = std::max<std::size_t>(reach, st.pair_partner[st.pair_start[i + 1] - 1] + 1);
            pt.block_reach[b / md_energy_block] =
                static_cast<std::uint32_t>(std::min(reach, pt.begin[t + 1]));
        }
    pt.pair_row.resize(st.pair_start[n]);
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t q = st.pair_start[i]; q < st.pair_start[i + 1]; ++q)
            pt.pair_row[q] = static_cast<std::uint32_t>(i);
    if (ranges == 1) {
        slots_.clear();
        make_wall_list();
        return;
    }
    const std::uint32_t* const start = st.pair_start.data();
    const std::uint32_t* const partner = st.pair_partner.data();
    const int nt = static_cast<int>(ranges);
    const auto nr = static_cast<long>(ranges);
    // Beads touched by rows of an earlier range (partners lie after the row's bead).
    std::vector<std::vector<std::uint32_t>> touched(ranges), deferred(ranges);
#pragma omp parallel for num_threads(nt) schedule(static)
    for (long tl = 0; tl < nr; ++tl) {
        const auto t = static_cast<std::size_t>(tl);
        const std::size_t end = pt.begin[t + 1];
        for (std::size_t i = pt.begin[t]; i < end; ++i)
            for (std::uint32_t q = start[i]; q < start[i + 1]; ++q)
                if (partner[q] >= end) touched[t].push_back(partner[q]);
    }
    for (const auto& list : touched)
        for (const std::uint32_t j : list) pt.deferred[j] = 0;
    // Number them range by range, in bead order.
#pragma omp parallel for num_threads(nt) schedule(static)
    for (long tl = 0; tl < nr; ++tl) {
        const auto t = static_cast<std::size_t>(tl);
        for (std::size_t i = pt.begin[t]; i < pt.begin[t + 1]; ++i)
            if (pt.deferred[i] == 0) deferred[t].push_back(static_cast<std::uint32_t>(i));
    }
    for (std::size_t t = 0; t < ranges; ++t) {
        pt.deferred_begin[t] = pt.deferred_beads.size();
        pt.deferred_beads.insert(pt.deferred_beads.end(), deferred[t].begin(), deferred[t].end());
    }
    pt.deferred_begin[ranges] = pt.deferred_beads.size();
    const std::size_t nd = pt.deferred_beads.size();
    for (std::size_t d = 0; d < nd; ++d) pt.deferred[pt.deferred_beads[d]] = static_cast<std::uint32_t>(d);
    // Rows whose results are kept: those of deferred beads and those touching one; every
    // pair touching a deferred bead, in pair order.
    struct Entry {
        std::uint32_t q, row, bead;
    };
    std::vector<std::vector<Entry>> entries(ranges);
    std::vector<std::size_t> range_slots(ranges + 1, 0);
#pragma omp parallel for num_threads(nt) schedule(static)
    for (long tl = 0; tl < nr; ++tl) {
        const auto t = static_cast<std::size_t>(tl);
        std::size_t slots = 0;
        for (std::size_t i = pt.begin[t]; i < pt.begin[t + 1]; ++i) {
            bool keep = pt.deferred[i] != kNone;
            for (std::uint32_t q = start[i]; q < start[i + 1]; ++q)
                if (pt.deferred[partner[q]] != kNone) {
                    entries[t].push_back({q, static_cast<std::uint32_t>(i), partner[q]});
                    keep = true;
                }
            if (keep) {
                pt.row_slot[i] = static_cast<std::uint32_t>(slots); // offset within the range
                slots += start[i + 1] - start[i];
            }
        }
        range_slots[t + 1] = slots;
    }
    for (std::size_t t = 0; t < ranges; ++t) range_slots[t + 1] += range_slots[t];
#pragma omp parallel for num_threads(nt) schedule(static)
    for (long tl = 0; tl < nr; ++tl) {
        const auto t = static_cast<std::size_t>(tl);
        for (std::size_t i = pt.begin[t]; i < pt.begin[t + 1]; ++i)
            if (pt.row_slot[i] != kNone)
                pt.row_slot[i] += static_cast<std::uint32_t>(range_slots[t]);
    }
    pt.slots = range_slots[ranges];
    if (pt.slots >= kNone) throw std::length_error("MdEngine: too many deferred pairs");
    // Lower pairs of each deferred bead: the entries in pair order (ranges in order).
    pt.lower_start.assign(nd + 1, 0);
    for (const auto& list : entries)
        for (const Entry& e : list) ++pt.lower_start[pt.deferred[e.bead] + 1];
    for (std::size_t d = 0; d < nd; ++d) pt.lower_start[d + 1] += pt.lower_start[d];
    pt.lower_pair.resize(pt.lower_start[nd]);
    pt.lower_slot.resize(pt.lower_start[nd]);
    std::vector<std::uint32_t> fill(pt.lower_start.begin(), pt.lower_start.end() - 1);
    for (const auto& list : entries)
        for (const Entry& e : list) {
            const std::uint32_t u = fill[pt.deferred[e.bead]]++;
            pt.lower_pair[u] = e.q;
            pt.lower_slot[u] = pt.row_slot[e.row] + (e.q - start[e.row]);
        }
    slots_.resize(pt.slots);
    deferred_walls_.resize(nd);
    make_wall_list();
}

template <int Dim> void MdEngine<Dim>::make_wall_list() {
    const auto& p = params_;
    const MdState<Dim>& st = state_;
    const auto& box = p.scenario.box;
    Partition& pt = part_;
    const std::size_t n = p.n;
    const std::size_t blocks = std::max<std::size_t>(1, (n + md_energy_block - 1) / md_energy_block);
    const bool cylinder = Dim == 3 && box.cylinder();
    const bool walls = !box.periodic_sides() && !cylinder;
    const bool plate = box.has_plate(), lid = box.has_lid();
    // From the current positions. Until the next list build every coordinate stays within
    // the rebuild threshold skin/(2 sqrt(Dim)) of its reference (Verlet: by one step more),
    // so a bead's distance to a face changes by at most `drift` from what it is now: twice
    // the threshold, times sqrt(2) for the distance from the cylinder's axis. The margin
    // leaves a quarter skin more (at least the skin: 1D, whose drift is the skin, gets
    // 1.25 skins). The plate is taken where it is now, with half a skin more; step_with
    // makes the list anew once the plate has moved half a skin from there.
    const double drift = 2.0 * p.rebuild_threshold * (cylinder ? std::sqrt(2.0) : 1.0);
    const double margin = std::max(p.skin, drift + 0.25 * p.skin);
    const double zp = plate ? p.scenario.drive.position(time()) : 0.0;
    pt.wall_plate = zp;
    const double* const x = st.r[0].data();
    pt.wall_start.assign(blocks + 1, 0);
    pt.wall_beads.clear();
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t e = std::min(n, (b + 1) * md_energy_block);
        for (std::size_t i = b * md_energy_block; i < e; ++i) {
            const double reach = beads_.radius[i] + margin;
            bool near = pt.deferred[i] != kNone;
            if (walls)
                for (int k = 0; k < Dim - 1; ++k) {
                    const double xk = x[i * Dim + k];
                    near = near || xk < reach || xk > box.extent(k) - reach;
                }
            if constexpr (Dim == 3)
                if (cylinder) {
                    const double dx = x[i * 3] - box.axis(), dy = x[i * 3 + 1] - box.axis();
                    const double inner = box.radius - reach;
                    near = near || inner <= 0.0 || dx * dx + dy * dy > inner * inner;
                }
            const double z = x[i * Dim + Dim - 1];
            near = near || (plate && z - zp < reach + 0.5 * margin) ||
                   (lid && z > box.height - reach);
            if (near) pt.wall_beads.push_back(static_cast<std::uint32_t>(i));
        }
        pt.wall_start[b + 1] = static_cast<std::uint32_t>(pt.wall_beads.size());
    }
}

namespace {

/// a * b + c, fused where the machine has FMA. Every contribution to an acceleration is added
/// with it, wherever it is added (a contraction left to the compiler could differ between two
/// such places, and with it the bits between thread counts).
inline double mul_add(double a, double b, double c) {
#if defined(__FMA__)
    return std::fma(a, b, c);
#else
    return a * b + c;
#endif
}

} // namespace

template <int Dim>
template <typename MdEngine<Dim>::Finish F, class Law>
double MdEngine<Dim>::force_pass(const Law& law, const Motion& m) {
    MdState<Dim>& st = state_;
    const std::size_t ranges = part_.ranges;
    for (auto& r : range_results_) r = RangeResult{};
    if (ranges == 1) {
        sweep_range<F, false>(law, m, 0, range_results_[0]);
    } else {
#pragma omp parallel num_threads(static_cast<int>(ranges))
        {
            const FlushDenormals ftz;
            const auto threads = static_cast<std::size_t>(omp_get_num_threads());
            const auto id = static_cast<std::size_t>(omp_get_thread_num());
            for (std::size_t t = id; t < ranges; t += threads)
                sweep_range<F, true>(law, m, t, range_results_[t]);
#pragma omp barrier
            for (std::size_t t = id; t < ranges; t += threads)
                finish_deferred<F>(law, t, range_results_[t]);
        }
    }
    double energy = 0.0;
    for (const double e : block_energy_) energy += e;
    double max_overlap = st.max_overlap, max_displacement = 0.0;
    for (const auto& r : range_results_) {
        max_overlap = std::max(max_overlap, r.max_overlap);
        max_displacement = std::max(max_displacement, r.max_displacement);
        st.collisions.pair += r.new_pairs;
        st.collisions.plate += r.plate_hits;
        st.collisions.wall += r.wall_hits;
    }
    st.elastic_energy = energy;
    st.max_overlap = max_overlap;
    return max_displacement;
}

template <int Dim>
template <typename MdEngine<Dim>::Finish F, bool Split, class Law>
void MdEngine<Dim>::sweep_range(const Law& law, const Motion& m, std::size_t t,
                                RangeResult& out) {
    MdState<Dim>& st = state_;
    const auto& p = params_;
    const Partition& pt = part_;
    constexpr bool torque = Law::has_torque;
    constexpr bool history = Law::has_history;
    const std::size_t b0 = pt.begin[t], b1 = pt.begin[t + 1];
    const double g = p.scenario.gravity;
    const double dt = p.dt;
    // Raw pointers in locals: the uint8_t stores of the contact flags may alias anything, and
    // would otherwise make the compiler reload every vector's data pointer after each one.
    double* const a = st.acc.data();
    double* const alpha = torque ? st.ang_acc.data() : nullptr;
    const double* const pos = m.pos;
    const double* const vel = m.vel;
    const double* const spin = m.spin;
    const double vscale = m.vscale;
    const std::uint32_t* const start = st.pair_start.data();
    const std::uint32_t* const partner = st.pair_partner.data();
    const std::uint8_t* const image = st.pair_image.data();
    std::uint8_t* const in_contact = st.pair_contact.data();
    Vec<Dim>* const spring = history ? st.pair_spring.data() : nullptr;
    std::uint8_t* const touching = st.wall_contact.data();
    const double* const radius = beads_.radius.data();
    const double* const inv_mass = beads_.inv_mass.data();
    const double* const inv_inertia = beads_.inv_inertia.data();
    const Vec<Dim>* const shifts = shifts_.data();
    PairResult* const slots = slots_.data();
    const std::uint32_t* const deferred = pt.deferred.data();
    const std::uint32_t* const row_slot = pt.row_slot.data();
    const std::uint32_t* const pair_row = pt.pair_row.data();
    const std::uint32_t* const wall_beads = pt.wall_beads.data();
    const ContactCoefficients pair_coefficients = p.contact.pair;
    const auto plate_bit = static_cast<std::uint8_t>(1u << (2 * (Dim - 1)));
    const auto& box = p.scenario.box;
    WallFrame frame{};
    frame.radius = radius;
    frame.inv_mass = inv_mass;
    frame.inv_inertia = inv_inertia;
    frame.cylinder = Dim == 3 && box.cylinder();
    frame.walls = !box.periodic_sides() && !frame.cylinder;
    for (int k = 0; k < Dim - 1; ++k) frame.L[static_cast<std::size_t>(k)] = box.extent(k);
    frame.H = box.height;
    frame.axis = box.axis();
    frame.R = box.radius;
    frame.plate = box.has_plate();
    frame.lid = box.has_lid();
    typename Law::template History<Dim> no_history{};
    double max_ov = 0.0;
    std::uint64_t new_pair = 0, plate_hits = 0, wall_hits = 0;
    auto spin_of = [&](std::size_t i) {
        Spin<Dim> w{};
        if constexpr (torque)
            for (int c = 0; c < S; ++c) w[c] = spin[i * S + c] * vscale;
        return w;
    };
    // Accelerations start from gravity (0 horizontally, -g vertically) when first touched.
    std::size_t mark = b0;
    auto start_bead = [&](std::size_t k) {
        for (int c = 0; c < Dim - 1; ++c) a[k * Dim + c] = 0.0;
        a[k * Dim + Dim - 1] = -g;
        if constexpr (torque)
            for (int c = 0; c < S; ++c) alpha[k * S + c] = 0.0;
    };
    // Pair q = (i, j): false without contact; otherwise its result.
    auto pair = [&](std::size_t i, std::size_t q, ContactResult<Dim>& res, double& energy) {
        const std::size_t j = partner[q];
        const Vec<Dim>& shift = shifts[image[q]];
        Vec<Dim> dr;
        for (int k = 0; k < Dim; ++k) dr[k] = pos[i * Dim + k] - pos[j * Dim + k] + shift[k];
        const double d2 = norm2(dr);
        const double sum = radius[i] + radius[j];
        if (d2 >= sum * sum) {
            in_contact[q] = 0;
            if constexpr (history) spring[q] = Vec<Dim>{};
            return false;
        }
        const double r = std::sqrt(d2);
        ContactPoint<Dim> cp;
        cp.normal = dr * (1.0 / r);
        cp.overlap = sum - r;
        cp.lever_i = radius[i];
        cp.lever_j = radius[j];
        cp.reduced_mass = 1.0 / (inv_mass[i] + inv_mass[j]);
        if constexpr (std::is_same_v<typename Law::normal_model, HertzTsuji>)
            cp.effective_radius = radius[i] * radius[j] / sum;
        ContactMotion<Dim> cm;
        for (int k = 0; k < Dim; ++k) cm.dv[k] = (vel[i * Dim + k] - vel[j * Dim + k]) * vscale;
        if constexpr (torque) {
            cm.w_i = spin_of(i);
            cm.w_j = spin_of(j);
        }
        if constexpr (history) {
            TangentialSpring<Dim> h{spring[q]};
            res = Law::evaluate(cp, cm, pair_coefficients, h, dt, m.update);
            spring[q] = h.xi;
        } else {
            res = Law::evaluate(cp, cm, pair_coefficients, no_history, dt, m.update);
        }
        energy += res.energy;
        max_ov = std::max(max_ov, cp.overlap);
        new_pair += (in_contact[q] == 0);
        in_contact[q] = 1;
        return true;
    };
    for (std::size_t b = b0; b < b1; b += md_energy_block) {
        const std::size_t e = std::min(b + md_energy_block, b1);
        for (const std::size_t reach = pt.block_reach[b / md_energy_block]; mark < reach; ++mark)
            start_bead(mark);
        double energy = 0.0;
        // The block's pairs in pair order (one loop over pairs, each pair's row read from
        // pair_row, so that an empty row costs nothing and every pair runs the same code
        // without a branch on the row's end).
        // Contributions to beads that are not deferred are added as they come; a row that
        // belongs to or touches a deferred bead keeps its results in slots as well.
        const std::uint32_t qe = start[e];
        for (std::uint32_t q = start[b]; q < qe; ++q) {
            const std::size_t i = pair_row[q];
            ContactResult<Dim> res;
            if (!pair(i, q, res, energy)) continue;
            bool own = true;
            if constexpr (Split) {
                const std::uint32_t slot = row_slot[i];
                if (slot != kNone)
                    slots[slot + (q - start[i])] = {res.force, res.torque_i, res.torque_j};
                own = deferred[i] == kNone;
            }
            if (own) {
                for (int k = 0; k < Dim; ++k)
                    a[i * Dim + k] = mul_add(res.force[k], inv_mass[i], a[i * Dim + k]);
                if constexpr (torque)
                    for (int c = 0; c < S; ++c)
                        alpha[i * S + c] = mul_add(res.torque_i[c], inv_inertia[i], alpha[i * S + c]);
            }
            const std::size_t j = partner[q];
            if (!Split || deferred[j] == kNone) {
                for (int k = 0; k < Dim; ++k)
                    a[j * Dim + k] = mul_add(-res.force[k], inv_mass[j], a[j * Dim + k]);
                if constexpr (torque)
                    for (int c = 0; c < S; ++c)
                        alpha[j * S + c] = mul_add(res.torque_j[c], inv_inertia[j], alpha[j * S + c]);
            }
        }
        // Walls, lid and plate: partners of infinite mass, the same law with the bead's own
        // wall coefficients (wall_contact below), tested only for the block's beads that can
        // reach one before the next rebuild (Partition::wall_beads); the others have no wall
        // contact, and their flags stay 0.
        const std::uint32_t* const wall_end = wall_beads + pt.wall_start[b / md_energy_block + 1];
        for (const std::uint32_t* w = wall_beads + pt.wall_start[b / md_energy_block]; w < wall_end;
             ++w) {
            const std::size_t i = *w;
            WallSink sink{a + i * Dim, torque ? alpha + i * S : nullptr, nullptr};
            if constexpr (Split)
                if (deferred[i] != kNone) {
                    sink.kept = &deferred_walls_[deferred[i]];
                    sink.kept->count = 0;
                }
            const std::uint8_t flags = walls_of(law, m, frame, i, energy, max_ov, sink);
            const auto started = static_cast<std::uint8_t>(flags & ~touching[i]);
            if (started) {
                plate_hits += (started & plate_bit) ? 1 : 0;
                wall_hits += static_cast<std::uint64_t>(
                    std::popcount(static_cast<unsigned>(started & ~plate_bit)));
            }
            touching[i] = flags;
        }
        block_energy_[b / md_energy_block] = energy;
        // The integrator on the beads that are not deferred, run by run.
        if constexpr (!Split) {
            out.max_displacement = std::max(out.max_displacement, finish_beads<F, Law>(b, e));
            continue;
        }
        for (std::size_t i = b; i < e;) {
            if (deferred[i] != kNone) {
                ++i;
                continue;
            }
            std::size_t k = i + 1;
            while (k < e && deferred[k] == kNone) ++k;
            out.max_displacement = std::max(out.max_displacement, finish_beads<F, Law>(i, k));
            i = k;
        }
    }
    out.max_overlap = std::max(out.max_overlap, max_ov);
    out.new_pairs += new_pair;
    out.plate_hits += plate_hits;
    out.wall_hits += wall_hits;
}

template <int Dim>
template <typename MdEngine<Dim>::Finish F, class Law>
void MdEngine<Dim>::finish_deferred(const Law&, std::size_t t, RangeResult& out) {
    MdState<Dim>& st = state_;
    const Partition& pt = part_;
    constexpr bool torque = Law::has_torque;
    const double g = params_.scenario.gravity;
    const std::size_t d0 = pt.deferred_begin[t], d1 = pt.deferred_begin[t + 1];
    for (std::size_t d = d0; d < d1; ++d) {
        const std::size_t i = pt.deferred_beads[d];
        const double inv_m = beads_.inv_mass[i];
        const double inv_i = beads_.inv_inertia[i];
        Vec<Dim> acc{};
        acc[Dim - 1] = -g;
        Spin<Dim> ang{};
        // The pair order: rows before i, then i's own row.
        for (std::uint32_t u = pt.lower_start[d]; u < pt.lower_start[d + 1]; ++u) {
            if (!st.pair_contact[pt.lower_pair[u]]) continue;
            const PairResult& s = slots_[pt.lower_slot[u]];
            for (int k = 0; k < Dim; ++k) acc[k] = mul_add(-s.force[k], inv_m, acc[k]);
            if constexpr (torque)
                for (int c = 0; c < S; ++c) ang[c] = mul_add(s.torque_j[c], inv_i, ang[c]);
        }
        const std::uint32_t q0 = st.pair_start[i];
        for (std::uint32_t q = q0; q < st.pair_start[i + 1]; ++q) {
            if (!st.pair_contact[q]) continue;
            const PairResult& s = slots_[pt.row_slot[i] + (q - q0)];
            for (int k = 0; k < Dim; ++k) acc[k] = mul_add(s.force[k], inv_m, acc[k]);
            if constexpr (torque)
                for (int c = 0; c < S; ++c) ang[c] = mul_add(s.torque_i[c], inv_i, ang[c]);
        }
        const WallResult& kept = deferred_walls_[d];
        for (int f = 0; f < kept.count; ++f) {
            const auto fs = static_cast<std::size_t>(f);
            for (int k = 0; k < Dim; ++k) acc[k] = mul_add(kept.force[fs][k], inv_m, acc[k]);
            if constexpr (torque)
                for (int c = 0; c < S; ++c) ang[c] = mul_add(kept.torque[fs][c], inv_i, ang[c]);
        }
        for (int k = 0; k < Dim; ++k) st.acc[i * Dim + k] = acc[k];
        if constexpr (torque)
            for (int c = 0; c < S; ++c) st.ang_acc[i * S + c] = ang[c];
    }
    // The integrator, run by run of consecutive beads.
    for (std::size_t d = d0; d < d1;) {
        std::size_t k = d + 1;
        while (k < d1 && pt.deferred_beads[k] == pt.deferred_beads[k - 1] + 1) ++k;
        out.max_displacement =
            std::max(out.max_displacement,
                     finish_beads<F, Law>(pt.deferred_beads[d], pt.deferred_beads[k - 1] + 1));
        d = k;
    }
}

template <int Dim>
template <typename MdEngine<Dim>::Finish F, class Law>
double MdEngine<Dim>::finish_beads(std::size_t b0, std::size_t b1) {
    if constexpr (F == Finish::none) {
        (void)b0;
        (void)b1;
        return 0.0;
    } else {
        if (b1 <= b0) return 0.0;
        MdState<Dim>& st = state_;
        const double dt = params_.dt;
        const std::size_t m0 = b0 * Dim, nm = (b1 - b0) * Dim;
        const std::size_t s0 = b0 * S, ns = (b1 - b0) * S;
        if constexpr (F == Finish::gear5) {
            const double d = gear5_correct_predict_all(
                st.r[0].data() + m0, st.r[1].data() + m0, st.r[2].data() + m0,
                st.r[3].data() + m0, st.r[4].data() + m0, st.r[5].data() + m0,
                st.acc.data() + m0, dt, st.reference.data() + m0, nm);
            if constexpr (Law::has_torque)
                gear5_correct_predict_rates(st.w[0].data() + s0, st.w[1].data() + s0,
                                            st.w[2].data() + s0, st.w[3].data() + s0,
                                            st.w[4].data() + s0, st.ang_acc.data() + s0, dt, ns);
            return d;
        } else {
            double* const v = st.r[1].data() + m0;
            const double* const aold = st.r[3].data() + m0;
            const double* const acc = st.acc.data() + m0;
            for (std::size_t k = 0; k < nm; ++k) v[k] += 0.5 * (aold[k] + acc[k]) * dt;
            if constexpr (Law::has_torque) {
                double* const w = st.w[0].data() + s0;
                const double* const alpha_old = st.w[2].data() + s0;
                const double* const alpha = st.ang_acc.data() + s0;
                for (std::size_t k = 0; k < ns; ++k) w[k] += 0.5 * (alpha_old[k] + alpha[k]) * dt;
            }
            const double* const x = st.r[0].data() + m0;
            const double* const ref = st.reference.data() + m0;
            double max_d = 0.0;
            for (std::size_t k = 0; k < nm; ++k) max_d = std::max(max_d, std::abs(x[k] - ref[k]));
            return max_d;
        }
    }
}

template <int Dim>
template <class Law>
std::uint8_t MdEngine<Dim>::walls_of(const Law& law, const Motion& m, const WallFrame& wf,
                                     std::size_t i, double& elastic, double& max_ov,
                                     WallSink& sink) {
    const double H = wf.H;
    const double* const pos = m.pos;
    const double ri = wf.radius[i];
    std::uint8_t flags = 0;
    // Adds a contact's result to the sink (kept per face for a deferred bead).
    auto add = [&](int face, double overlap, const ContactResult<Dim>& res) {
        if (sink.kept) {
            const auto f = static_cast<std::size_t>(sink.kept->count++);
            sink.kept->force[f] = res.force;
            sink.kept->torque[f] = res.torque_i;
        } else {
            const double inv_m = wf.inv_mass[i];
            for (int c = 0; c < Dim; ++c) sink.acc[c] = mul_add(res.force[c], inv_m, sink.acc[c]);
            if constexpr (Law::has_torque) {
                const double inv_i = wf.inv_inertia[i];
                for (int c = 0; c < S; ++c)
                    sink.ang_acc[c] = mul_add(res.torque_i[c], inv_i, sink.ang_acc[c]);
            }
        }
        elastic += res.energy;
        max_ov = std::max(max_ov, overlap);
        flags |= static_cast<std::uint8_t>(1u << face);
    };
    // Side walls: at x_k = 0 and x_k = L_k along every horizontal axis (the box's width and
    // depth), or, for a cylinder, the curved wall as the plane tangent at the contact point
    // (md/cylinder_wall.hpp) on face 0's bit (a cylinder has no flat side faces).
    if (wf.walls) {
        for (int k = 0; k < Dim - 1; ++k) {
            const double x = pos[i * Dim + k];
            const double L = wf.L[static_cast<std::size_t>(k)];
            if (x < ri)
                add(2 * k, ri - x,
                    wall_contact(law, m, i, 2 * k, axis_normal<Dim>(k, 1.0), ri - x, 0.0));
            else if (x > L - ri)
                add(2 * k + 1, x - (L - ri),
                    wall_contact(law, m, i, 2 * k + 1, axis_normal<Dim>(k, -1.0), x - (L - ri),
                                 0.0));
        }
    }
    if constexpr (Dim == 3) {
        // A bead with rho^2 clearly below (R - r)^2 cannot touch the curved wall: the square
        // root (a fifth of a cylinder bed's step when taken for every bead) is left to the
        // beads near it, where cylinder_wall_contact decides exactly (the margin 1e-12 keeps
        // the decision, and so the results, those of the full test).
        const double dx = pos[i * 3] - wf.axis, dy = pos[i * 3 + 1] - wf.axis;
        const double inner = wf.R - ri;
        if (wf.cylinder && (inner <= 0.0 || dx * dx + dy * dy >= inner * inner * (1.0 - 1e-12))) {
            const Vec<3> r{{pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]}};
            const CylinderWallContact cw = cylinder_wall_contact(r, ri, wf.axis, wf.R);
            if (cw.overlap > 0.0)
                add(0, cw.overlap, wall_contact(law, m, i, 0, cw.normal, cw.overlap, 0.0));
        }
    }
    const double z = pos[i * Dim + Dim - 1];
    if (wf.plate && z - m.zp < ri)
        add(2 * (Dim - 1), ri - (z - m.zp),
            wall_contact(law, m, i, 2 * (Dim - 1), axis_normal<Dim>(Dim - 1, 1.0),
                         ri - (z - m.zp), m.vp));
    if (wf.lid && z > H - ri)
        add(2 * (Dim - 1) + 1, z - (H - ri),
            wall_contact(law, m, i, 2 * (Dim - 1) + 1, axis_normal<Dim>(Dim - 1, -1.0),
                         z - (H - ri), 0.0));
    return flags;
}

template <int Dim>
template <class Law>
ContactResult<Dim> MdEngine<Dim>::wall_contact(const Law&, const Motion& m, std::size_t i,
                                               int face, const Vec<Dim>& normal, double overlap,
                                               double face_vz) {
    MdState<Dim>& st = state_;
    const auto& b = beads_;
    constexpr bool torque = Law::has_torque;
    ContactPoint<Dim> cp;
    cp.normal = normal;
    cp.overlap = overlap;
    cp.lever_i = b.radius[i];
    cp.lever_j = 0.0;
    cp.reduced_mass = b.mass[i];
    cp.effective_radius = b.radius[i];
    ContactMotion<Dim> cm;
    for (int c = 0; c < Dim; ++c) cm.dv[c] = m.vel[i * Dim + c] * m.vscale;
    cm.dv[Dim - 1] -= face_vz;
    if constexpr (torque)
        for (int c = 0; c < S; ++c) cm.w_i[c] = m.spin[i * S + c] * m.vscale;
    ContactResult<Dim> res;
    if constexpr (Law::has_history) {
        Vec<Dim>& xi = st.wall_spring[i * md_wall_faces<Dim> + face];
        if (!(st.wall_contact[i] & (1u << face))) xi = Vec<Dim>{}; // a new contact
        TangentialSpring<Dim> h{xi};
        res = Law::evaluate(cp, cm, b.wall[i], h, params_.dt, m.update);
        xi = h.xi;
    } else {
        NoHistory h;
        res = Law::evaluate(cp, cm, b.wall[i], h, params_.dt, m.update);
    }
    return res;
}

template <int Dim> void MdEngine<Dim>::step() {
    const FlushDenormals ftz;
    std::visit([&](const auto& law) { step_with(law); }, law_);
}

template <int Dim>
template <class Law>
void MdEngine<Dim>::step_with(const Law& law) {
    MdState<Dim>& st = state_;
    const auto& p = params_;
    const double dt = p.dt;
    double zp = 0.0, vp = 0.0;
    plate_at_step(st.step + 1, zp, vp);
    double max_disp = 0.0;
    if (p.options.integrator == Integrator::gear5) {
        // st.r holds the prediction for this step: forces there, then correct and predict,
        // bead by bead as the sweep completes them.
        const Motion m{st.r[0].data(), st.r[1].data(), st.w[0].data(), 1.0 / dt, zp, vp, true};
        max_disp = force_pass<Finish::gear5>(law, m);
    } else {
        const std::size_t nd = p.n * Dim;
        const std::size_t ns = p.n * S;
        double *x = st.r[0].data(), *v = st.r[1].data(), *vpred = st.r[2].data(),
               *aold = st.r[3].data();
        const double* acc = st.acc.data();
        for (std::size_t m = 0; m < nd; ++m) {
            x[m] += v[m] * dt + 0.5 * acc[m] * dt * dt;
            vpred[m] = v[m] + acc[m] * dt;
            aold[m] = acc[m];
        }
        double* w = st.w[0].data();
        double* wpred = Law::has_torque ? st.w[1].data() : w;
        if constexpr (Law::has_torque) {
            double* alpha_old = st.w[2].data();
            for (std::size_t m = 0; m < ns; ++m) {
                wpred[m] = w[m] + st.ang_acc[m] * dt;
                alpha_old[m] = st.ang_acc[m];
            }
        }
        const Motion m{x, vpred, wpred, 1.0, zp, vp, true};
        max_disp = force_pass<Finish::verlet>(law, m);
    }
    ++st.step;
    if (max_disp > p.rebuild_threshold)
        build_neighbours();
    else if (std::abs(zp - part_.wall_plate) > 0.5 * p.skin)
        make_wall_list(); // the plate has moved half a skin since the wall list was made
}

template <int Dim> void MdEngine<Dim>::advance_to(double t) {
    const double dt = params_.dt;
    const auto target = static_cast<std::uint64_t>(std::llround(t / dt));
    VIBROBED_ASSERT(std::abs(static_cast<double>(target) * dt - t) <= 1e-6 * dt + 1e-12 * std::abs(t),
                    "MD sample time is not a multiple of the time step");
    const FlushDenormals ftz;
    std::visit(
        [&](const auto& law) {
            while (state_.step < target) {
                step_with(law);
                if (cancel_ && state_.step % kCancelCheckSteps == 0 && cancel_->requested())
                    throw Cancelled(cancel_->reason());
            }
        },
        law_);
    check_state();
}

template <int Dim> void MdEngine<Dim>::check_restored(const MdState<Dim>& s) const {
    const auto& p = params_;
    const std::size_t n = p.n, nd = n * Dim, ns = n * S;
    auto need = [](bool ok, const char* field, std::size_t got, std::size_t want) {
        if (!ok)
            throw std::invalid_argument(fmt::format(
                "MD state: {} has {} entries where {} are expected", field, got, want));
    };
    auto sized = [&](const auto& v, const char* field, std::size_t want) {
        need(v.size() == want, field, v.size(), want);
    };
    for (const auto& a : s.r) sized(a, "r", nd);
    sized(s.acc, "acc", nd);
    sized(s.reference, "reference", nd);
    sized(s.w[0], "w", ns);
    if (p.integrate_spin) {
        for (const auto& a : s.w) sized(a, "w", ns);
        sized(s.ang_acc, "ang_acc", ns);
    }
    if (!s.order.empty()) {
        sized(s.order, "order", n);
        std::vector<char> seen(n, 0);
        for (const std::uint32_t k : s.order) {
            if (k >= n || seen[k])
                throw std::invalid_argument("MD state: order is not a permutation of the beads");
            seen[k] = 1;
        }
    }
    sized(s.pair_start, "pair_start", n + 1);
    const std::size_t pairs = s.pair_partner.size();
    sized(s.pair_image, "pair_image", pairs);
    sized(s.pair_contact, "pair_contact", pairs);
    if (p.contact.frictional) sized(s.pair_spring, "pair_spring", pairs);
    if (s.pair_start.front() != 0 || s.pair_start.back() != pairs)
        throw std::invalid_argument("MD state: pair_start does not span the pair list");
    for (std::size_t k = 0; k < n; ++k) {
        if (s.pair_start[k + 1] < s.pair_start[k])
            throw std::invalid_argument("MD state: pair_start decreases");
        for (std::uint32_t q = s.pair_start[k]; q < s.pair_start[k + 1]; ++q)
            if (s.pair_partner[q] <= k || s.pair_partner[q] >= n || s.pair_image[q] >= shifts_.size())
                throw std::invalid_argument(fmt::format(
                    "MD state: pair {} (bead {}) has partner {} or image {} out of range", q, k,
                    s.pair_partner[q], s.pair_image[q]));
    }
    sized(s.wall_contact, "wall_contact", n);
    if (p.contact.frictional) sized(s.wall_spring, "wall_spring", n * md_wall_faces<Dim>);
}

template <int Dim> void MdEngine<Dim>::check_state() const {
    for (double x : state_.r[0])
        if (!std::isfinite(x))
            throw SimulationError(fmt::format("MD state became non-finite at t = {} s", time()));
    const double dmin = *std::min_element(params_.diameter.begin(), params_.diameter.end());
    if (state_.max_overlap > 0.5 * dmin)
        throw SimulationError(fmt::format(
            "penetration {:.3g} m exceeds half a bead diameter at t = {} s: beads pass "
            "through each other; use a shorter contact.contact_time",
            state_.max_overlap, time()));
}

template <int Dim> Snapshot<Dim> MdEngine<Dim>::snapshot() const {
    const auto& p = params_;
    const auto& st = state_;
    Snapshot<Dim> s;
    s.time = time();
    const std::size_t n = p.n;
    s.position.resize(n);
    s.velocity.resize(n);
    s.spin.resize(n);
    const bool gear = p.options.integrator == Integrator::gear5;
    // Storage position k holds input bead order[k]; the snapshot is in input order.
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = st.order[k];
        for (int c = 0; c < Dim; ++c) {
            const std::size_t m = k * Dim + c;
            double x = st.r[0][m], v = st.r[1][m];
            if (gear) {
                // st.r holds the prediction for the next step; undo it for the state now.
                gear5_unpredict(st.r[0][m], st.r[1][m], st.r[2][m], st.r[3][m], st.r[4][m],
                                st.r[5][m], x, v);
                v /= p.dt;
            }
            s.position[i][c] = p.domain.wrap(c, x);
            s.velocity[i][c] = v;
        }
        for (int c = 0; c < S; ++c) {
            const std::size_t m = k * S + c;
            double w = st.w[0][m];
            if (p.integrate_spin && gear)
                w = gear5_unpredict_rate(st.w[0][m], st.w[1][m], st.w[2][m], st.w[3][m],
                                         st.w[4][m]) /
                    p.dt;
            s.spin[i][c] = w;
        }
    }
    s.diameter = p.diameter;
    s.mass = p.mass;
    s.inertia = p.inertia;
    if (p.scenario.box.has_plate()) {
        s.plate_position = p.scenario.drive.position(s.time);
        s.plate_velocity = p.scenario.drive.velocity(s.time);
    }
    s.elastic_energy = st.elastic_energy;
    return s;
}

template <int Dim> EngineStats MdEngine<Dim>::stats() const {
    EngineStats out;
    out.collisions = state_.collisions;
    out.max_overlap = state_.max_overlap;
    out.extra = {{"steps", static_cast<double>(state_.step)},
                 {"neighbour_list_builds", static_cast<double>(state_.builds)},
                 {"neighbour_pairs", static_cast<double>(state_.pair_partner.size())}};
    return out;
}

template double initial_speed_bound<1>(const ParticleState<1>&, double);
template double initial_speed_bound<2>(const ParticleState<2>&, double);
template double initial_speed_bound<3>(const ParticleState<3>&, double);
template class MdEngine<1>;
template class MdEngine<2>;
template class MdEngine<3>;

} // namespace vibrobed

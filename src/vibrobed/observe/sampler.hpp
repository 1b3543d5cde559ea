#pragma once
// The measurement protocol, identical for every engine (paper section II.C): let the plate
// perform transient cycles, then sample the system at plate phases t = t0 + (k + j/S)/f
// for measure cycles k and S samples per cycle, j = 0 being phase zero (plate at z = 0,
// moving up).
#include "vibrobed/core/cancel.hpp"
#include "vibrobed/observe/block_average.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/observe/density_profile.hpp"
#include "vibrobed/observe/engine.hpp"
#include "vibrobed/observe/rotation.hpp"

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace vibrobed {

struct SamplingPlan {
    /// Cycle period T = 1/f [s].
    double period = 0.0;
    std::size_t transient_cycles = 0;
    std::size_t measure_cycles = 0;
    /// Samples per cycle S (>= 1); the first of each cycle is at phase zero.
    std::size_t samples_per_cycle = 1;
    /// Gravity g [m/s^2] for the potential energy m g z.
    double gravity = 0.0;
    std::size_t profile_bins = 100;
    /// Initial histogram range [m]; it doubles as needed.
    double profile_initial_height = 0.02;
    /// Accumulate the profile from every sample (true) or from phase zero only (false).
    bool profile_all_phases = false;
    /// Call the frame callback every this many measurement cycles (0 = never).
    std::size_t snapshot_interval = 0;
};

/// One row of the per-cycle time series, taken at phase zero of the cycle.
struct CycleRecord {
    std::size_t cycle = 0;         ///< measurement cycle index k
    double time = 0.0;             ///< t [s]
    double com_height = 0.0;       ///< h_cm [m] at phase zero
    double cycle_mean_height = 0.0;///< h_cm averaged over the cycle's S samples [m]
    double kinetic_energy = 0.0;   ///< E_kin [J] at phase zero
    double potential_energy = 0.0; ///< E_pot = sum m g z [J] at phase zero
    /// Collisions during the cycle that ends here (unknown for LAMMPS runs).
    std::optional<CollisionCounts> collisions;
    /// Largest penetration seen so far [m] (unknown for LAMMPS runs).
    std::optional<double> max_overlap;
};

struct Measurement {
    BlockEstimate com_height_phase0; ///< h_cm at phase zero [m]
    BlockEstimate com_height_mean;   ///< h_cm averaged over all phases [m]
    double kinetic_energy = 0.0;     ///< time average of E_kin [J]
    double potential_energy = 0.0;   ///< time average of sum m g z [J]
    double elastic_energy = 0.0;     ///< time average of the contact springs' energy [J]
    double mean_square_speed = 0.0;  ///< time average of <v^2> [m^2/s^2]
    RotationSample rotation;         ///< time averages of the rotational observables
    DensityProfile profile{100, 0.02, true};
    CollisionCounts collisions;      ///< during the measurement
    double transient_max_overlap = 0.0; ///< largest penetration before the measurement [m]
    double measured_time = 0.0;      ///< length of the measurement [s]
    std::size_t samples = 0;
    std::vector<CycleRecord> cycles;
};

/// Kinetic energy sum m v^2 / 2 [J].
template <int Dim> double kinetic_energy(const Snapshot<Dim>& s) {
    double e = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) e += 0.5 * s.mass[i] * norm2(s.velocity[i]);
    return e;
}
/// Gravitational energy sum m g z [J], z from the plate's mean position.
template <int Dim> double potential_energy(const Snapshot<Dim>& s, double g) {
    double e = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) e += s.mass[i] * g * s.position[i].z();
    return e;
}
template <int Dim> double mean_square_speed(const Snapshot<Dim>& s) {
    double v2 = 0.0;
    for (const auto& v : s.velocity) v2 += norm2(v);
    return s.size() ? v2 / static_cast<double>(s.size()) : 0.0;
}

/// The time [s] of sample j (0 <= j < S; j = 0 is phase zero) of measured cycle k:
/// t = t0 + (k + j/S) T with t0 = transient_cycles T, computed with one fused multiply-add
/// (std::fma), so the value is the same in every translation unit and with any compiler
/// flags (a plain a + b * c may or may not be contracted to an FMA). Who steps an engine by
/// hand to the run's sample times (the Python binding) uses this function.
inline double sample_time(const SamplingPlan& plan, std::size_t k, std::size_t j) {
    const double T = plan.period;
    const double t0 = static_cast<double>(plan.transient_cycles) * T;
    const double phase =
        static_cast<double>(k) + static_cast<double>(j) / static_cast<double>(plan.samples_per_cycle);
    return std::fma(phase, T, t0);
}

/// Throws Cancelled if a stop was requested on the token (null: never).
inline void throw_if_cancelled(const CancelToken* cancel) {
    if (cancel && cancel->requested()) throw Cancelled(cancel->reason());
}

/// Runs the protocol on any engine. on_frame(snapshot, cycle) is called at phase zero of
/// every snapshot_interval-th measurement cycle (and at its start); on_progress(fraction)
/// after every cycle, transient included. The cancel token (may be null) is checked before
/// every transient cycle and every sample: once requested, sample() throws Cancelled and
/// the engine is left at the last time it was advanced to.
template <Engine E, class OnFrame, class OnProgress>
Measurement sample(E& engine, const SamplingPlan& plan, OnFrame&& on_frame,
                   OnProgress&& on_progress, const CancelToken* cancel = nullptr) {
    const double T = plan.period;
    const std::size_t S = plan.samples_per_cycle;
    const std::size_t total_cycles = plan.transient_cycles + plan.measure_cycles;
    for (std::size_t c = 1; c <= plan.transient_cycles; ++c) {
        throw_if_cancelled(cancel);
        engine.advance_to(static_cast<double>(c) * T);
        on_progress(static_cast<double>(c) / static_cast<double>(total_cycles));
    }
    Measurement m;
    m.profile = DensityProfile(plan.profile_bins, plan.profile_initial_height, true);
    // The largest penetration is reported for the measurement alone (the transient from the
    // initial packing can hit harder than the steady state); engines that track it reset it.
    m.transient_max_overlap = engine.stats().max_overlap;
    if constexpr (requires { engine.reset_peak_overlap(); }) engine.reset_peak_overlap();
    const CollisionCounts c0 = engine.stats().collisions;
    CollisionCounts c_prev = c0;
    std::vector<double> h0_series;
    std::vector<double> hmean_series;
    h0_series.reserve(plan.measure_cycles);
    hmean_series.reserve(plan.measure_cycles);
    double sum_ek = 0.0, sum_ep = 0.0, sum_el = 0.0, sum_v2 = 0.0;
    RotationSample sum_rot;
    CycleRecord rec;
    double cycle_sum = 0.0;
    const std::size_t n_samples = plan.measure_cycles * S;
    for (std::size_t k = 0; k <= n_samples; ++k) {
        // Sample k is at t0 + k T / S; k = n_samples closes the last cycle (phase zero).
        const std::size_t cycle = k / S;
        const std::size_t j = k % S;
        const double t = sample_time(plan, cycle, j);
        throw_if_cancelled(cancel);
        engine.advance_to(t);
        const auto snap = engine.snapshot();
        const double h = com_height(snap);
        const double ek = kinetic_energy(snap);
        const double ep = potential_energy(snap, plan.gravity);
        if (j == 0) {
            if (k > 0) {
                // Close the previous cycle.
                rec.cycle_mean_height = cycle_sum / static_cast<double>(S);
                hmean_series.push_back(rec.cycle_mean_height);
                const auto stats = engine.stats();
                rec.collisions = stats.collisions - c_prev;
                c_prev = stats.collisions;
                rec.max_overlap = stats.max_overlap;
                m.cycles.push_back(rec);
                on_progress(static_cast<double>(plan.transient_cycles + cycle) /
                            static_cast<double>(total_cycles));
            }
            if (k == n_samples) {
                // The closing phase-zero instant belongs to no further cycle.
                if (plan.snapshot_interval > 0 && cycle % plan.snapshot_interval == 0)
                    on_frame(snap, cycle);
                break;
            }
            rec = CycleRecord{};
            rec.cycle = cycle;
            rec.time = t;
            rec.com_height = h;
            rec.kinetic_energy = ek;
            rec.potential_energy = ep;
            cycle_sum = 0.0;
            h0_series.push_back(h);
            if (plan.snapshot_interval > 0 && cycle % plan.snapshot_interval == 0)
                on_frame(snap, cycle);
        }
        cycle_sum += h;
        if (j == 0 || plan.profile_all_phases) m.profile.add(snap);
        sum_ek += ek;
        sum_ep += ep;
        sum_el += snap.elastic_energy;
        sum_v2 += mean_square_speed(snap);
        const RotationSample rot = rotation_sample(snap);
        sum_rot.rotational_energy += rot.rotational_energy;
        sum_rot.translational_temperature += rot.translational_temperature;
        sum_rot.rotational_temperature += rot.rotational_temperature;
        sum_rot.mean_spin += rot.mean_spin;
        sum_rot.mean_square_spin += rot.mean_square_spin;
        ++m.samples;
    }
    const double ns = m.samples ? static_cast<double>(m.samples) : 1.0;
    m.kinetic_energy = sum_ek / ns;
    m.potential_energy = sum_ep / ns;
    m.elastic_energy = sum_el / ns;
    m.mean_square_speed = sum_v2 / ns;
    m.rotation = {sum_rot.rotational_energy / ns, sum_rot.translational_temperature / ns,
                  sum_rot.rotational_temperature / ns, sum_rot.mean_spin / ns,
                  sum_rot.mean_square_spin / ns};
    // Errors stay unknown (nullopt) with fewer than min_blocks_for_error measured cycles.
    m.com_height_phase0 = block_average(h0_series);
    m.com_height_mean = block_average(hmean_series);
    m.collisions = engine.stats().collisions - c0;
    m.measured_time = static_cast<double>(plan.measure_cycles) * T;
    return m;
}

} // namespace vibrobed

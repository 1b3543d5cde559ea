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
#include <cstdint>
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
    /// An extended run reopens at the closing instant of the shorter one, whose frame was
    /// handed out then: true when it was not (the trajectory starts with the extension).
    bool frame_on_reopen = false;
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
    /// The fields for checkpoints (io/checkpoint.hpp).
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("cycle", s.cycle);
        f("time", s.time);
        f("com_height", s.com_height);
        f("cycle_mean_height", s.cycle_mean_height);
        f("kinetic_energy", s.kinetic_energy);
        f("potential_energy", s.potential_energy);
        f("collisions", s.collisions);
        f("max_overlap", s.max_overlap);
    }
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

/// Where the protocol stands and what it has accumulated: with the engine's state, all a
/// checkpoint needs to continue the measurement bit for bit (io/checkpoint.hpp). Updated
/// only after whole cycles of the transient and whole samples of the measurement.
struct SamplerState {
    std::uint64_t transient_done = 0; ///< transient cycles completed
    bool measuring = false;           ///< the measurement has begun (c0 and the overlap set)
    std::uint64_t next_sample = 0;    ///< index k of the next measurement sample
    /// Sample next_sample has closed its cycle already (a finished run stops there; a run
    /// extended to more cycles takes the sample again and opens the next cycle with it).
    bool cycle_closed = false;
    double transient_max_overlap = 0.0; ///< [m]
    CollisionCounts c0, c_prev;         ///< engine counts at the start, at the last cycle end
    std::vector<double> h0_series, hmean_series; ///< [m]
    double sum_ek = 0.0, sum_ep = 0.0, sum_el = 0.0, sum_v2 = 0.0;
    RotationSample sum_rot;
    CycleRecord rec;        ///< the cycle being measured
    double cycle_sum = 0.0; ///< sum of h_cm over its samples so far [m]
    DensityProfile profile{100, 0.02, true};
    std::uint64_t samples = 0;
    std::vector<CycleRecord> cycles;

    /// Measured cycles completed.
    [[nodiscard]] std::size_t measured_cycles() const { return cycles.size(); }

    /// Every field, in order (checkpoints). A field added above must be added here.
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("transient_done", s.transient_done);
        f("measuring", s.measuring);
        f("next_sample", s.next_sample);
        f("cycle_closed", s.cycle_closed);
        f("transient_max_overlap", s.transient_max_overlap);
        f("c0", s.c0);
        f("c_prev", s.c_prev);
        f("h0_series", s.h0_series);
        f("hmean_series", s.hmean_series);
        f("sum_ek", s.sum_ek);
        f("sum_ep", s.sum_ep);
        f("sum_el", s.sum_el);
        f("sum_v2", s.sum_v2);
        f("sum_rot", s.sum_rot);
        f("rec", s.rec);
        f("cycle_sum", s.cycle_sum);
        f("profile", s.profile);
        f("samples", s.samples);
        f("cycles", s.cycles);
    }
};

/// The measurement so far (complete once every sample is taken). Its collisions are those
/// of the measured cycles completed, the interval measured_time covers (a run stopped within
/// a cycle has counted part of that cycle's collisions, which t_ev would set against a time
/// without them).
inline Measurement measurement_of(const SamplerState& st, const SamplingPlan& plan) {
    Measurement m;
    m.profile = st.profile;
    m.transient_max_overlap = st.transient_max_overlap;
    m.samples = static_cast<std::size_t>(st.samples);
    m.cycles = st.cycles;
    const double ns = m.samples ? static_cast<double>(m.samples) : 1.0;
    m.kinetic_energy = st.sum_ek / ns;
    m.potential_energy = st.sum_ep / ns;
    m.elastic_energy = st.sum_el / ns;
    m.mean_square_speed = st.sum_v2 / ns;
    m.rotation = {st.sum_rot.rotational_energy / ns, st.sum_rot.translational_temperature / ns,
                  st.sum_rot.rotational_temperature / ns, st.sum_rot.mean_spin / ns,
                  st.sum_rot.mean_square_spin / ns};
    // Errors stay unknown (nullopt) with fewer than min_blocks_for_error measured cycles.
    m.com_height_phase0 = block_average(st.h0_series);
    m.com_height_mean = block_average(st.hmean_series);
    if (st.measuring) m.collisions = st.c_prev - st.c0;
    m.measured_time = static_cast<double>(st.cycles.size()) * plan.period;
    return m;
}

/// Runs the protocol on any engine from where st stands (a fresh SamplerState: from the
/// start) to its end. on_frame(snapshot, cycle) is called at phase zero of every
/// snapshot_interval-th measurement cycle (and at its start); on_progress(fraction) after
/// every cycle, transient included; on_cycle(st) after every whole cycle, when st and the
/// engine may be saved (transient: at the cycle's end; measurement: after the phase-zero
/// sample that opens the next cycle). The cancel token (may be null) is checked before
/// every transient cycle and every sample: once requested, Cancelled is thrown and st
/// describes where the engine was last advanced to (every completed sample in it).
template <Engine E, class OnFrame, class OnProgress, class OnCycle>
void sample_from(E& engine, const SamplingPlan& plan, SamplerState& st, OnFrame&& on_frame,
                 OnProgress&& on_progress, OnCycle&& on_cycle,
                 const CancelToken* cancel = nullptr) {
    const double T = plan.period;
    const std::size_t S = plan.samples_per_cycle;
    const std::size_t total_cycles = plan.transient_cycles + plan.measure_cycles;
    while (st.transient_done < plan.transient_cycles) {
        throw_if_cancelled(cancel);
        const std::size_t c = static_cast<std::size_t>(st.transient_done) + 1;
        engine.advance_to(static_cast<double>(c) * T);
        st.transient_done = c;
        on_progress(static_cast<double>(c) / static_cast<double>(total_cycles));
        on_cycle(static_cast<const SamplerState&>(st));
    }
    if (!st.measuring) {
        st.profile = DensityProfile(plan.profile_bins, plan.profile_initial_height, true);
        // The largest penetration is reported for the measurement alone (the transient from
        // the initial packing can hit harder than the steady state); engines that track it
        // reset it.
        st.transient_max_overlap = engine.stats().max_overlap;
        if constexpr (requires { engine.reset_peak_overlap(); }) engine.reset_peak_overlap();
        st.c0 = engine.stats().collisions;
        st.c_prev = st.c0;
        st.h0_series.reserve(plan.measure_cycles);
        st.hmean_series.reserve(plan.measure_cycles);
        st.measuring = true;
    }
    const std::size_t n_samples = plan.measure_cycles * S;
    for (std::size_t k = static_cast<std::size_t>(st.next_sample); k <= n_samples; ++k) {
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
        const bool framed = plan.snapshot_interval > 0 && cycle % plan.snapshot_interval == 0;
        if (j == 0) {
            const bool reopened = st.cycle_closed;
            if (k > 0 && !reopened) {
                // Close the previous cycle.
                st.rec.cycle_mean_height = st.cycle_sum / static_cast<double>(S);
                st.hmean_series.push_back(st.rec.cycle_mean_height);
                const auto stats = engine.stats();
                st.rec.collisions = stats.collisions - st.c_prev;
                st.c_prev = stats.collisions;
                st.rec.max_overlap = stats.max_overlap;
                st.cycles.push_back(st.rec);
            }
            if (k == n_samples) {
                // The closing phase-zero instant belongs to no further cycle.
                if (framed && !reopened) on_frame(snap, cycle);
                st.next_sample = k;
                st.cycle_closed = true;
                if (k > 0 && !reopened)
                    on_progress(static_cast<double>(plan.transient_cycles + cycle) /
                                static_cast<double>(total_cycles));
                break;
            }
            st.cycle_closed = false;
            st.rec = CycleRecord{};
            st.rec.cycle = cycle;
            st.rec.time = t;
            st.rec.com_height = h;
            st.rec.kinetic_energy = ek;
            st.rec.potential_energy = ep;
            st.cycle_sum = 0.0;
            st.h0_series.push_back(h);
            if (framed && (!reopened || plan.frame_on_reopen)) on_frame(snap, cycle);
        }
        st.cycle_sum += h;
        if (j == 0 || plan.profile_all_phases) st.profile.add(snap);
        st.sum_ek += ek;
        st.sum_ep += ep;
        st.sum_el += snap.elastic_energy;
        st.sum_v2 += mean_square_speed(snap);
        const RotationSample rot = rotation_sample(snap);
        st.sum_rot.rotational_energy += rot.rotational_energy;
        st.sum_rot.translational_temperature += rot.translational_temperature;
        st.sum_rot.rotational_temperature += rot.rotational_temperature;
        st.sum_rot.mean_spin += rot.mean_spin;
        st.sum_rot.mean_square_spin += rot.mean_square_spin;
        ++st.samples;
        st.next_sample = k + 1;
        if (j == 0) {
            if (k > 0)
                on_progress(static_cast<double>(plan.transient_cycles + cycle) /
                            static_cast<double>(total_cycles));
            on_cycle(static_cast<const SamplerState&>(st));
        }
    }
}

/// Runs the whole protocol on any engine and returns the measurement (sample_from from the
/// start, without saving).
template <Engine E, class OnFrame, class OnProgress>
Measurement sample(E& engine, const SamplingPlan& plan, OnFrame&& on_frame,
                   OnProgress&& on_progress, const CancelToken* cancel = nullptr) {
    SamplerState st;
    sample_from(engine, plan, st, on_frame, on_progress, [](const SamplerState&) {}, cancel);
    return measurement_of(st, plan);
}

} // namespace vibrobed

#pragma once
// Rotational observables of a snapshot: the energy in the spins, translational and
// rotational granular temperatures, and spin statistics (Luding, Huthmann, McNamara &
// Zippelius, PRE 58, 3416 (1998): T_tr = <m v'^2>/D, T_rot = <I w^2>/D_rot, in J per degree
// of freedom, v' the velocity relative to the centre-of-mass velocity).
#include "vibrobed/observe/snapshot.hpp"

#include <cstddef>

namespace vibrobed {

/// What a snapshot contributes to the rotational observables.
struct RotationSample {
    double rotational_energy = 0.0;        ///< sum I w^2 / 2 [J]
    double translational_temperature = 0.0;///< T_tr = (1/N) sum m |v - v_cm|^2 / D [J]
    double rotational_temperature = 0.0;   ///< T_rot = (1/N) sum I |w|^2 / D_rot [J]
    double mean_spin = 0.0;                ///< (1/N) sum w (2D; 3D: its z component) [1/s]
    double mean_square_spin = 0.0;         ///< (1/N) sum |w|^2 [1/s^2]
    /// The fields for checkpoints (io/checkpoint.hpp).
    template <class Self, class F> static void fields(Self& s, F&& f) {
        f("rotational_energy", s.rotational_energy);
        f("translational_temperature", s.translational_temperature);
        f("rotational_temperature", s.rotational_temperature);
        f("mean_spin", s.mean_spin);
        f("mean_square_spin", s.mean_square_spin);
    }
};

/// The rotational observables of a snapshot; spins absent (empty) count as zero. D_rot = 1
/// in 2D and 3 in 3D; in 1D there is no rotation (every field 0).
template <int Dim> RotationSample rotation_sample(const Snapshot<Dim>& s) {
    RotationSample out;
    const std::size_t n = s.size();
    if (n == 0) return out;
    Vec<Dim> p{};
    double m_total = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        p += s.velocity[i] * s.mass[i];
        m_total += s.mass[i];
    }
    const Vec<Dim> v_cm = p * (1.0 / m_total);
    double tr = 0.0;
    for (std::size_t i = 0; i < n; ++i) tr += s.mass[i] * norm2(s.velocity[i] - v_cm);
    const double inv_n = 1.0 / static_cast<double>(n);
    out.translational_temperature = tr * inv_n / Dim;
    constexpr int dof_rot = spin_components<Dim>;
    if constexpr (dof_rot > 0) {
        if (s.spin.size() == n && s.inertia.size() == n) {
            double rot = 0.0, w2 = 0.0, w = 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                const double wi2 = spin_norm2<Dim>(s.spin[i]);
                rot += s.inertia[i] * wi2;
                w2 += wi2;
                w += s.spin[i][dof_rot - 1];
            }
            out.rotational_energy = 0.5 * rot;
            out.rotational_temperature = rot * inv_n / dof_rot;
            out.mean_spin = w * inv_n;
            out.mean_square_spin = w2 * inv_n;
        }
    }
    return out;
}

} // namespace vibrobed

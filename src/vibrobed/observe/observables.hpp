#pragma once
// The results of one run as typed values: the observables (the top level of summary.json),
// the derived parameters of the configuration, and the engine's diagnostics. Every field
// has its unit and symbol here and in docs/FORMATS.md, which is the schema; io/summary.hpp
// turns these structs into JSON and back. A new result is added once, as a field here
// (with its line in docs/FORMATS.md and in io/summary.cpp).
#include "vibrobed/core/engine_kind.hpp"
#include "vibrobed/observe/engine.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vibrobed {

/// The measured observables of a run (paper section II.C; docs/FORMATS.md, summary.json).
/// An error is std::nullopt when it is unknown (fewer than min_blocks_for_error measured
/// cycles, observe/block_average.hpp); JSON writes it as null and the CLI as "n/a". The
/// other optional fields are unknown when the engine does not report them: LAMMPS runs
/// (docs/lammps.md) give no collision counts, largest penetration or contact energy.
struct Observables {
    /// h_cm [m]: mean bead-centre height at phase zero (t = k/f), over the measured cycles.
    double h_cm_phase0 = 0.0;
    /// Block-averaged standard error of h_cm_phase0 [m].
    std::optional<double> h_cm_phase0_error;
    /// <h_cm> [m]: time average over all samples_per_cycle phases.
    double h_cm_mean = 0.0;
    /// Block-averaged standard error of h_cm_mean over per-cycle means [m].
    std::optional<double> h_cm_mean_error;
    /// h_cm0 [m]: resting height of the densest layered packing on the container's floor
    /// (Eq. 14 in 2D, N d0/2 for the column; observe/resting_height.hpp).
    double h_cm0 = 0.0;
    /// Delta h = h_cm - h_cm0 [m] at phase zero.
    double delta_h = 0.0;
    /// Standard error of delta_h [m] (= h_cm_phase0_error; h_cm0 is exact).
    std::optional<double> delta_h_error;
    /// <h_cm> - h_cm0 [m].
    double delta_h_mean = 0.0;
    /// n_b: beads per layer (dimensionless; 2D: L/d0 - 1/2 between walls, L/d0 periodic;
    /// 1 for the column; 3D: the floor's areal measure, observe/resting_height.hpp).
    double n_b = 0.0;
    /// X = (N/n_b)(1 - epsilon) (dimensionless, Fig. 4).
    double X = 0.0;
    /// A0 omega [m/s]: the plate's largest speed.
    double A0_omega = 0.0;
    /// alpha = A0 omega^2 / g (dimensionless).
    double alpha = 0.0;
    /// t_ev [s]: mean time between collisions of a bead; nullopt without collisions.
    std::optional<double> t_ev;
    /// sigma = t_ev / t_c (dimensionless, Eq. 13), measured; nullopt when t_c = 0 or no
    /// collisions.
    std::optional<double> sigma;
    /// The paper's estimate l/(v_bar t_c) with l = (h_cm - h_cm0) L/(N d0) (after Eq. 12), in
    /// D dimensions l = (h_cm - h_cm0) A/(N d0^(D-1)) with A the floor measure (1, L, W D or
    /// pi R^2); nullopt when undefined (t_c = 0, beads at rest, or delta_h <= 0).
    std::optional<double> sigma_paper_estimate;
    /// x_max [m]: largest penetration during the measurement (MD); largest round-off
    /// overlap (ED); unknown for LAMMPS.
    std::optional<double> max_overlap;
    /// x_max / d0 (dimensionless).
    std::optional<double> max_overlap_over_d;
    /// Time average of E_kin = sum m v^2/2 [J].
    double kinetic_energy = 0.0;
    /// Time average of E_pot = sum m g z [J].
    double potential_energy = 0.0;
    /// Time average of the energy in open contacts [J] (MD; 0 in ED; unknown for LAMMPS).
    std::optional<double> elastic_energy;
    /// Time average of <v^2> [m^2/s^2].
    double mean_square_speed = 0.0;
    /// Time average of the rotational energy sum I w^2 / 2 [J].
    double rotational_energy = 0.0;
    /// Time averages of T_tr = <m |v - v_cm|^2>/D and T_rot = <I w^2>/D_rot [J per degree of
    /// freedom] (D_rot = 1 in 2D, 3 in 3D; observe/rotation.hpp), and T_rot / T_tr
    /// (dimensionless; nullopt when T_tr = 0).
    double translational_temperature = 0.0;
    double rotational_temperature = 0.0;
    std::optional<double> temperature_ratio;
    /// Time average of the mean spin (signed; 2D: counter-clockwise positive; 3D: its z
    /// component) [1/s] and the RMS spin sqrt(<|w|^2>) [1/s].
    double mean_spin = 0.0;
    double spin_rms = 0.0;
    /// Collisions during the measurement (dimensionless counts); unknown for LAMMPS.
    std::optional<CollisionCounts> collisions;
    /// Length of the measurement, measure_cycles T [s].
    double measured_time = 0.0;
    /// Number of snapshots averaged.
    std::uint64_t samples = 0;
};

/// Contact parameters derived from (epsilon, t_c) for a soft contact (t_c > 0); the MD
/// engine's springs (docs/physics.md).
struct SpringParameters {
    /// K/m_red = omega0^2 [1/s^2] (Eq. 5).
    double stiffness_per_mass = 0.0;
    /// K [N/m] (Eq. 1), at the reduced mass of two beads of diameter d0.
    double stiffness = 0.0;
    /// gamma [1/s] (Eq. 2).
    double damping = 0.0;
    /// K_w,i / m_i [1/s^2] of a bead's wall and plate contacts.
    double wall_stiffness_per_mass = 0.0;
    /// gamma_w [1/s].
    double wall_damping = 0.0;
    /// x_max [m] of a pair collision at 1 m/s (Eq. 10).
    double max_overlap_at_1mps = 0.0;
    /// Shortest pair contact time over the diameter range [s].
    double min_contact_time = 0.0;
};

/// Derived parameters of the Hertz law (contact.model = "hertz"; docs/physics.md).
struct HertzParameters {
    /// k = (4/3) E* sqrt(R*) [N/m^1.5] of two beads of diameter d0: F = k delta^(3/2).
    double stiffness = 0.0;
    /// E* [Pa] of two beads.
    double effective_youngs_modulus = 0.0;
    /// Tsuji's alpha of bead-bead and bead-wall contacts (dimensionless).
    double damping = 0.0;
    double wall_damping = 0.0;
    /// contact.reference_speed v_ref [m/s].
    double reference_speed = 0.0;
    /// t_c [s] and x_max [m] of a head-on d0-d0 collision at v_ref.
    double contact_time_at_reference_speed = 0.0;
    double max_overlap_at_reference_speed = 0.0;
    /// The largest impact speed the time step allows for [m/s] (docs/physics.md).
    double speed_bound = 0.0;
    /// Shortest contact time at that speed [s] (the time-step limit).
    double min_contact_time = 0.0;
};

/// Derived parameters of the tangential law (contact.friction or wall_friction > 0).
struct FrictionParameters {
    /// mu, mu_w (dimensionless).
    double friction = 0.0;
    double wall_friction = 0.0;
    /// Linear law: k_t [N/m]; Hertz: 8 G* [Pa] (k_t = 8 G* sqrt(R* delta)).
    double tangential_stiffness = 0.0;
    /// gamma_t [1/s].
    double tangential_damping = 0.0;
    /// q: I = q m r^2 (dimensionless).
    double inertia_factor = 0.0;
};

/// The MD time stepping (engine = "md" with t_c > 0).
struct MdStepping {
    /// t_MD [s]: the time step in use (a divisor of the sample interval).
    double timestep = 0.0;
    /// t_MD / min_contact_time (dimensionless; the paper keeps it below 1/40).
    double timestep_over_contact_time = 0.0;
    /// Time steps per drive cycle (dimensionless).
    std::int64_t steps_per_cycle = 0;
    /// Verlet-list skin [m].
    double skin = 0.0;
};

/// Parameters that follow from a configuration without running it (vibrobed check; the
/// "derived" object of summary.json).
struct DerivedParameters {
    /// m0 [kg]: mass of a bead of diameter d0.
    double bead_mass = 0.0;
    /// epsilon, epsilon_w (dimensionless).
    double restitution = 0.0;
    double wall_restitution = 0.0;
    /// t_c [s] (0: hard spheres, ED without the TC model).
    double contact_time = 0.0;
    /// The springs, when t_c > 0 (linear law).
    std::optional<SpringParameters> spring;
    /// The Hertz law, when contact.model = "hertz".
    std::optional<HertzParameters> hertz;
    /// The tangential law, with friction.
    std::optional<FrictionParameters> friction;
    /// T [s]: the sampling cycle, 1/f or run.cycle_period.
    double period = 0.0;
    /// omega = 2 pi f [1/s].
    double angular_frequency = 0.0;
    /// A0 [m].
    double amplitude = 0.0;
    /// f [1/s].
    double frequency = 0.0;
    /// alpha = A0 omega^2 / g (dimensionless).
    double alpha = 0.0;
    /// A0 omega [m/s].
    double A0_omega = 0.0;
    /// n_b (dimensionless).
    double n_b = 0.0;
    /// h_cm0 [m] (Eq. 14).
    double h_cm0 = 0.0;
    /// X (dimensionless).
    double X = 0.0;
    /// T / samples_per_cycle [s].
    double sample_interval = 0.0;
    /// The MD time stepping, for engine = "md".
    std::optional<MdStepping> md;
};

/// The engine's diagnostics of a run (the "diagnostics" object of summary.json).
struct Diagnostics {
    /// Which engine produced them: the counters below are that engine's.
    EngineKind engine = EngineKind::md;
    /// The engine's counters in its fixed order (EngineStats::extra; MD: steps,
    /// neighbour_list_builds, neighbour_pairs; ED: docs/ed.md). Dimensionless counts
    /// unless the engine's documentation gives a unit (ED grid_top [m]).
    std::vector<std::pair<std::string, double>> counters;
    /// Collisions during the whole run, transient included (unknown for LAMMPS).
    std::optional<CollisionCounts> collisions_total_run;
    /// Largest penetration before the measurement [m] (unknown for LAMMPS).
    std::optional<double> transient_max_overlap;
    /// Fraction of bead observations outside the profile's range (dimensionless).
    double profile_outside_fraction = 0.0;
};

} // namespace vibrobed

#pragma once
// RunConfig: everything one run needs, as parsed from a scenario file: the physical
// Scenario plus engine choice, engine options, the measurement protocol and output choices.
#include "vibrobed/core/engine_kind.hpp"
#include "vibrobed/ed/ed_options.hpp"
#include "vibrobed/lammps/lammps_options.hpp"
#include "vibrobed/io/state_csv.hpp"
#include "vibrobed/md/md_options.hpp"
#include "vibrobed/scenario/scenario.hpp"

#include <cstddef>
#include <optional>
#include <memory>
#include <string>

namespace vibrobed {

/// How the contact was specified in the file (both forms resolve to epsilon and t_c).
enum class ContactForm { restitution_and_contact_time, stiffness_and_damping };

/// Scenario keys [run] (paper section II.C: 50-1000 transient cycles, up to 4000 measured).
struct RunSpec {
    std::size_t transient_cycles = 100;
    std::size_t measure_cycles = 1000;
    /// Samples per cycle S (dimensionless); the first is at phase zero.
    std::size_t samples_per_cycle = 16;
    /// Cycle period T [s] when there is no drive frequency (e.g. a free gas); else 1/f.
    double cycle_period = 0.0;
    /// Threads of the run (run.threads; MD: the force loop, the integrator and the neighbour
    /// search; 0 = every core). Not given: every core for a single run, 1 for each point of
    /// a sweep (which runs one point per core). Results do not depend on it, bit for bit, so
    /// it stays out of the run id.
    std::optional<std::size_t> threads;
};

/// Scenario keys [output].
struct OutputSpec {
    std::size_t profile_bins = 100;
    /// Profile from every sample ("all") or phase zero only ("zero", the default).
    bool profile_all_phases = false;
    /// A trajectory frame every this many measurement cycles (0 = none).
    std::size_t snapshot_interval = 0;
    /// Trajectory format: "xyz" (extended XYZ), "h5md" or "vtk" (io/trajectory.hpp).
    std::string trajectory = "xyz";
    /// Write the per-cycle time series.
    bool timeseries = true;
    /// Save the run's state to DIR/checkpoint every this many cycles (transient and measured
    /// together); 0: about every 10 minutes of wall time (runner/checkpoint.hpp). Always at
    /// the end and when the run is stopped by a signal.
    std::size_t checkpoint_interval = 0;
};

struct RunConfig {
    Scenario scenario;
    EngineKind engine = EngineKind::md;
    ContactForm contact_form = ContactForm::restitution_and_contact_time;
    /// As given, when contact_form == stiffness_and_damping: K/m_red [1/s^2], gamma [1/s].
    double stiffness_per_mass = 0.0;
    double damping = 0.0;
    MdOptions md;
    EdOptions ed;
    /// How engine = "lammps" launches LAMMPS (ignored by the other engines).
    LammpsOptions lammps;
    RunSpec run;
    OutputSpec output;
    /// The state CSV of particles.initial, read once when the scenario is parsed (so the
    /// run uses exactly the bytes whose digest is in its run id); null for packings.
    std::shared_ptr<const StateFile> initial_file;
    /// The drive as the scenario gave it (two of amplitude, frequency, acceleration), so
    /// that an error about the drive names the keys the user wrote: alpha as given (none:
    /// the drive was given by amplitude and frequency, or not parsed from a scenario), and
    /// whether amplitude and frequency were given.
    std::optional<double> drive_acceleration;
    bool drive_given_amplitude = true;
    bool drive_given_frequency = true;

    /// Cycle period T [s]: 1/f, or run.cycle_period without a drive frequency.
    [[nodiscard]] double period() const {
        return scenario.drive.frequency > 0.0 ? 1.0 / scenario.drive.frequency
                                              : run.cycle_period;
    }
    /// Time between samples [s]: T / run.samples_per_cycle.
    [[nodiscard]] double sample_interval() const {
        return period() / static_cast<double>(run.samples_per_cycle);
    }
};

} // namespace vibrobed

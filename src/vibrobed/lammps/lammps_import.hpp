#pragma once
// The output of a LAMMPS run of an exported deck (lammps_export.hpp) as vibrobed's results:
// the measurement of the sampling protocol, rebuilt sample by sample exactly as the
// sampler (observe/sampler.hpp) accumulates it from an engine's snapshots, then the same
// observables (runner's observables_of: h_cm with block-averaged errors, Delta h, X, the
// energies), the profile, the time series and the final state. What LAMMPS does not
// report is unknown (null in summary.json): collision counts (so t_ev and sigma), the
// largest penetration and the energy stored in the contacts (docs/lammps.md).
#include "vibrobed/io/run_config.hpp"
#include "vibrobed/io/summary.hpp"
#include "vibrobed/lammps/lammps_export.hpp"
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/runner/run.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace vibrobed {

/// One row of samples.txt: the reductions LAMMPS computes at one sampling instant.
struct LammpsSample {
    std::int64_t step = 0;
    double com_height = 0.0;          ///< h_cm [m]
    double kinetic_energy = 0.0;      ///< sum m v^2 / 2 [J]
    double potential_energy = 0.0;    ///< sum m g z [J]
    double mean_square_speed = 0.0;   ///< <v^2> [m^2/s^2]
    double relative_kinetic = 0.0;    ///< <m |v - v_cm|^2> [J]
    double rotational = 0.0;          ///< <I |w|^2> [J]
    double mean_spin = 0.0;           ///< <w_z> [1/s]
    double mean_square_spin = 0.0;    ///< <|w|^2> [1/s^2]
    double max_height = 0.0;          ///< largest bead height [m]
};

/// The rows of samples.txt (fix ave/time output) from step first_step on (the deck's fix
/// also writes the transient's samples, which are left out). name is the file's name in
/// errors.
[[nodiscard]] std::vector<LammpsSample> parse_lammps_samples(std::string_view text,
                                                             const std::string& name,
                                                             std::int64_t first_step = 0);

/// profile.histo (fix ave/histo output) summed over its outputs that end at step first_step
/// or later (the measurement's; the transient's are left out): counts per bin, the values
/// outside the range, and the number of outputs.
struct LammpsHistogram {
    std::vector<double> counts;
    double missing = 0.0;
    double total = 0.0;
    std::size_t outputs = 0;
};
[[nodiscard]] LammpsHistogram parse_lammps_histogram(std::string_view text, std::size_t bins,
                                                     const std::string& name,
                                                     std::int64_t first_step = 0);

/// The profile's moments (the deck's fix ave/histo/weight outputs, lammps_moment_files):
/// per fine bin, the sums of m, and of m v_a and m v_a^2 for each of vibrobed's axes a.
struct LammpsMoments {
    LammpsHistogram mass;
    std::vector<LammpsHistogram> momentum, moment2; ///< one per axis
};

/// The sampler's Measurement from LAMMPS's samples and histogram (plan: the deck's), with
/// the temperature profile when the moments are given (else the profile has none).
/// Throws InputError if the samples are not those the plan asked for (an unfinished run),
/// SimulationError if a bead rose above the histogram's range.
[[nodiscard]] Measurement lammps_measurement(const LammpsPlan& plan,
                                             const std::vector<LammpsSample>& samples,
                                             const LammpsHistogram& histogram,
                                             const LammpsMoments* moments = nullptr);

/// Counters of log.lammps: steps, neighbour-list builds, dangerous builds, MPI ranks, the
/// LAMMPS version line, the total wall time [s] and the warnings.
struct LammpsLog {
    std::string version;
    double steps = 0.0;
    double neighbour_list_builds = 0.0;
    double dangerous_builds = 0.0;
    double ranks = 0.0;
    double wall_seconds = 0.0;
    std::vector<std::string> warnings;
};
[[nodiscard]] LammpsLog parse_lammps_log(std::string_view text);

/// An imported run.
struct LammpsImport {
    /// The configuration (engine "lammps") rebuilt from the manifest.
    RunConfig config;
    /// The resolved scenario as exported (summary.json's "scenario").
    nlohmann::json scenario;
    LammpsPlan plan;
    LammpsLog log;
    /// Measurement, final state, observables, derived parameters, diagnostics, warnings.
    RunResult result;
    /// With output.snapshot_interval: the frames of frames.dump and their measured cycles.
    std::vector<std::pair<std::size_t, AnySnapshot>> frames;
};

/// Reads an export directory after its LAMMPS run (vibrobed import lammps DIR). Throws
/// InputError for a directory that is not an export or whose run has not finished (naming
/// the file).
[[nodiscard]] LammpsImport import_lammps(const std::string& dir);

/// summary.json of an imported run.
[[nodiscard]] Summary lammps_summary(const LammpsImport& run);

/// Writes summary.json, profile.csv, timeseries.csv (output.timeseries), final.csv and,
/// with output.snapshot_interval, the trajectory (output.trajectory) of an imported run into
/// out_dir (which must exist), summary.json last.
void write_lammps_results(const LammpsImport& run, const std::string& out_dir);

} // namespace vibrobed

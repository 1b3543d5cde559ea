#pragma once
// The state CSV format (docs/FORMATS.md, "State CSV"): one bead per row, columns named in a
// header line, floats in shortest round-trip form. It is the format of particles.initial
// and of DIR/final.csv, so that a run can start where another ended.
//
//   1D  z, vz, diameter
//   2D  x, z, vx, vz, diameter       optional omega (spin about the axis normal to the
//                                     plane, positive counter-clockwise, x right and z up)
//   3D  x, y, z, vx, vy, vz, diameter optional wx, wy, wz (all three or none)
//
// Comment lines start with '#'; blank lines are skipped; the first other line is the
// header. Columns may come in any order; unknown and duplicate columns are errors, as are
// missing required columns, rows with the wrong number of fields and values that are not
// finite numbers (each naming the line and the column).
#include "vibrobed/observe/snapshot.hpp"
#include "vibrobed/scenario/initial_state.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace vibrobed {

/// A particle state of any dimension.
using AnyParticleState = std::variant<ParticleState<1>, ParticleState<2>, ParticleState<3>>;

/// Size limit of a state CSV file [bytes]: 1 GiB. A 3D row with spin in shortest
/// round-trip form takes at most 10 x 25 bytes, so 10^6 beads fit in 250 MB; the limit
/// admits four million such beads (more in 2D).
inline constexpr std::size_t max_state_csv_bytes = std::size_t{1} << 30;

/// Longest line accepted [bytes] (a comment line may hold a resolved scenario as JSON).
inline constexpr std::size_t max_state_csv_line = std::size_t{1} << 20;

/// The column names of Dim dimensions: required ones, then the optional spin columns.
template <int Dim> const std::vector<std::string>& state_csv_required_columns();
template <int Dim> const std::vector<std::string>& state_csv_spin_columns();

/// A state CSV file as read: the beads (positions, velocities, spins if the file has spin
/// columns, diameters; masses are left empty, they come from the scenario's density), and
/// what identifies the input for run ids.
struct StateFile {
    /// The path as given (for messages).
    std::string path;
    /// Bytes read.
    std::size_t bytes = 0;
    /// FNV-1a 64 of the file's bytes (analysis/run_id.hpp), as 16 hex digits.
    std::string digest;
    /// Number of beads N.
    std::size_t beads = 0;
    /// The file has spin columns.
    bool has_spin = false;
    AnyParticleState state;
};

/// Parses the text of a state CSV of dimension dim (1, 2 or 3). Errors are InputError with
/// key (particles.initial unless given), the quoted name as value and the line and column in
/// the rule.
StateFile parse_state_csv(std::string_view text, int dim, const std::string& name,
                          const std::string& key = "particles.initial");

/// Reads and parses a state CSV file, streaming: at most limit bytes are read and at most
/// one line is held besides the parsed beads. Throws InputError (does not exist, is a
/// directory, larger than limit, a line longer than max_state_csv_line, format errors).
StateFile read_state_csv(const std::string& path, int dim,
                         const std::string& key = "particles.initial",
                         std::size_t limit = max_state_csv_bytes);

/// A state as CSV text: the comment lines given (each prefixed with "# " if it lacks '#'),
/// the header and one row per bead, every float in shortest round-trip form, so that
/// parse_state_csv gives back the same doubles bit for bit. Spin columns are written when
/// the state has spins (not in 1D).
template <int Dim> std::string write_state_csv(const ParticleState<Dim>& state,
                                               const std::vector<std::string>& comments = {});
template <int Dim> std::string write_state_csv(const Snapshot<Dim>& snapshot,
                                               const std::vector<std::string>& comments = {});

/// The state of a file in Dim dimensions (a copy); throws InputError if the file was read
/// for another dimension.
template <int Dim> ParticleState<Dim> state_of(const StateFile& file);

extern template std::string write_state_csv<1>(const ParticleState<1>&,
                                               const std::vector<std::string>&);
extern template std::string write_state_csv<2>(const ParticleState<2>&,
                                               const std::vector<std::string>&);
extern template std::string write_state_csv<3>(const ParticleState<3>&,
                                               const std::vector<std::string>&);
extern template std::string write_state_csv<1>(const Snapshot<1>&, const std::vector<std::string>&);
extern template std::string write_state_csv<2>(const Snapshot<2>&, const std::vector<std::string>&);
extern template std::string write_state_csv<3>(const Snapshot<3>&, const std::vector<std::string>&);

} // namespace vibrobed

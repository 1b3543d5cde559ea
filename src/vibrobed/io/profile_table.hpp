#pragma once
// The profiles of a run as columns (profile.csv, docs/FORMATS.md): made from a
// measurement, written as CSV, and read back from the CSV kept in a run directory or the
// results store.
#include "vibrobed/observe/sampler.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vibrobed {

struct ProfileTable {
    /// Bin centres h [m], height above the plate's mean position.
    std::vector<double> h;
    /// Number density rho(h) [1/m], sum rho dh = 1.
    std::vector<double> rho;
    /// h / h_cm (dimensionless; 0 when h_cm <= 0).
    std::vector<double> h_over_hcm;
    /// rho / rho0 with rho0 = 1/h_cm (dimensionless).
    std::vector<double> rho_over_rho0;
    /// Granular temperature [J] per degree of freedom in the bin: T, the mean over all axes;
    /// T_h over the horizontal axes (unknown in 1D); T_z the vertical one
    /// (DensityProfile::temperature). Unknown (nullopt) where fewer than two beads were
    /// seen, for profiles without velocities (imports of LAMMPS decks exported before the
    /// moments) and in profile.csv files written before the temperatures were.
    std::vector<std::optional<double>> T, T_h, T_z;
    [[nodiscard]] std::size_t size() const { return h.size(); }
};

/// The profile of a measurement, at full precision, h_cm from phase zero.
ProfileTable profile_table(const Measurement& m);

/// The data rows of profile.csv (after its header line "h,rho,h_over_hcm,rho_over_rho0,T,
/// T_h,T_z", or the older "h,rho,h_over_hcm,rho_over_rho0" without temperatures); the
/// comment lines (#) before it are skipped. Throws InputError for a missing header or a row
/// that does not fit it (numbers; the temperatures may be empty cells).
ProfileTable parse_profile_csv(std::string_view csv);

} // namespace vibrobed
